#include "BenchScenes.h"

#include <fmt/core.h>

#include <cmath>
#include <fstream>

#include "hexflesh/fit-muscle/NurbsFitMuscleTube.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/mesh/WriteBinaryStl.h"
#include "hexflesh/nurbs/NurbsFile.h"
#include "hexflesh/util/Error.h"

namespace hexflesh::bench {
namespace {

/// A closed surface over a (rows+1) x (columns+1) grid of points `outer(r, c)` and `inner(r, c)`,
/// joined along the grid's border: a curved slab. Outer faces outward; inner faces the other way.
template <typename Outer, typename Inner>
SurfaceMesh slab(const std::string& name, int rows, int columns, Outer outer, Inner inner) {
  SurfaceMesh mesh;
  mesh.name = name;
  const int stride = columns + 1, layer = (rows + 1) * stride;
  for (int r = 0; r <= rows; ++r)
    for (int c = 0; c <= columns; ++c) mesh.vertices.push_back(outer(r, c));
  for (int r = 0; r <= rows; ++r)
    for (int c = 0; c <= columns; ++c) mesh.vertices.push_back(inner(r, c));
  const auto at = [&](int side, int r, int c) { return side * layer + r * stride + c; };
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      mesh.triangles.push_back({at(0, r, c), at(0, r, c + 1), at(0, r + 1, c + 1)});
      mesh.triangles.push_back({at(0, r, c), at(0, r + 1, c + 1), at(0, r + 1, c)});
      mesh.triangles.push_back({at(1, r, c), at(1, r + 1, c + 1), at(1, r, c + 1)});
      mesh.triangles.push_back({at(1, r, c), at(1, r + 1, c), at(1, r + 1, c + 1)});
    }
  // The border, walked once around with the outside on the left when seen from outside.
  std::vector<std::pair<int, int>> border;
  for (int c = 0; c < columns; ++c) border.push_back({0, c});
  for (int r = 0; r < rows; ++r) border.push_back({r, columns});
  for (int c = columns; c > 0; --c) border.push_back({rows, c});
  for (int r = rows; r > 0; --r) border.push_back({r, 0});
  for (std::size_t b = 0; b < border.size(); ++b) {
    const auto [r0, c0] = border[b];
    const auto [r1, c1] = border[(b + 1) % border.size()];
    mesh.triangles.push_back({at(0, r0, c0), at(1, r0, c0), at(1, r1, c1)});
    mesh.triangles.push_back({at(0, r0, c0), at(1, r1, c1), at(0, r1, c1)});
  }
  return mesh;
}

/// A closed tube of `radius` around the curve `centre(s)`, s in [0, 1], with flat end caps.
template <typename Centre>
SurfaceMesh tube(const std::string& name, double radius, int stations, int around, Centre centre) {
  SurfaceMesh mesh;
  mesh.name = name;
  for (int s = 0; s <= stations; ++s) {
    const double t = double(s) / stations, h = 1e-4;
    const Eigen::Vector3d p = centre(t);
    const Eigen::Vector3d tangent = (centre(std::min(1.0, t + h)) - centre(std::max(0.0, t - h))).normalized();
    const Eigen::Vector3d side = tangent.cross(p.normalized()).normalized();  // along the shell
    const Eigen::Vector3d up = side.cross(tangent);
    for (int a = 0; a < around; ++a) {
      const double phi = 2 * M_PI * a / around;
      mesh.vertices.push_back(p + radius * (std::cos(phi) * side + std::sin(phi) * up));
    }
  }
  const int first = int(mesh.vertices.size());
  mesh.vertices.push_back(centre(0.0));
  mesh.vertices.push_back(centre(1.0));
  const auto ring = [&](int s, int a) { return s * around + (a % around); };
  for (int s = 0; s < stations; ++s)
    for (int a = 0; a < around; ++a) {
      mesh.triangles.push_back({ring(s, a), ring(s + 1, a), ring(s + 1, a + 1)});
      mesh.triangles.push_back({ring(s, a), ring(s + 1, a + 1), ring(s, a + 1)});
    }
  for (int a = 0; a < around; ++a) {
    mesh.triangles.push_back({first, ring(0, a), ring(0, a + 1)});
    mesh.triangles.push_back({first + 1, ring(stations, a + 1), ring(stations, a)});
  }
  // Make the orientation outward whichever way the frame turned.
  double volume = 0;
  for (const auto& t : mesh.triangles)
    volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  if (volume < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw Error(fmt::format("{}: cannot write", path.string()));
}

}  // namespace

std::filesystem::path skinBlockModel() {
  return std::filesystem::path(HEXFLESH_SOURCE_DIR) / "data/small/skin_block/model.yaml";
}

std::filesystem::path writeArmadilloScene(const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder);
  SurfaceMesh armadillo = loadSurfaceMesh(std::filesystem::path(HEXFLESH_REAL_DATA) / "armadillo.obj", "armadillo");
  double volume = 0;
  for (const auto& t : armadillo.triangles)
    volume += armadillo.vertices[t[0]].dot(armadillo.vertices[t[1]].cross(armadillo.vertices[t[2]])) / 6.0;
  // 15,000 elements of 2.5 mm: about 15,000 × 2.5³ mm³ of armadillo.
  const double scale = std::cbrt(15000.0 * 2.5 * 2.5 * 2.5 / volume);
  for (auto& p : armadillo.vertices) p *= scale;
  writeBinaryStl(armadillo, folder / "armadillo.stl");
  writeText(folder / "model.yaml", R"(# Stanford armadillo scaled to about 15,000 elements of 2.5 mm (paper, Table 2).
units: {length: mm, time: ms, mass: g}
surfaces: {armadillo: armadillo.stl}
volumes:
  - {name: body, level: 0, surfaces: [armadillo], material: muscle}
grid: {voxel_size: 2.5, samples_per_axis: 10}
)");
  return folder / "model.yaml";
}

std::filesystem::path writeFaceScene(const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder);
  constexpr double kSkinRadius = 90.0, kTissue = 6.0, kHalfWidth = 55.0;
  constexpr int kCells = 220;  // 0.5 mm facets across the shell
  const auto onSphere = [&](double radius, int r, int c) -> Eigen::Vector3d {
    const double x = -kHalfWidth + 2 * kHalfWidth * c / kCells, y = -kHalfWidth + 2 * kHalfWidth * r / kCells;
    return Eigen::Vector3d(x, y, std::sqrt(kSkinRadius * kSkinRadius - x * x - y * y)) * (radius / kSkinRadius);
  };
  const SurfaceMesh tissue = slab(
      "tissue", kCells, kCells, [&](int r, int c) { return onSphere(kSkinRadius, r, c); },
      [&](int r, int c) { return onSphere(kSkinRadius - kTissue, r, c); });
  writeBinaryStl(tissue, folder / "tissue.stl");
  // The skull: a 1 mm slab right under the tissue (the surface the tissue slides over in later stages).
  writeBinaryStl(slab(
                     "skull", kCells, kCells, [&](int r, int c) { return onSphere(kSkinRadius - kTissue, r, c); },
                     [&](int r, int c) { return onSphere(kSkinRadius - kTissue - 1.0, r, c); }),
                 folder / "skull.stl");
  // The outer skin surface for the layers stage: the tissue's outer cap alone, an open mesh facing out.
  {
    SurfaceMesh outer;
    outer.name = "skin_outer";
    for (int r = 0; r <= kCells; ++r)
      for (int c = 0; c <= kCells; ++c) outer.vertices.push_back(onSphere(kSkinRadius, r, c));
    const auto vertex = [&](int r, int c) { return std::int32_t(r * (kCells + 1) + c); };
    for (int r = 0; r < kCells; ++r)
      for (int c = 0; c < kCells; ++c) {
        outer.triangles.push_back({vertex(r, c), vertex(r, c + 1), vertex(r + 1, c + 1)});
        outer.triangles.push_back({vertex(r, c), vertex(r + 1, c + 1), vertex(r + 1, c)});
      }
    writeBinaryStl(outer, folder / "skin_outer.stl");
  }
  // Three muscles at mid-depth, 1.5 mm in radius, along arcs across the shell; two of them cross.
  const double depth = kSkinRadius - kTissue / 2;
  const auto arc = [&](Eigen::Vector3d from, Eigen::Vector3d to) {
    return [=](double s) {
      const Eigen::Vector3d p = ((1 - s) * from + s * to);
      return Eigen::Vector3d(p.x(), p.y(), std::sqrt(depth * depth - p.x() * p.x() - p.y() * p.y()));
    };
  };
  // Each muscle also gets the NURBS surface hexflesh-fit-muscle would make of it, for the fibres stage.
  const std::pair<std::string, SurfaceMesh> muscles[] = {
      {"muscle_a", tube("frontalis", 1.5, 160, 24, arc({-40, -30, 0}, {-35, 40, 0}))},
      {"muscle_b", tube("procerus", 1.5, 160, 24, arc({-10, -45, 0}, {20, 45, 0}))},
      {"muscle_c", tube("corrugator", 1.5, 160, 24, arc({-30, 10, 0}, {45, 0, 0}))}};
  for (const auto& [file, mesh] : muscles) {
    writeBinaryStl(mesh, folder / (file + ".stl"));
    writeNurbsSurface(fitNurbsMuscleTube(mesh, FitMuscleTubeOptions{}), folder / (file + ".nurbs"));
  }
  writeText(folder / "model.yaml",
            R"(# Face-scale benchmark scene: 6 mm of tissue on a sphere of radius 90 mm, three muscles.
units: {length: mm, time: ms, mass: g}
surfaces:
  tissue: tissue.stl
  skull: skull.stl
  muscle_a: muscle_a.stl
  muscle_b: muscle_b.stl
  muscle_c: muscle_c.stl
  skin_outer: skin_outer.stl
volumes:
  - {name: tissue, level: 0, surfaces: [tissue], material: hypodermis}
  - {name: frontalis, level: 1, surfaces: [muscle_a], material: muscle, muscle: {max_active_stress: 0.1, nurbs: muscle_a.nurbs}}
  - {name: procerus, level: 1, surfaces: [muscle_b], material: muscle, muscle: {max_active_stress: 0.1, nurbs: muscle_b.nurbs}}
  - {name: corrugator, level: 1, surfaces: [muscle_c], material: muscle, muscle: {max_active_stress: 0.1, nurbs: muscle_c.nurbs}}
grid: {voxel_size: 0.5, samples_per_axis: 4}
layers:
  volume: tissue
  outer_surface: skin_outer
  epidermis: {material: stratum_corneum, thickness: 0.02}
  layers:
    - {name: dermis, material: dermis, start_depth: 0.02, thickness: 1.8}
# The tissue slides over the skull; the cut edges of the shell (within 0.1 mm of x, y = ±55) are rigid.
boundary:
  surfaces:
    - {surface: skull, kind: sliding, placement: external, max_angle: 90}
  rigid_regions:
    - {name: edges, outside_box: {min: [-54.9, -54.9, 0], max: [54.9, 54.9, 100]}}
)");
  return folder / "model.yaml";
}

}  // namespace hexflesh::bench
