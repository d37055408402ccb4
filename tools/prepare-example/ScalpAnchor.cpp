#include "ScalpAnchor.h"

#include <fmt/core.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "hexflesh/mesh/MeshComponents.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/model/Materials.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"

namespace hexflesh::prepare {
namespace {

double youngsModulus(const char* name) {
  for (const Material& m : defaultTissueMaterials())
    if (m.name == name) return m.youngsModulus;
  throw Error(fmt::format("no default material '{}'", name));
}

/// Points (y, z) at most 0.1 mm apart along the segments where the triangles cross the plane x = `x`
/// (the meshes' triangles are millimetres wide: their edges' crossings alone leave angles with only the
/// inner table's).
void addPlaneSection(const SurfaceMesh& mesh, double x, std::vector<Eigen::Vector2d>& points) {
  for (const auto& t : mesh.triangles) {
    Eigen::Vector2d ends[2];
    int found = 0;
    for (int e = 0; e < 3 && found < 2; ++e) {
      const Eigen::Vector3d& a = mesh.vertices[t[e]];
      const Eigen::Vector3d& b = mesh.vertices[t[(e + 1) % 3]];
      if ((a.x() < x) == (b.x() < x)) continue;
      const double s = (x - a.x()) / (b.x() - a.x());
      ends[found++] = Eigen::Vector2d(a.y() + s * (b.y() - a.y()), a.z() + s * (b.z() - a.z()));
    }
    if (found < 2) continue;
    const int pieces = std::max(1, int(std::ceil((ends[1] - ends[0]).norm() / 0.1)));
    for (int i = 0; i <= pieces; ++i) points.push_back(ends[0] + (ends[1] - ends[0]) * (double(i) / pieces));
  }
}

/// Length of the vault's outer table in the section, from the back at height `backZ` over the top to
/// the front at height `frontZ`: seen from the centre (the section's middle in y, at `backZ`), the
/// outermost point of each half-degree of angle, joined in order.
double vaultArc(const std::vector<Eigen::Vector2d>& section, double backZ, double frontZ) {
  double low = section.front().x(), high = low;
  for (const auto& p : section) low = std::min(low, p.x()), high = std::max(high, p.x());
  const Eigen::Vector2d centre(0.5 * (low + high), backZ);
  std::map<int, Eigen::Vector2d> outermost;  // by bin of the angle from +y (the back) over +z
  for (const auto& p : section) {
    const Eigen::Vector2d d = p - centre;
    const double angle = std::atan2(d.y(), d.x()) * 180.0 / M_PI;
    if (angle < 0.0) continue;
    const int bin = int(angle / 0.5);
    auto [slot, added] = outermost.emplace(bin, p);
    if (!added && d.squaredNorm() > (slot->second - centre).squaredNorm()) slot->second = p;
  }
  double arc = 0;
  const Eigen::Vector2d* previous = nullptr;
  for (const auto& [bin, p] : outermost) {
    if (bin * 0.5 > 90.0 && p.y() < frontZ) {
      // The front: stop where the outer table comes down to the cut's height.
      if (previous) {
        const double s = (previous->y() - frontZ) / (previous->y() - p.y());
        arc += s * (p - *previous).norm();
      }
      return arc;
    }
    if (previous) arc += (p - *previous).norm();
    previous = &p;
  }
  throw Error(fmt::format("the vault's section never comes down to z = {:.2f} in front", frontZ));
}

}  // namespace

ScalpAnchor deriveScalpAnchor(const std::filesystem::path& source, double midline, double cutTop, double cutWidth,
                              double tissueThickness, double galeaThickness) {
  ScalpAnchor anchor;
  anchor.galeaThickness = galeaThickness;
  anchor.cutWidth = cutWidth;
  anchor.tissueThickness = tissueThickness;
  anchor.tendonModulus = youngsModulus("tendon");
  anchor.muscleModulus = youngsModulus("muscle");

  double occipitalisTop = -1e300;
  for (const char* fma : {"FMA46761", "FMA46762"}) {
    const SurfaceMesh belly = loadSurfaceMesh(source / (std::string(fma) + ".stl"), fma);
    const double volume = enclosedVolume(belly), area = surfaceArea(belly);
    if (!(volume > 0.0)) throw Error(fmt::format("{}: the occipitalis encloses no volume", belly.file.string()));
    double xLow = 1e300, xHigh = -1e300;
    for (const auto& v : belly.vertices) {
      xLow = std::min(xLow, v.x()), xHigh = std::max(xHigh, v.x());
      occipitalisTop = std::max(occipitalisTop, v.z());
    }
    anchor.occipitalisThickness += 0.5 * 2.0 * volume / area;
    anchor.occipitalisLength += 0.5 * area / (2.0 * (xHigh - xLow));
    anchor.occipitalisWidth += xHigh - xLow;
  }

  std::vector<Eigen::Vector2d> section;
  for (const char* fma : {"FMA52734", "FMA52788", "FMA52789", "FMA52735"})
    addPlaneSection(loadSurfaceMesh(source / (std::string(fma) + ".stl"), fma), midline, section);
  if (section.empty()) throw Error(fmt::format("the plane x = {} misses the skull's bones", midline));
  anchor.galeaLength = vaultArc(section, occipitalisTop, cutTop);

  const double compliance = anchor.galeaLength / (anchor.tendonModulus * anchor.galeaThickness) +
                            (anchor.cutWidth / anchor.occipitalisWidth) * anchor.occipitalisLength /
                                (anchor.muscleModulus * anchor.occipitalisThickness);
  anchor.stiffness = 1.0 / (compliance * anchor.tissueThickness);
  logInfo(
      "scalp anchor: galea {:.1f} mm over the vault ({:.1f} mm thick), occipitalis {:.2f} mm thick, {:.1f} mm long, "
      "{:.1f} mm wide in all; stiffness {:.4g} MPa/mm",
      anchor.galeaLength, anchor.galeaThickness, anchor.occipitalisThickness, anchor.occipitalisLength,
      anchor.occipitalisWidth, anchor.stiffness);
  return anchor;
}

}  // namespace hexflesh::prepare
