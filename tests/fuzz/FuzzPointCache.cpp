// Fuzz target: a PC2 point cache (hexflesh-simulate's surfaces/<name>.pc2) through readPointCacheFrame,
// as hexflesh-wrinkles reads one onto a rest surface of four vertices: its first, second and last
// frames. Any input must read or give a hexflesh::Error; anything else is a bug.
#include <cstdint>
#include <sstream>
#include <string>

#include "hexflesh/util/Error.h"
#include "hexflesh/wrinkles/PointCacheFrame.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hexflesh::SurfaceMesh rest;
  rest.name = "rest";
  rest.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  rest.triangles = {{0, 1, 2}, {1, 3, 2}};
  for (const std::int64_t frame : {0, 1, -1}) {
    std::istringstream input(std::string(reinterpret_cast<const char*>(data), size), std::ios::binary);
    try {
      const hexflesh::SurfaceMesh moved = hexflesh::readPointCacheFrame(input, "fuzz.pc2", frame, rest, "fuzz");
      if (moved.vertices.size() != rest.vertices.size() || moved.triangles != rest.triangles) __builtin_trap();
    } catch (const hexflesh::Error&) {
    }
  }
  return 0;
}
