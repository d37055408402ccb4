#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hexflesh {

/// The blended binding of a visual surface (model.yaml `binding: blended`, docs/stages/bind.md, "Blended binding"):
/// each vertex follows up to 8 elements, those whose centres are the corners of the cell of element centres holding it,
/// weighted trilinearly over that cell and renormalised over the corners that are elements. Each element moves the
/// vertex as equation 6 would if the vertex were bound to it alone, so the blend reproduces any affine motion of the
/// nodes, and neighbouring vertices bound to different nearest elements no longer step apart.
struct ElementBlend {
  /// V rows of element ids, −1 in slots that hold none; a row of −1 only: the vertex follows its one
  /// nearest element (no element centre round it)
  std::vector<std::array<std::int32_t, 8>> elements;
  std::vector<std::array<double, 8>> weights;  ///< V rows, 0 where no element, in [0, 1], summing to 1
  bool empty() const { return elements.empty(); }
};

/// What is wrong with `blend` for a surface of `vertices` vertices in a model of `elements` elements,
/// or "" if nothing: row counts, ids out of range or repeated in a row, weights outside [0, 1], on
/// empty slots, or whose sum is not 1 to within 1e-12.
std::string elementBlendProblem(const ElementBlend& blend, std::size_t vertices, std::size_t elements);

}  // namespace hexflesh
