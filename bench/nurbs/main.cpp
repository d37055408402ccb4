// bench_nurbs: how fast V^-1(x) is, the inner loop of the fibres stage (paper section 4.3; issue 4).
//
//   bench_nurbs                      # three fitted muscles, samples 0.125 mm apart (0.5 mm elements, n = 4)
//   bench_nurbs --spacing 0.25 --threads 2
//
// Three muscle tubes (straight and tapered, bent along an arc, S-shaped) are fitted from in-memory meshes
// with fitNurbsMuscleTube and shrunk to volumes (Figure 7). Samples on a grid fill their bounding boxes;
// lines of samples along x are inverted in order, each sample warm-started from the previous one on its
// line, as the fibres stage does. Prints inversions per second (one thread, and --threads threads),
// mean Newton iterations and evaluations, failures, and the same for cold starts (lattice only).
#include <fmt/core.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <CLI/CLI.hpp>

#include <atomic>
#include <cmath>
#include <functional>

#include "BenchRunner.h"
#include "hexflesh/fit-muscle/NurbsFitMuscleTube.h"
#include "hexflesh/nurbs/NurbsFibreDirection.h"
#include "hexflesh/nurbs/NurbsInverse.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A closed tube mesh round the curve `axis(s)`, s in [0,1], radius `radius(s)`, capped at both ends.
SurfaceMesh tubeMesh(const std::string& name, const std::function<Eigen::Vector3d(double)>& axis,
                     const std::function<double(double)>& radius, int rings, int segments) {
  SurfaceMesh mesh;
  mesh.name = name;
  mesh.file = "in-memory";
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  for (int r = 0; r < rings; ++r) {
    const double s = r / double(rings - 1);
    const Eigen::Vector3d tangent = (axis(std::min(1.0, s + 1e-3)) - axis(std::max(0.0, s - 1e-3))).normalized();
    if (r == 0) {  // any direction across the first tangent; later rings transport it (no twist)
      Eigen::Index smallest = 0;
      tangent.cwiseAbs().minCoeff(&smallest);
      normal = Eigen::Vector3d::Unit(smallest);
    }
    normal = (normal - normal.dot(tangent) * tangent).normalized();
    const Eigen::Vector3d binormal = tangent.cross(normal);
    for (int k = 0; k < segments; ++k) {
      const double phi = 2 * kPi * k / segments;
      mesh.vertices.push_back(axis(s) + radius(s) * (std::cos(phi) * normal + std::sin(phi) * binormal));
    }
  }
  const int start = static_cast<int>(mesh.vertices.size());
  mesh.vertices.push_back(axis(0));
  mesh.vertices.push_back(axis(1));
  auto at = [&](int r, int k) { return r * segments + (k % segments); };
  for (int r = 0; r + 1 < rings; ++r)
    for (int k = 0; k < segments; ++k) {
      mesh.triangles.push_back({at(r, k), at(r, k + 1), at(r + 1, k + 1)});
      mesh.triangles.push_back({at(r, k), at(r + 1, k + 1), at(r + 1, k)});
    }
  for (int k = 0; k < segments; ++k) {
    mesh.triangles.push_back({start, at(0, k + 1), at(0, k)});
    mesh.triangles.push_back({start + 1, at(rings - 1, k), at(rings - 1, k + 1)});
  }
  return mesh;
}

struct Muscle {
  NurbsVolume volume;
  NurbsInverseLattice lattice;
  Eigen::AlignedBox3d box;
};

struct Line {
  int muscle;
  Eigen::Vector3d start;
  int samples;
};

struct Tally {
  std::atomic<long> inversions{0}, iterations{0}, evaluations{0}, failures{0};
};

// Inverts every sample of `lines` that `inside` marks, warm-starting from the previous inside sample
// of the same line (cold at the start of a run of inside samples).
void invertLines(const std::vector<Muscle>& muscles, const std::vector<Line>& lines,
                 const std::vector<std::vector<bool>>& inside, double spacing, const NurbsInverseOptions& options,
                 bool warm, Tally& tally, double* directionChecksum) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lines.size(), 16),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      long inversions = 0, iterations = 0, evaluations = 0, failures = 0;
                      double checksum = 0.0;
                      for (std::size_t l = range.begin(); l != range.end(); ++l) {
                        const Line& line = lines[l];
                        const Muscle& muscle = muscles[line.muscle];
                        NurbsInverse previous;
                        bool havePrevious = false;
                        for (int s = 0; s < line.samples; ++s) {
                          if (!inside[l][s]) {
                            havePrevious = false;
                            continue;
                          }
                          const Eigen::Vector3d x = line.start + Eigen::Vector3d(s * spacing, 0, 0);
                          const NurbsInverse result = warm && havePrevious
                                                          ? invertNurbsVolumeFrom(muscle.lattice, x, previous, options)
                                                          : invertNurbsVolume(muscle.lattice, x, options);
                          ++inversions;
                          iterations += result.iterations;
                          evaluations += result.evaluations;
                          if (!result.converged()) {
                            ++failures;
                            havePrevious = false;
                            continue;
                          }
                          Eigen::Vector3d direction;
                          if (nurbsFibreDirection(muscle.volume, result, direction)) checksum += direction.x();
                          previous = result;
                          havePrevious = true;
                        }
                      }
                      tally.inversions += inversions;
                      tally.iterations += iterations;
                      tally.evaluations += evaluations;
                      tally.failures += failures;
                      if (directionChecksum) *directionChecksum += checksum;  // only read for its side effect
                    });
}

int runBench(double spacing, int threads, double tolerance) {
  fmt::print("machine: {}\n", bench::machineDescription());
  fmt::print("scene: three fitted muscle tubes, samples {:.3f} mm apart, lines along x\n", spacing);
  std::vector<SurfaceMesh> meshes;
  meshes.push_back(tubeMesh(
      "straight", [](double s) { return Eigen::Vector3d(0, 0, 60 * s); },
      [](double s) { return 3.0 + 5.0 * std::sin(kPi * (0.1 + 0.8 * s)); }, 121, 64));
  meshes.push_back(tubeMesh(
      "arc", [](double s) { return Eigen::Vector3d(40 + 45 * std::cos(1.4 * s), 45 * std::sin(1.4 * s), 0); },
      [](double s) { return 3.0 + 2.0 * std::sin(kPi * s); }, 161, 64));
  meshes.push_back(tubeMesh(
      "s-shape", [](double s) { return Eigen::Vector3d(-30 + 10 * std::sin(2 * kPi * s), 10 * s, 50 * s); },
      [](double s) { return 2.5 + 2.5 * std::sin(kPi * (0.05 + 0.9 * s)); }, 161, 64));
  std::vector<Muscle> muscles;
  for (const auto& mesh : meshes) {
    Muscle muscle;
    FitMuscleTubeReport report;
    muscle.volume = makeNurbsVolumeFromSurface(fitNurbsMuscleTube(mesh, FitMuscleTubeOptions{}, {}, &report));
    Stopwatch latticeClock;
    muscle.lattice = buildNurbsInverseLattice(muscle.volume);
    for (const auto& point : muscle.lattice.points) muscle.box.extend(point);
    muscle.box.extend(muscle.box.min() - Eigen::Vector3d::Constant(1.0));
    muscle.box.extend(muscle.box.max() + Eigen::Vector3d::Constant(1.0));
    fmt::print("muscle {}: {} x {} x {} control points, fit max deviation {:.3f} mm, lattice {} points in {:.2f} ms\n",
               mesh.name, muscle.volume.counts[0], muscle.volume.counts[1], muscle.volume.counts[2],
               report.maxFitDeviation, muscle.lattice.points.size(), 1e3 * latticeClock.seconds());
    muscles.push_back(std::move(muscle));
  }
  std::vector<Line> lines;
  for (int m = 0; m < static_cast<int>(muscles.size()); ++m) {
    const auto& box = muscles[m].box;
    const int samples = static_cast<int>(std::floor(box.sizes().x() / spacing)) + 1;
    for (double y = box.min().y(); y <= box.max().y(); y += spacing)
      for (double z = box.min().z(); z <= box.max().z(); z += spacing)
        lines.push_back({m, Eigen::Vector3d(box.min().x(), y, z), samples});
  }
  // Which samples are inside: the fibres stage learns it from voxelise; here a first (untimed) pass of
  // cold inversions over the whole boxes decides, with every core.
  NurbsInverseOptions options;
  options.tolerance = tolerance;
  std::vector<std::vector<bool>> inside(lines.size());
  Stopwatch classifyClock;
  tbb::parallel_for(std::size_t(0), lines.size(), [&](std::size_t l) {
    const Line& line = lines[l];
    inside[l].assign(line.samples, false);
    NurbsInverse previous;
    bool havePrevious = false;
    for (int s = 0; s < line.samples; ++s) {
      const Eigen::Vector3d x = line.start + Eigen::Vector3d(s * spacing, 0, 0);
      const Muscle& muscle = muscles[line.muscle];
      const NurbsInverse result = havePrevious ? invertNurbsVolumeFrom(muscle.lattice, x, previous, options)
                                               : invertNurbsVolume(muscle.lattice, x, options);
      inside[l][s] = result.converged();
      havePrevious = result.converged();
      if (havePrevious) previous = result;
    }
  });
  long insideCount = 0;
  for (const auto& flags : inside)
    for (bool flag : flags) insideCount += flag;
  fmt::print("{} lines, {} samples inside the muscles (classified in {:.1f} s)\n", lines.size(), insideCount,
             classifyClock.seconds());
  fmt::print("tolerance {:g} mm, iteration cap {}, cold starts {}\n", options.tolerance, options.maxIterations,
             options.coldStarts);

  auto measure = [&](const char* label, int threadCount, bool warm, const std::vector<Line>& subset,
                     const std::vector<std::vector<bool>>& subsetInside) {
    double best = 1e300;
    Tally kept;
    for (int repeat = 0; repeat < 3; ++repeat) {
      Tally tally;
      double checksum = 0.0;
      tbb::task_arena arena(threadCount);
      Stopwatch clock;
      arena.execute([&] {
        invertLines(muscles, subset, subsetInside, spacing, options, warm, tally,
                    threadCount == 1 ? &checksum : nullptr);
      });
      const double seconds = clock.seconds();
      if (seconds < best) {
        best = seconds;
        kept.inversions = tally.inversions.load();
        kept.iterations = tally.iterations.load();
        kept.evaluations = tally.evaluations.load();
        kept.failures = tally.failures.load();
      }
    }
    const double n = static_cast<double>(kept.inversions.load());
    fmt::print(
        "{:<28} {} thread(s): {:>10.0f} inversions/s ({:.1f} ns each), mean iterations {:.3f}, mean evaluations "
        "{:.3f}, "
        "failures {} of {:.0f}, best of 3 {:.3f} s\n",
        label, threadCount, n / best, 1e9 * best / n, kept.iterations.load() / n, kept.evaluations.load() / n,
        kept.failures.load(), n, best);
    return n / best;
  };
  measure("warm starts along lines", 1, true, lines, inside);
  const double parallelRate = measure("warm starts along lines", threads, true, lines, inside);
  // Cold: every 8th line, every sample from the lattice.
  std::vector<Line> coldLines;
  std::vector<std::vector<bool>> coldInside;
  for (std::size_t l = 0; l < lines.size(); l += 8) {
    coldLines.push_back(lines[l]);
    coldInside.push_back(inside[l]);
  }
  measure("cold starts (lattice)", 1, false, coldLines, coldInside);
  fmt::print(
      "at the {}-thread warm rate, 500k elements x 64 samples all inside muscles (32M inversions) take {:.2f} s\n",
      threads, 32e6 / parallelRate);
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  double spacing = 0.125, tolerance = 1e-9;
  int threads = 2;
  CLI::App app{"Benchmark of the NURBS volume inversion V^-1(x) of the fibres stage."};
  app.add_option("--spacing", spacing, "sample spacing, mm (0.125 = 0.5 mm elements with n = 4)")
      ->capture_default_str();
  app.add_option("--threads", threads, "threads for the parallel figure")->capture_default_str();
  app.add_option("--tolerance", tolerance, "Newton tolerance, mm")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_nurbs", [&] { return hexflesh::runBench(spacing, threads, tolerance); });
}
