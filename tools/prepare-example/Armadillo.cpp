#include "Armadillo.h"

#include <fmt/core.h>

#include <cmath>
#include <fstream>

#include "VolumeMesh.h"
#include "hexflesh/mesh/WriteBinaryPly.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"

namespace hexflesh::prepare {

void ArmadilloOptions::check() const {
  if (!(modelVoxel > 0.0)) throw Error("--model-voxel must be positive");
  if (samples < 1 || samples > 64) throw Error("--samples must lie in [1, 64]");
  if (!(elements >= 1.0)) throw Error("--elements must be at least 1");
  if (!(coreDepth > 0.0)) throw Error("--core-depth must be positive");
  if (!(voxel > 0.0 && voxel <= 0.5 * coreDepth)) throw Error("--voxel must be positive and at most half --core-depth");
  if (!(adaptivity >= 0.0 && adaptivity <= 1.0)) throw Error("--adaptivity must lie in [0, 1]");
  if (!(dermis > 0.0)) throw Error("--dermis must be positive");
  if (!(feet > 0.0)) throw Error("--feet must be positive");
}

int prepareArmadillo(const ArmadilloOptions& o) {
  o.check();
  Stopwatch clock;
  std::filesystem::create_directories(o.output);
  AtomicOutput output;

  SurfaceMesh body = loadSurfaceMesh(o.source, "body");
  requireClosed(body);
  const double sourceVolume = enclosedVolume(body);
  if (!(sourceVolume > 0.0))
    throw Error(fmt::format("{}: the mesh encloses no volume (normals inward?)", o.source.string()));
  // Millimetres: the scale that makes the volume `elements` voxels, so that the grid has about that many
  // elements (a voxel becomes one when more than half of it lies inside).
  const double scale = std::cbrt(o.elements * o.modelVoxel * o.modelVoxel * o.modelVoxel / sourceVolume);
  const Eigen::AlignedBox3d source = vertexBounds(body);
  Eigen::Vector3d low = source.min(), high = source.max();
  // Feet on y = 0, centred over the origin in x and z; +y stays up.
  const Eigen::Vector3d shift(-0.5 * (low.x() + high.x()), -low.y(), -0.5 * (low.z() + high.z()));
  for (auto& v : body.vertices) v = scale * (v + shift);
  canonicalise(body);
  const Eigen::AlignedBox3d scaled = vertexBounds(body);
  low = scaled.min();
  high = scaled.max();
  const double volume = enclosedVolume(body);
  logInfo(
      "body: {} triangles, scale {:.4f} mm per unit, {:.1f} x {:.1f} x {:.1f} mm, volume {:.0f} mm³ = {:.0f} voxels of "
      "{} mm",
      body.triangles.size(), scale, high.x() - low.x(), high.y() - low.y(), high.z() - low.z(), volume,
      volume / std::pow(o.modelVoxel, 3), o.modelVoxel);

  // The core: the body shrunk by coreDepth (inside the distance grid's band, or deeper, where it is
  // negative throughout). Thin limbs have none.
  const auto grid = meshDistanceGrid(body, o.voxel, 3.0 * o.voxel, o.coreDepth + 4.0 * o.voxel);
  DenseField core = DenseField::covering(low, high, o.voxel, 4);
  const auto& tree = grid->tree();
  core.fill([&](const openvdb::Coord& c, const Eigen::Vector3d&) { return float(tree.getValue(c) + o.coreDepth); });
  const SurfaceMesh coreAll = levelSetMesh(core, {}, o.adaptivity, "core");
  // Pieces smaller than one model voxel hold no element's majority: leave them out.
  std::vector<std::int32_t> keep;
  int pieces = 0, kept = 0;
  for (const auto& component : triangleComponents(coreAll)) {
    ++pieces;
    if (enclosedVolume(subMesh(coreAll, component, "core")) < std::pow(o.modelVoxel, 3)) continue;
    ++kept;
    keep.insert(keep.end(), component.begin(), component.end());
  }
  SurfaceMesh coreMesh = subMesh(coreAll, keep, "core");
  canonicalise(coreMesh);
  logInfo("core: {} of {} pieces, {} triangles, volume {:.0f} mm³ ({:.0f} % of the body)", kept, pieces,
          coreMesh.triangles.size(), enclosedVolume(coreMesh), 100.0 * enclosedVolume(coreMesh) / volume);

  writeBinaryPly(body, output.add(o.output / "body.ply"));
  writeBinaryPly(coreMesh, output.add(o.output / "core.ply"));
  std::ofstream(output.add(o.output / "model.yaml")) << fmt::format(
      "# The multi-material Stanford Armadillo of the paper's Figure 13 and Table 2 (README.md), written by\n"
      "# hexflesh-prepare-example armadillo (prepare.sh). Millimetres, +y up (as in the source mesh), feet on\n"
      "# y = 0: a soft body with a dermis under its surface and a stiffer core {0} mm inside it, standing on\n"
      "# rigid feet under gravity (gravity.json).\n"
      "units: {{length: mm, time: ms, mass: g}}\n\n"
      "surfaces:\n  body: body.ply\n  core: core.ply\n\n"
      "# The core is stiffer than any skin layer but far softer than tendon, so the limbs and belly sag\n"
      "# around it.\n"
      "materials:\n  core: {{youngs_modulus: 0.3, poisson_ratio: 0.49}}\n\n"
      "volumes:\n"
      "  - {{name: body, level: 0, surfaces: [body], material: hypodermis}}\n"
      "  - {{name: core, level: 1, surfaces: [core], material: core}}\n\n"
      "grid:\n  voxel_size: {1}\n  samples_per_axis: {2}\n  min_inside_fraction: 0.5\n\n"
      "layers:\n  volume: body\n  outer_surface: body\n"
      "  layers:\n    - {{name: dermis, material: dermis, start_depth: 0, thickness: {3}}}\n\n"
      "# The soles are rigid: every node within {4} mm of the ground.\n"
      "boundary:\n  rigid_regions:\n    - {{name: feet, box: {{min: [{5:.2f}, -1.00, {6:.2f}], max: [{7:.2f}, {4}, "
      "{8:.2f}]}}}}\n",
      o.coreDepth, o.modelVoxel, o.samples, o.dermis, o.feet, low.x() - 1.0, low.z() - 1.0, high.x() + 1.0,
      high.z() + 1.0);
  output.commit();
  logInfo("wrote {} in {:.1f} s", o.output.string(), clock.seconds());
  return 0;
}

}  // namespace hexflesh::prepare
