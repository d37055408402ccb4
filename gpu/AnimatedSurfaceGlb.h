#pragma once
// A bound surface over a run's frames as one glTF 2.0 binary file (.glb, Khronos), which Blender, Maya,
// Houdini, Unreal, game engines and three.js import with its animation (docs/solver.md, "glTF").
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hexflesh::solver {

struct AnimatedSurface {
  std::string name;
  std::vector<std::array<float, 3>> rest;                 ///< mm, the surface with no displacement
  std::vector<std::array<std::int32_t, 3>> triangles;     ///< vertex indices, counter-clockwise outward
  std::vector<std::vector<std::array<float, 3>>> frames;  ///< mm, every vertex at each frame
  std::vector<double> frameTimes;                         ///< ms, strictly increasing, one per frame
  std::vector<std::array<float, 3>> colours;              ///< linear RGB in [0, 1] per vertex; empty: none
  double secondsPerMs = 1e-3;                             ///< animation time per simulated ms: 1e-3 plays in real time
};

/// Writes `surface` to `path`: one mesh of the rest positions with area-weighted vertex normals, one
/// morph target per frame (POSITION, the frame minus the rest), and an animation "simulation" whose
/// weights step (STEP interpolation) from one frame's target to the next at the frame times, in seconds
/// as glTF counts time (ms × secondsPerMs: real time by default, a contraction of a few ms then lasting a
/// few ms; 1 stretches one simulated ms to one second). The targets are named `frame_NNNNN` (mesh extras
/// `targetNames`), and the frame times in ms go into the mesh extras as `frameTimesMs`. Throws Error naming the file on
/// a surface that is not consistent or on a write that fails.
void writeAnimatedSurfaceGlb(const std::filesystem::path& path, const AnimatedSurface& surface);

}  // namespace hexflesh::solver
