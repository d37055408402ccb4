#pragma once
// The simulation model as the solver reads it from model.h5 (layout: docs/solver.md, "model.h5").
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/grid/ElementBlend.h"
#include "hexflesh/grid/GridFrame.h"

namespace hexflesh {
class TableFile;
}

namespace hexflesh::solver {

/// Node kinds as stored in nodes/kind.
enum class NodeKindCode : std::uint8_t { Free = 0, Rigid = 1, Sliding = 2 };

struct Muscle {
  std::string name;
  double maxStress = 0;  ///< maximum active fibre stress, MPa
};

/// One muscle's share of one element.
struct ElementFibre {
  std::int32_t element = 0;
  std::int32_t muscle = 0;
  double weight = 0;                         ///< fraction of the element's volume in the muscle, 0..1
  std::array<double, 3> direction{1, 0, 0};  ///< unit fibre direction, reference configuration
};

/// A sliding surface's signed-distance field, stored sparsely as bricks of 8³ samples (docs/solver.md,
/// "slidingSurfaces"): sample (i, j, k) sits at origin + (i, j, k) ∘ spacing; brick b holds the samples
/// brickOrigin[b] + (x, y, z), x, y, z in [0, 8), at values[b · 512 + (x · 8 + y) · 8 + z]. Every sample
/// in no brick reads `background`.
struct SlidingSurfaceField {
  std::string name;
  std::array<double, 3> origin{0, 0, 0};   ///< mm, the position of sample (0, 0, 0)
  std::array<double, 3> spacing{1, 1, 1};  ///< mm
  float background = 0;                    ///< mm
  /// B sample indices, each a multiple of 8 on every axis, in ascending (x, y, z) order
  std::vector<std::array<std::int32_t, 3>> brickOrigin;
  std::vector<float> values;  ///< B × 512, mm, negative inside
};

/// A visual surface bound to the elements (paper eq. 6): vertex v follows element element[v] with
/// weights w: p = x0 + Σ_i (1 − w_i) e_i in the undeformed voxel whose first (lowest) node is x0.
/// Blended (`blend` not empty), a vertex whose blend row names elements follows those instead
/// (deformBoundSurface), each through equation 6 at the rest position p.
struct BoundSurface {
  std::string name;
  std::vector<std::int32_t> element;                   ///< V element ids
  std::vector<std::array<double, 3>> weights;          ///< V x 3 weights w_i (may fall outside [0, 1])
  std::vector<std::array<std::int32_t, 3>> triangles;  ///< T x 3 vertex ids, counter-clockwise from outside
  ElementBlend blend;                                  ///< empty, or V rows (binding: blended)
};

struct SolverModel {
  GridFrame frame;                                        ///< origin, voxel size (one element size) and counts
  std::vector<std::array<std::int32_t, 3>> nodeIjk;       ///< N grid indices; position = origin + ijk ∘ voxelSize
  std::vector<std::array<std::int32_t, 8>> elementNodes;  ///< E x 8 node ids, VTK corner order
  std::vector<std::array<std::int32_t, 3>> elementIjk;    ///< E voxel indices (lowest corner), for messages
  std::vector<double> mu;                                 ///< E shear modulus, MPa
  std::vector<double> kappa;                              ///< E bulk modulus, MPa
  std::vector<double> density;                            ///< E density, g/mm³
  std::vector<Muscle> muscles;
  std::vector<ElementFibre> fibres;  ///< sorted by element

  std::vector<NodeKindCode> nodeKind;    ///< N
  std::vector<std::int32_t> rigidGroup;  ///< N; rigid nodes: group index or −1 (fixed); others −1
  std::vector<std::string> rigidGroupNames;
  std::vector<std::int32_t> loadGroup;  ///< N; free nodes: load group index or −1
  std::vector<std::string> loadGroupNames;
  std::vector<std::int32_t> slidingSurface;  ///< N; sliding nodes: surface index, others −1
  std::vector<double> slidingDistance;       ///< N; sliding nodes: signed distance to keep, mm
  std::vector<SlidingSurfaceField> slidingSurfaces;
  /// N, or empty for none: the spring of an elastic anchor that pulls the node back to its rest
  /// position, N/mm (0 where none holds it); not on rigid nodes
  std::vector<double> elasticAnchorStiffness;

  std::vector<BoundSurface> boundSurfaces;
  std::string inputHash;  ///< hash of the inputs the model was made from (provenance)

  std::size_t nodeCount() const { return nodeIjk.size(); }
  std::size_t elementCount() const { return elementNodes.size(); }
  std::array<double, 3> nodePosition(std::size_t node) const {
    return {frame.planeCoordinate(0, nodeIjk[node][0]), frame.planeCoordinate(1, nodeIjk[node][1]),
            frame.planeCoordinate(2, nodeIjk[node][2])};
  }
};

/// Fills the optional per-node arrays with their defaults (free, no group) where they are empty, then
/// checks sizes, index ranges and values; throws Error naming `source` and the field at fault.
void validateModel(SolverModel& model, const std::string& source);

/// Reads model.h5 (docs/solver.md) and validates it.
SolverModel readModel(const std::filesystem::path& path);

/// Writes `model` in the layout readModel reads (used by tests, the benchmark's synthetic scenes and
/// available to the assemble stage).
void writeModel(const std::filesystem::path& path, const SolverModel& model);
/// The same into a file opened for writing, which the caller may add further datasets and root
/// attributes to (readModel ignores what it does not know) before closing it.
void writeModel(TableFile& file, const SolverModel& model);

/// The parts of writeModel, for a model written from parts (assemble --join): the root attributes
/// (format, version, grid frame, input hash); the sliding surfaces' fields; the bound surfaces.
void writeModelHeader(TableFile& file, const GridFrame& frame, const std::string& inputHash);
void writeSlidingSurfaces(TableFile& file, const std::vector<SlidingSurfaceField>& surfaces);
void writeBoundSurfaces(TableFile& file, const std::vector<BoundSurface>& surfaces);

/// Position of bound vertex `v` of `surface` in the undeformed model.
std::array<double, 3> boundVertexRestPosition(const SolverModel& model, const BoundSurface& surface, std::size_t v);

}  // namespace hexflesh::solver
