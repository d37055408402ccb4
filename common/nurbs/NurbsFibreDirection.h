#pragma once
#include <Eigen/Core>

#include <vector>

#include "hexflesh/nurbs/NurbsInverse.h"

namespace hexflesh {

/// The fibre direction of paper equation 4, d(x) = dV/da / |dV/da| at u = V^-1(x), a the along
/// direction, from an inversion (which carries the Jacobian at u, so this costs no evaluation).
/// @param[in]  volume     the muscle volume
/// @param[in]  inversion  result of invertNurbsVolume / invertNurbsVolumeFrom
/// @param[out] direction  unit vector (pointing towards increasing along parameter)
/// @return false (direction left untouched) if dV/da vanishes or is not finite; the caller decides what
///         to do with the statuses other than Converged, this function does not look at it
bool nurbsFibreDirection(const NurbsVolume& volume, const NurbsInverse& inversion, Eigen::Vector3d& direction);

/// Mean of unit directions with consistent signs (paper equation 3): each direction is normalised and
/// flipped, if needed, to agree (non-negative dot product) with a reference before it is summed, so that
/// opposite vectors describing the same fibre line do not cancel; the sum is normalised at the end.
/// The reference is the one given, or else the first non-zero direction added.
class UnitDirectionMean {
 public:
  UnitDirectionMean() = default;
  /// @param[in] reference  direction the signs are made to agree with (need not be unit, must be non-zero)
  explicit UnitDirectionMean(const Eigen::Vector3d& reference);
  /// Adds one direction; zero or non-finite vectors are ignored (and not counted).
  void add(const Eigen::Vector3d& direction);
  /// Number of directions added.
  int count() const { return count_; }
  /// The normalised mean, or false if nothing was added or the directions cancel exactly.
  bool mean(Eigen::Vector3d& direction) const;

 private:
  Eigen::Vector3d reference_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
  int count_ = 0;
};

/// Convenience over UnitDirectionMean: the sign-consistent normalised mean of #D directions.
/// @param[in]  directions  #D vectors (any length; zero ones are skipped)
/// @param[out] mean        unit mean direction
/// @return false if there is no non-zero direction
bool averageUnitDirections(const std::vector<Eigen::Vector3d>& directions, Eigen::Vector3d& mean);

}  // namespace hexflesh
