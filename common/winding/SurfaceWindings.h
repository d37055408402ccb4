#pragma once
#include <memory>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/winding/WindingNumberTree.h"
#include "hexflesh/winding/WindingRim.h"

namespace hexflesh {

/// The accuracy of the trees of surfaces without a rim: their winding numbers are integers off the
/// surface, so an error below ½ cannot change a sample's side; at β = 1.25 it stays below 0.06 (a
/// third of β = 2's cost per query).
inline constexpr double kRimFreeBeta = 1.25;

/// The winding numbers of those surfaces of a scene whose inside they decide: for surface s (its index
/// in the scene), a WindingNumberTree and its WindingRim, or none where parity decides.
class SurfaceWindings {
 public:
  /// Builds the trees of the surfaces with `byWinding[s]` (in parallel), at `beta` where the surface
  /// has a rim and kRimFreeBeta where it has none. The meshes must outlive it.
  SurfaceWindings(const std::vector<const SurfaceMesh*>& surfaces, const std::vector<bool>& byWinding,
                  double beta = 2.0);
  bool any() const { return any_; }
  bool decides(std::size_t surface) const { return surface < trees_.size() && trees_[surface] != nullptr; }
  const WindingNumberTree& tree(std::size_t surface) const { return *trees_[surface]; }
  const WindingRim& rim(std::size_t surface) const { return *rims_[surface]; }
  std::size_t size() const { return trees_.size(); }

 private:
  std::vector<std::unique_ptr<WindingNumberTree>> trees_;
  std::vector<std::unique_ptr<WindingRim>> rims_;
  bool any_ = false;
};

}  // namespace hexflesh
