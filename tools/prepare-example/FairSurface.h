#pragma once
// Fairing of a surface extracted from a distance grid: the offset of a terraced bone (BodyParts3D is
// segmented from CT slices) keeps the terraces' ridges, and marching cubes adds its own voxel-scale relief.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh::prepare {

/// What fairAlongDirections did.
struct FairingResult {
  std::int64_t moved = 0;     ///< vertices allowed to move
  std::int64_t welded = 0;    ///< of them, those moved with a vertex closer than weldDistance
  std::int64_t clamped = 0;   ///< of them, those held at ±maxOffset at the end
  double largestOffset = 0;   ///< mm
  std::int64_t heldBack = 0;  ///< vertices' pairs of steps taken back because they would have turned a triangle over
};

/// Taubin's λ|μ smoothing (λ = 0.5, μ = −0.53: no shrinking of long waves, a low pass over a few edges),
/// `iterations` pairs of steps, with each vertex moving only along its `directions` entry and, after
/// each pair, at most `maxOffset` mm from where it was. The directions are first averaged over each vertex's neighbours
/// (4 passes): moving neighbours along nearly parallel lines keeps each triangle's footprint across
/// them, so slivers of marching cubes do not fold as with the full umbrella step. Vertices with
/// `movable` false stay where they are; the umbrella of a vertex is the mean of its neighbours along
/// triangle edges. Vertices joined by edges shorter than `weldDistance` move as one, by the mean of
/// their steps along their mean direction (and not at all if one of them may not move), so the nearly
/// degenerate triangles between them keep their shape. A step that would turn a triangle over (its
/// normal 90 degrees or more from the one it had before the fairing) is taken back for that
/// triangle's vertices, so no triangle ever folds. Deterministic (no threads).
FairingResult fairAlongDirections(SurfaceMesh& mesh, const std::vector<bool>& movable,
                                  const std::vector<Eigen::Vector3d>& directions, int iterations, double maxOffset,
                                  double weldDistance);

}  // namespace hexflesh::prepare
