#pragma once
#include <cstdint>
#include <vector>

namespace hexflesh {

/// Bit v set: the sample lies inside volume v. Up to 64 volumes.
using VolumeMask = std::uint64_t;

/// The level rules of the paper's section 4.1 and Figure 3, which turn "which volumes enclose this
/// sample" into "which volumes own it":
///  - only samples inside some level-0 volume are part of the model;
///  - going down the levels, the volumes of level k+1 that enclose the sample overwrite those of
///    level k, but only while the sample is inside a volume of level k (the parts of a muscle that
///    poke out of the skin are ignored);
///  - the owners are the enclosing volumes of the deepest level reached; each gets weight 1/n(s)
///    (equation 1), so overlapping volumes of one level blend evenly.
class LevelRules {
 public:
  /// @param[in] volumeLevels  level of each volume, #volumes ≤ 64
  explicit LevelRules(std::vector<int> volumeLevels);

  /// The volumes that own a sample enclosed by exactly the volumes of `enclosing`; 0 if the sample
  /// is outside every level-0 volume. Each owner's weight is 1 / popcount(result).
  VolumeMask owners(VolumeMask enclosing) const;
  std::size_t volumeCount() const { return levels_.size(); }
  /// Mask of the volumes on level 0.
  VolumeMask levelZero() const { return levelMasks_.empty() ? 0 : levelMasks_[0]; }

 private:
  std::vector<int> levels_;
  std::vector<VolumeMask> levelMasks_;  ///< per level, its volumes
};

}  // namespace hexflesh
