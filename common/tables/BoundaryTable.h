#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/tables/ReadTable.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// boundary.h5's format; hexflesh-boundary writes it.
inline constexpr TableFormat kBoundaryFormat{"hexflesh-boundary", 2, "boundary", "boundary.h5"};

/// How the solver treats a node (boundary.h5 `/nodes/kind`).
enum class NodeKind : std::uint8_t { Free = 0, Rigid = 1, Sliding = 2 };

/// Per node of a voxel model (rows in its node order): what holds it.
struct BoundaryNodes {
  std::vector<std::uint8_t> owned;        ///< #N 1 if the node belongs to an owned element
  std::vector<NodeKind> kind;             ///< #N
  std::vector<std::int32_t> restriction;  ///< #N the restricting surface (index into boundary.surfaces), or −1
  std::vector<std::int32_t> rigidRegion;  ///< #N the rigid region (index into boundary.rigid_regions), or −1
  std::vector<double> signedDistance;     ///< #N for sliding nodes, mm, else 0
  std::vector<std::int32_t> anchor;       ///< #N the elastic anchor (index into boundary.elastic_anchors), or −1
  std::vector<double> anchorStiffness;    ///< #N the anchor's spring on the node, N/mm (> 0 where anchor ≥ 0), else 0
};

/// Writes the boundary stage's table, boundary.h5 (layout in docs/formats.md): the grid frame, the
/// restricting surfaces (name, kind, placement), rigid regions and elastic anchors (names) of `spec`, and
/// per node of `model` its grid index, owned flag, kind, restricting surface, rigid region, signed
/// distance, elastic anchor and anchor stiffness.
void writeBoundaryNodes(const std::filesystem::path& path, const VoxelModel& model, const BoundarySpec& spec,
                        const BoundaryNodes& nodes, const Provenance& provenance);

/// boundary.h5 as read back: the restricting surfaces and rigid regions that nodes refer to, and per
/// node its grid index and BoundaryNodes row. N nodes, R restricting surfaces, G rigid regions, A
/// elastic anchors.
struct BoundaryTable {
  std::vector<std::string> restrictionNames;           ///< R
  std::vector<RestrictionKind> restrictionKind;        ///< R
  std::vector<std::string> rigidRegionNames;           ///< G
  std::vector<std::string> anchorNames;                ///< A
  std::vector<std::array<std::int32_t, 3>> nodeIndex;  ///< N, node grid indices
  BoundaryNodes nodes;                                 ///< N rows
};

/// Reads a boundary.h5 (of the whole grid or of one chunk) and checks its format, every dataset's
/// shape, and that every node's kind, restricting surface and rigid region agree: a sliding node
/// lies on a sliding surface at a finite distance, a rigid one in a rigid region or on a rigid
/// surface, an anchored one is not rigid and has a finite positive stiffness. Errors name the file,
/// the node and the dataset.
BoundaryTable readBoundaryTable(const TableFile& file);

/// What a later stage reads of the boundary stage: `folder`/boundary.h5, made from the inputs whose
/// boundary key is `boundaryKey`, of the grid frame and the nodes of `elements`.
BoundaryTable readCurrentBoundary(const std::filesystem::path& folder, const std::string& boundaryKey,
                                  const VoxelModel& elements);

/// `/restrictions/sliding_nodes` of `folder`/boundary.h5 (made from the inputs whose boundary key is
/// `boundaryKey`, with `restrictions` restricting surfaces): per restricting surface, how many of the run's
/// owned nodes slide on it. A chunk learns from every chunk's counts which surfaces hold sliding nodes.
std::vector<std::int64_t> readCurrentSlidingNodeCounts(const std::filesystem::path& folder,
                                                       const std::string& boundaryKey, std::size_t restrictions);

}  // namespace hexflesh
