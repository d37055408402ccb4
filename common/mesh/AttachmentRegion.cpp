#include "hexflesh/mesh/AttachmentRegion.h"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

constexpr const char* kForms = "box:XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX (mm), vertices:I,J,… or mesh:PATH[,REACH_MM]";

std::vector<std::string> splitCommas(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  for (std::string part; std::getline(stream, part, ',');) parts.push_back(part);
  if (!text.empty() && text.back() == ',') parts.emplace_back();
  return parts;
}

double parseNumber(const std::string& text, const std::string& where) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value))
    throw Error(fmt::format("{}: '{}' is not a number", where, text));
  return value;
}

// The vertices within `reach` of the surface: its triangles binned in cubes of edge `reach`, each
// vertex tested against those of its cube and the 26 around it.
std::vector<std::int32_t> verticesNearSurface(const SurfaceMesh& muscle, const SurfaceMesh& surface, double reach) {
  std::map<std::array<std::int64_t, 3>, std::vector<std::int32_t>> cells;
  auto cellOf = [reach](const Eigen::Vector3d& p) {
    return std::array<std::int64_t, 3>{std::int64_t(std::floor(p.x() / reach)), std::int64_t(std::floor(p.y() / reach)),
                                       std::int64_t(std::floor(p.z() / reach))};
  };
  for (std::int32_t f = 0; f < std::int32_t(surface.triangles.size()); ++f) {
    Eigen::AlignedBox3d box;
    for (int c = 0; c < 3; ++c) box.extend(surface.vertices[std::size_t(surface.triangles[std::size_t(f)][c])]);
    const auto low = cellOf(box.min()), high = cellOf(box.max());
    if ((high[0] - low[0] + 1) * (high[1] - low[1] + 1) * (high[2] - low[2] + 1) > 1000000)
      throw Error(fmt::format("mesh '{}': a triangle spans more than a million cubes of {} mm: give a larger reach",
                              surface.name, reach));
    for (std::int64_t x = low[0]; x <= high[0]; ++x)
      for (std::int64_t y = low[1]; y <= high[1]; ++y)
        for (std::int64_t z = low[2]; z <= high[2]; ++z) cells[{x, y, z}].push_back(f);
  }
  std::vector<std::int32_t> near;
  for (std::int32_t v = 0; v < std::int32_t(muscle.vertices.size()); ++v) {
    const Eigen::Vector3d& p = muscle.vertices[std::size_t(v)];
    const auto cell = cellOf(p);
    bool found = false;
    for (int dx = -1; dx <= 1 && !found; ++dx)
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dz = -1; dz <= 1 && !found; ++dz) {
          const auto at = cells.find({cell[0] + dx, cell[1] + dy, cell[2] + dz});
          if (at == cells.end()) continue;
          for (const std::int32_t f : at->second) {
            const auto& t = surface.triangles[std::size_t(f)];
            if (pointTriangleDistance(p, surface.vertices[std::size_t(t[0])], surface.vertices[std::size_t(t[1])],
                                      surface.vertices[std::size_t(t[2])]) <= reach) {
              found = true;
              break;
            }
          }
        }
    if (found) near.push_back(v);
  }
  return near;
}

}  // namespace

AttachmentRegion parseAttachmentRegion(const std::string& text, const std::string& where) {
  AttachmentRegion region;
  region.description = text;
  const auto colon = text.find(':');
  const std::string kind = colon == std::string::npos ? text : text.substr(0, colon);
  const std::string rest = colon == std::string::npos ? std::string() : text.substr(colon + 1);
  const std::string context = fmt::format("{} '{}'", where, text);
  if (kind == "box") {
    const auto parts = splitCommas(rest);
    if (parts.size() != 6) throw Error(fmt::format("{}: a box needs 6 numbers, found {}", context, parts.size()));
    Eigen::Vector3d low, high;
    for (int a = 0; a < 3; ++a) {
      low[a] = parseNumber(parts[std::size_t(a)], context);
      high[a] = parseNumber(parts[std::size_t(a + 3)], context);
      if (!(low[a] < high[a]))
        throw Error(fmt::format("{}: the box's minimum {} must be below its maximum {} on axis {}", context, low[a],
                                high[a], "xyz"[a]));
    }
    region.box = Eigen::AlignedBox3d(low, high);
  } else if (kind == "vertices") {
    for (const auto& part : splitCommas(rest)) {
      const double id = parseNumber(part, context);
      if (id < 0 || id != std::floor(id) || id > 2e9)
        throw Error(fmt::format("{}: vertex id '{}' is not a non-negative integer", context, part));
      region.vertices.push_back(std::int32_t(id));
    }
    if (region.vertices.empty()) throw Error(fmt::format("{}: no vertex ids", context));
  } else if (kind == "mesh") {
    const std::filesystem::path file = *attachmentRegionFile(text);
    const auto comma = rest.find(',');
    if (file.empty()) throw Error(fmt::format("{}: no mesh path", context));
    if (comma != std::string::npos) {
      region.reach = parseNumber(rest.substr(comma + 1), context);
      if (!(region.reach > 0)) throw Error(fmt::format("{}: the reach {} mm must be positive", context, region.reach));
    }
    region.surface = loadSurfaceMesh(file, file.string());
  } else {
    throw Error(fmt::format("{}: expected {}", context, kForms));
  }
  return region;
}

std::optional<std::filesystem::path> attachmentRegionFile(const std::string& text) {
  if (text.rfind("mesh:", 0) != 0) return std::nullopt;
  const auto comma = text.find(',', 5);
  return std::filesystem::path(text.substr(5, comma == std::string::npos ? std::string::npos : comma - 5));
}

std::vector<std::int32_t> attachmentVertices(const SurfaceMesh& muscle, const AttachmentRegion& region) {
  std::vector<std::int32_t> selected;
  if (region.box) {
    for (std::int32_t v = 0; v < std::int32_t(muscle.vertices.size()); ++v)
      if (region.box->contains(muscle.vertices[std::size_t(v)])) selected.push_back(v);
  } else if (region.surface) {
    selected = verticesNearSurface(muscle, *region.surface, region.reach);
  } else {
    for (const std::int32_t v : region.vertices)
      if (v < 0 || std::size_t(v) >= muscle.vertices.size())
        throw Error(fmt::format("muscle '{}': attachment '{}': vertex id {} is out of range (the mesh has {} vertices)",
                                muscle.name, region.description, v, muscle.vertices.size()));
    selected = region.vertices;
    std::sort(selected.begin(), selected.end());
    selected.erase(std::unique(selected.begin(), selected.end()), selected.end());
  }
  if (selected.empty())
    throw Error(fmt::format(
        "muscle '{}': attachment '{}' does not touch the muscle (none of its {} vertices lies in it); give a region "
        "that holds the end of the muscle",
        muscle.name, region.description, muscle.vertices.size()));
  return selected;
}

double pointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denominator = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denominator) + ac * (vc * denominator))).norm();
}

}  // namespace hexflesh
