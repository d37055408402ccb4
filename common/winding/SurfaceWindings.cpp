#include "hexflesh/winding/SurfaceWindings.h"

#include <tbb/parallel_for.h>

namespace hexflesh {

SurfaceWindings::SurfaceWindings(const std::vector<const SurfaceMesh*>& surfaces, const std::vector<bool>& byWinding,
                                 double beta)
    : trees_(surfaces.size()), rims_(surfaces.size()) {
  tbb::parallel_for(std::size_t{0}, surfaces.size(), [&](std::size_t s) {
    if (s >= byWinding.size() || !byWinding[s]) return;
    rims_[s] = std::make_unique<WindingRim>(*surfaces[s]);
    trees_[s] = std::make_unique<WindingNumberTree>(*surfaces[s], rims_[s]->empty() ? kRimFreeBeta : beta);
  });
  for (const auto& tree : trees_) any_ = any_ || tree != nullptr;
}

}  // namespace hexflesh
