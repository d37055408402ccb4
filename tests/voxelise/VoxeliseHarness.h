#pragma once
// Runs voxelisation on in-memory volumes through the same planning the voxelise stage uses, one
// surface per volume.
#include "hexflesh/sampling/VoxeliseVolumes.h"

namespace hexflesh::test {

struct TestVolume {
  SurfaceMesh mesh;
  int level;
};

/// With `byWinding`, every surface's inside is decided by its winding number; else by parity.
inline VoxelModel voxelise(const std::vector<TestVolume>& volumes, const GridSpec& grid, ChunkSpec chunk = {},
                           VoxeliseStatistics* stats = nullptr, bool byWinding = false) {
  std::vector<const SurfaceMesh*> meshes;
  std::vector<VolumeBounds> bounds;
  std::vector<int> levels;
  for (std::size_t v = 0; v < volumes.size(); ++v) {
    meshes.push_back(&volumes[v].mesh);
    bounds.push_back({volumes[v].mesh.name, volumes[v].level, {int(v)}});
    levels.push_back(volumes[v].level);
  }
  VoxeliseSetup setup = planVoxelise(meshes, bounds, grid, chunk);
  const SurfaceWindings windings(meshes, std::vector<bool>(meshes.size(), byWinding));
  setup.windings = &windings;
  RayScene scene(meshes);
  return voxeliseVolumes(scene, LevelRules(levels), setup, stats);
}

inline GridSpec cubes(double size, int samples = 4, double threshold = 0.5) {
  GridSpec grid;
  grid.voxelSize = {size, size, size};
  grid.samplesPerAxis = samples;
  grid.minInsideFraction = threshold;
  return grid;
}

}  // namespace hexflesh::test
