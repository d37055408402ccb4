#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/BindSurface.h"
#include "hexflesh/GridFrame.h"
#include "hexflesh/Provenance.h"

namespace hexflesh {

/// The contents of binding.h5: the grid frame the weights refer to and the bound visual surfaces, in
/// `visual_surfaces` order.
struct Binding {
  GridFrame frame;
  std::vector<BoundSurface> surfaces;
};

/// Writes binding.h5 (docs/formats.md): the surfaces' names, and per surface its welded vertex
/// positions, triangles, bound elements and equation-6 weights; the grid frame and the provenance.
void writeBinding(const std::filesystem::path& path, const Binding& binding, const Provenance& provenance);

/// Reads binding.h5 back. Each surface's mesh is named as in `/surfaces/names`, with `path` as its
/// file. Throws Error naming the file and the dataset when it is missing, malformed or inconsistent
/// (shapes that disagree, a triangle naming a vertex that does not exist, a negative element id).
Binding readBinding(const std::filesystem::path& path, Provenance* provenance = nullptr);

/// What a later stage reads of the bind stage: `folder`/binding.h5, which must exist and have been made
/// from the inputs whose bind cache key is `bindKey` (hashBindInputs). Throws Error telling the user to
/// run hexflesh-bind when it is missing or was made from other inputs.
Binding readCurrentBinding(const std::filesystem::path& folder, const std::string& bindKey);

}  // namespace hexflesh
