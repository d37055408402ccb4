#include "hexflesh/grid/ElementBlend.h"

#include <fmt/core.h>

#include <cmath>

namespace hexflesh {

std::string elementBlendProblem(const ElementBlend& blend, std::size_t vertices, std::size_t elements) {
  if (blend.elements.size() != vertices || blend.weights.size() != vertices)
    return fmt::format("{} rows of blend elements and {} of blend weights for {} vertices", blend.elements.size(),
                       blend.weights.size(), vertices);
  for (std::size_t v = 0; v < vertices; ++v) {
    const auto& ids = blend.elements[v];
    const auto& w = blend.weights[v];
    double sum = 0;
    bool any = false;
    for (int s = 0; s < 8; ++s) {
      if (!(w[s] >= 0.0 && w[s] <= 1.0))
        return fmt::format("vertex {} has the blend weight {} (outside [0, 1])", v, w[s]);
      if (ids[s] < 0) {
        if (ids[s] != -1 || w[s] != 0.0)
          return fmt::format("vertex {} has the blend element {} with weight {} (an empty slot is -1 with weight 0)", v,
                             ids[s], w[s]);
        continue;
      }
      if (std::size_t(ids[s]) >= elements)
        return fmt::format("vertex {} is blended with element {}, but there are {} elements", v, ids[s], elements);
      for (int t = 0; t < s; ++t)
        if (ids[t] == ids[s]) return fmt::format("vertex {} names blend element {} twice", v, ids[s]);
      sum += w[s];
      any = true;
    }
    if (any && !(std::abs(sum - 1.0) <= 1e-12))
      return fmt::format("vertex {} has blend weights summing to {} (not 1)", v, sum);
  }
  return "";
}

}  // namespace hexflesh
