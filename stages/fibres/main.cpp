// hexflesh-fibres: muscle weights and fibre directions per element from NURBS volumes (paper §4.3).
//
//   hexflesh-fibres --model data/small/skin_block/model.yaml --work work/skin_block
//
// Reads the voxelise stage's elements.h5 from the work folder (or <work>/chunk-K-of-N/ with --chunk)
// and writes fibres.h5 and fibres.report.json beside it; does nothing if they are up to date.
#include <tbb/parallel_for.h>
#include <algorithm>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "hexflesh/Version.h"
#include "hexflesh/fibres/ComputeFibres.h"
#include "hexflesh/inputs/FibresInputs.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/mesh/AttachmentRegion.h"
#include "hexflesh/mesh/MeshComponents.h"
#include "hexflesh/nurbs/NurbsFile.h"
#include "hexflesh/stage/StageOptions.h"
#include "hexflesh/stage/StageRun.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/tables/FibresTable.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh {
namespace {

struct FibresOptions : StageOptions {
  double tolerance = kDefaultFibresTolerance;  ///< mm, Newton's tolerance on |x − V(u)|
};

/// The harmonic field of a muscle with `fibres: harmonic`, on cells of the grid's smallest voxel edge,
/// over the union of its volume's surfaces (what bounds it), between its two attachment regions.
std::shared_ptr<const HarmonicFibreField> buildHarmonicField(const ModelDescription& description,
                                                             const VoxeliseInputs& inputs, const MuscleVolume& muscle) {
  const MuscleSpec& spec = *description.volumes[std::size_t(muscle.volume)].muscle;
  SurfaceMesh mesh;
  mesh.name = muscle.name;
  for (const int surface : inputs.volumes[std::size_t(muscle.volume)].surfaces) {
    const SurfaceMesh& part = inputs.meshes[std::size_t(surface)];
    const auto offset = std::int32_t(mesh.vertices.size());
    mesh.vertices.insert(mesh.vertices.end(), part.vertices.begin(), part.vertices.end());
    for (auto t : part.triangles) mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    mesh.file = part.file;
  }
  const std::string where = fmt::format("{}: muscle '{}'", description.file.string(), muscle.name);
  const auto origin = attachmentVertices(mesh, parseAttachmentRegion(spec.origin, where + ": origin"));
  const auto insertion = attachmentVertices(mesh, parseAttachmentRegion(spec.insertion, where + ": insertion"));
  // Cells of the grid's smallest voxel edge, or finer where the muscle is thinner than three of them
  // (its thickness as a sheet's, 2 × volume / area): a thin sheet at a coarse grid would otherwise have
  // parts without a cell centre inside, and their elements no direction.
  const double area = surfaceArea(mesh);
  const double thickness = area > 0 ? 2.0 * std::abs(enclosedVolume(mesh)) / area : 0.0;
  HarmonicFieldOptions options;
  const auto& voxel = description.grid.voxelSize;
  options.spacing = std::min({voxel[0], voxel[1], voxel[2]});
  if (thickness > 0) options.spacing = std::min(options.spacing, thickness / 3.0);
  return std::make_shared<const HarmonicFibreField>(mesh, origin, insertion, options);
}

/// The harmonic fields of the muscles with `fibres: harmonic`. They are independent: built side by
/// side (each one's bits do not depend on it), then logged in the muscles' order.
void buildHarmonicFields(const ModelDescription& description, const VoxeliseInputs& inputs,
                         std::vector<MuscleVolume>& muscles, StageRun& run) {
  std::vector<double> fieldSeconds(muscles.size(), 0.0);
  tbb::parallel_for(std::size_t{0}, muscles.size(), [&](std::size_t m) {
    if (description.volumes[std::size_t(muscles[m].volume)].muscle->fibres != MuscleSpec::FibreField::Harmonic) return;
    const Stopwatch clock;
    muscles[m].harmonic = buildHarmonicField(description, inputs, muscles[m]);
    fieldSeconds[m] = clock.seconds();
  });
  for (std::size_t m = 0; m < muscles.size(); ++m) {
    if (!muscles[m].harmonic) continue;
    const HarmonicFieldStatistics& s = muscles[m].harmonic->statistics();
    logInfo(
        "muscle '{}': harmonic field on {} cells of {:.3f} mm ({} at the origin, {} at the insertion, {} cut off) "
        "in {} conjugate-gradient iterations, {:.2f} s",
        muscles[m].name, s.cells, muscles[m].harmonic->spacing(), s.originCells, s.insertionCells, s.unreachedCells,
        s.iterations, fieldSeconds[m]);
    run.recordSeconds("harmonic_" + muscles[m].name, fieldSeconds[m]);
  }
}

int runFibres(const FibresOptions& options) {
  NurbsInverseOptions inverseOptions;
  inverseOptions.tolerance = options.tolerance;
  inverseOptions.check();

  StageRun run("fibres", options);
  const ChunkSpec& chunk = run.chunk();
  const ModelDescription description = loadModelDescription(options.model);
  const std::string voxeliseKey = hashVoxeliseInputs(description, chunk);
  if (run.skip(hashFibresInputs(description, chunk, options.tolerance))) return 0;

  const VoxelModel model = run.time(
      "read_elements", [&] { return readCurrentVoxelModel(run.folder(), voxeliseKey, VoxelTables::WithoutNodes); });

  const Stopwatch prepareClock;
  std::vector<MuscleVolume> muscles;
  for (std::size_t v = 0; v < description.volumes.size(); ++v) {
    const VolumeSpec& volume = description.volumes[v];
    if (!volume.muscle) continue;
    MuscleVolume muscle;
    muscle.name = volume.name;
    muscle.volume = int(v);
    muscle.maxActiveStress = volume.muscle->maxActiveStress;
    if (volume.muscle->fibres == MuscleSpec::FibreField::Nurbs) {
      muscle.nurbs = readNurbsMuscleVolume(volume.muscle->nurbs);
      muscle.lattice = buildNurbsInverseLattice(muscle.nurbs);
    }
    muscles.push_back(std::move(muscle));
  }
  const VoxeliseInputs inputs = run.time("load_meshes", [&] { return loadVoxeliseInputs(description, model); });
  buildHarmonicFields(description, inputs, muscles, run);
  VoxeliseSetup setup = planVoxelise(inputs.meshPointers(), inputs.volumes, description.grid, chunk, options.limits);
  const SurfaceWindings windings = run.time("windings", [&] { return buildSurfaceWindings(inputs); });
  setup.windings = &windings;
  std::vector<int> levels;
  for (const auto& volume : inputs.volumes) levels.push_back(volume.level);
  run.recordSeconds("prepare", prepareClock.seconds());

  std::vector<FibreStatistics> stats;
  const Stopwatch fibreClock;
  const std::vector<MuscleFibres> fibres =
      computeMuscleFibres(*inputs.scene, LevelRules(levels), setup, model, muscles, inverseOptions, &stats);
  const double fibreSeconds = fibreClock.seconds();
  run.recordSeconds("fibres", fibreSeconds);

  writeMuscleFibres(run.output("fibres.h5"), model, std::vector<FibreMuscle>(muscles.begin(), muscles.end()), fibres,
                    run.provenance());

  nlohmann::json report = {{"tolerance_mm", options.tolerance}, {"muscles", nlohmann::json::array()}};
  std::int64_t inversions = 0;
  for (std::size_t m = 0; m < muscles.size(); ++m) {
    const FibreStatistics& s = stats[m];
    inversions += s.inversions;
    report["muscles"].push_back(
        {{"name", muscles[m].name},
         {"elements", fibres[m].element.size()},
         {"inversions", s.inversions},
         {"converged", s.converged},
         {"outside", s.outside},
         {"not_converged", s.notConverged},
         {"cold_starts", s.coldStarts},
         {"mean_newton_iterations", s.inversions ? double(s.newtonIterations) / s.inversions : 0.0},
         {"max_newton_iterations", s.maxNewtonIterations},
         {"rejected_by_span_boxes", s.rejected},
         {"fibre_field", muscles[m].harmonic ? "harmonic" : "nurbs"},
         {"elements_from_boundary", s.elementsFromBoundary},
         {"elements_without_direction", s.elementsWithoutDirection}});
    if (s.notConverged || s.elementsWithoutDirection)
      logWarning("muscle '{}': {} of {} sample inversions did not converge; {} element(s) got no direction",
                 muscles[m].name, s.notConverged, s.inversions, s.elementsWithoutDirection);
    logInfo(
        "muscle '{}': {} elements, {} samples inverted ({} converged, {} outside its {} of which {} outside every "
        "span box), {:.2f} Newton iterations each, at most {}",
        muscles[m].name, fibres[m].element.size(), s.inversions, s.converged, s.outside,
        muscles[m].harmonic ? "harmonic field" : "NURBS volume", s.rejected,
        s.inversions ? double(s.newtonIterations) / s.inversions : 0.0, s.maxNewtonIterations);
  }
  report["inversions_per_second"] = fibreSeconds > 0 ? inversions / fibreSeconds : 0.0;
  run.finish(std::move(report));
  logInfo("{} muscles, {} inversions in {:.3f} s ({:.2g} per second); peak memory {:.0f} MB; wrote {}", muscles.size(),
          inversions, run.seconds(), fibreSeconds > 0 ? inversions / fibreSeconds : 0.0, peakResidentBytes() / 1e6,
          run.folder().string());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::FibresOptions options;
  CLI::App app{
      "Muscle weights and fibre directions per element from the muscles' NURBS volumes (paper section 4.3).\n"
      "Reads elements.h5 of hexflesh-voxelise; writes fibres.h5 and fibres.report.json."};
  options.addTo(app);
  app.add_option("--tolerance", options.tolerance, "Newton tolerance on |x - V(u)|, mm")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-fibres", [&] { return hexflesh::runFibres(options); });
}
