#include "hexflesh/wrinkles/PointCacheFrame.h"

#include <fmt/core.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/PointCacheHeader.h"

namespace hexflesh {
SurfaceMesh readPointCacheFrame(const std::filesystem::path& path, std::int64_t frame, const SurfaceMesh& topology,
                                const std::string& name) {
  std::ifstream input(path, std::ios::binary);
  if (!input) throw Error(fmt::format("{}: cannot open the point cache of surface '{}'", path.string(), name));
  return readPointCacheFrame(input, path.string(), frame, topology, name);
}

SurfaceMesh readPointCacheFrame(std::istream& input, const std::string& where, std::int64_t frame,
                                const SurfaceMesh& topology, const std::string& name) {
  input.seekg(0, std::ios::end);
  const auto fileBytes = static_cast<std::uint64_t>(std::streamoff(input.tellg()));
  input.seekg(0);
  PointCacheHeader header;
  constexpr std::uint64_t kHeaderBytes = sizeof(header);
  if (fileBytes < kHeaderBytes || !input.read(reinterpret_cast<char*>(&header), kHeaderBytes))
    throw Error(fmt::format("{}: {} bytes, shorter than a PC2 header ({} bytes)", where, fileBytes, kHeaderBytes));
  if (!header.hasSignature()) throw Error(fmt::format("{}: not a PC2 point cache (no POINTCACHE2 signature)", where));
  if (header.version != 1)
    throw Error(fmt::format("{}: PC2 version {}, only version 1 is read", where, header.version));
  const std::int32_t points = header.points, samples = header.samples;
  if (points < 0 || std::uint64_t(points) != topology.vertices.size())
    throw Error(fmt::format("{}: {} points per frame, but surface '{}' ({}) has {} vertices", where, points, name,
                            topology.file.string(), topology.vertices.size()));
  const std::uint64_t frameBytes = std::uint64_t(points) * 3 * sizeof(float);
  if (samples < 0 || fileBytes != kHeaderBytes + std::uint64_t(samples) * frameBytes)
    throw Error(fmt::format("{}: {} bytes, not the header's {} frames of {} points ({} bytes): truncated or padded",
                            where, fileBytes, samples, points, kHeaderBytes + std::uint64_t(samples) * frameBytes));
  const std::int64_t chosen = frame < 0 ? std::int64_t(samples) + frame : frame;
  if (samples == 0) throw Error(fmt::format("{}: frame {} asked for, the cache holds no frame", where, frame));
  if (chosen < 0 || chosen >= samples)
    throw Error(fmt::format("{}: frame {} asked for, the cache holds {} frames (0 to {})", where, frame, samples,
                            std::int64_t(samples) - 1));

  std::vector<float> values(std::size_t(points) * 3);
  input.seekg(std::streamoff(kHeaderBytes + std::uint64_t(chosen) * frameBytes));
  if (!input.read(reinterpret_cast<char*>(values.data()), std::streamsize(frameBytes)))
    throw Error(fmt::format("{}: cannot read frame {}", where, chosen));
  SurfaceMesh mesh = topology;
  mesh.name = name;
  mesh.file = where;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3d p(values[3 * v], values[3 * v + 1], values[3 * v + 2]);
    if (!p.allFinite())
      throw Error(fmt::format("{}: frame {} moves vertex {} to a non-finite position", where, chosen, v));
    mesh.vertices[v] = p;
  }
  return mesh;
}

}  // namespace hexflesh
