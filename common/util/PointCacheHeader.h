#pragma once
// The header of a PC2 point cache (Blender, Maya, Houdini), as hexflesh-simulate writes it and
// hexflesh-wrinkles reads it (docs/solver.md, "Outputs"): then float32 xyz per point per frame.
#include <cstdint>
#include <cstring>

namespace hexflesh {

struct PointCacheHeader {
  char signature[12] = {'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '2', '\0'};
  std::int32_t version = 1;
  std::int32_t points = 0;  ///< per frame
  float startFrame = 0.0f;
  float sampleRate = 1.0f;
  std::int32_t samples = 0;  ///< frames

  bool hasSignature() const { return std::memcmp(signature, PointCacheHeader{}.signature, sizeof(signature)) == 0; }
};
static_assert(sizeof(PointCacheHeader) == 32, "the PC2 header is 32 bytes, without padding");

}  // namespace hexflesh
