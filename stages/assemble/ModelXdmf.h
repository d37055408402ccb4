#pragma once
#include <filesystem>
#include <string>

#include "hexflesh/assemble/AssembleModel.h"

namespace hexflesh {

/// Writes model.xdmf (XDMF 3, docs/assemble.md): one unstructured grid of hexahedra over `model`'s
/// datasets in `h5Name` (the model.h5 beside it, named relative to the .xdmf so the pair can move
/// together), with cell data (μ, κ, ρ, the dominant material, the epidermis type, one weight per
/// material, layer and muscle, the fibre direction) and point data (node kind, rigid group, sliding
/// surface and distance, restricting surface). Columns of the E × M and E × U weight tables are
/// selected by hyperslabs, so nothing is stored twice. Throws Error naming the file if it cannot be written.
void writeModelXdmf(const std::filesystem::path& path, const std::string& h5Name, const AssembledModel& model);

/// What model.xdmf says of a model: its grid frame, sizes and names, not its rows (a model joined from
/// chunks has them in its parts).
struct XdmfModel {
  GridFrame frame;
  std::uint64_t elements = 0, nodes = 0, muscles = 0;
  std::vector<std::string> materialNames, layerNames;
  std::vector<std::int32_t> layerMaterial;
};
void writeModelXdmf(const std::filesystem::path& path, const std::string& h5Name, const XdmfModel& model);

}  // namespace hexflesh
