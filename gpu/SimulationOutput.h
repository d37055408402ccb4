#pragma once
// The outputs of a run in its work directory: sim.h5 (frames, chunked and compressed), sim.xdmf (so
// ParaView plays sim.h5 as an animation), and for every bound visual surface one PC2 point cache
// (Blender, Maya, Houdini) with the OBJ of the surface at rest that gives it its triangles; on request
// an OBJ per frame, and a glTF binary with the frames as morph targets (web pages, Unreal, game
// engines). Layout: docs/solver.md, "Outputs".
#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/Solver.h"
#include "hexflesh/util/AtomicOutput.h"

namespace hexflesh::solver {

/// The optional outputs of a run.
struct SurfaceExports {
  bool objFrames = false;          ///< surfaces/<name>/<name>_NNNNN.obj, every frame as text (the PC2 has the same)
  bool gltf = false;               ///< surfaces/<name>.glb per bound surface (writeAnimatedSurfaceGlb)
  bool gltfStressColours = false;  ///< with vertex colours of the last frame's von Mises stress
  double gltfSecondsPerMs = 1e-3;  ///< the animation's seconds per simulated ms (AnimatedSurface)
};

class SimulationOutput {
 public:
  /// Creates the outputs under temporary names registered with `output`; `metadata` (name → value)
  /// becomes root attributes of sim.h5 (the options that took effect).
  SimulationOutput(const std::filesystem::path& workDirectory, const SolverModel& model, AtomicOutput& output,
                   const std::map<std::string, std::string>& textMetadata,
                   const std::map<std::string, double>& numberMetadata, const SurfaceExports& exports = {});
  ~SimulationOutput();
  SimulationOutput(const SimulationOutput&) = delete;
  SimulationOutput& operator=(const SimulationOutput&) = delete;

  /// A frame made ready to store: its sim.h5 rows compressed and its bound surfaces deformed.
  struct PreparedFrame {
    std::int64_t step = 0;
    double time = 0, kineticEnergy = 0, strainEnergy = 0, hourglassEnergy = 0, maxDisplacement = 0;
    TableFile::CompressedRow displacement, vonMises;
    std::vector<std::vector<std::array<double, 3>>> surfacePositions;  ///< per bound surface, deformBoundSurface
    std::vector<float> vonMisesValues;                                 ///< for the glTF stress colours only
  };
  /// The work of a frame that touches no file: may run on one thread while storeFrame stores the frame
  /// before it on another.
  PreparedFrame prepareFrame(const Frame& frame) const;
  /// Stores frames in the order prepareFrame made them.
  void storeFrame(const PreparedFrame& frame);
  void writeFrame(const Frame& frame) { storeFrame(prepareFrame(frame)); }
  /// Closes sim.h5, completes the PC2 headers and writes sim.xdmf (and the glTF files) for the frames
  /// written so far.
  void finish();
  std::int64_t frameCount() const { return frames_; }

 private:
  void writeGlbFiles();

  std::filesystem::path workDirectory_;
  const SolverModel& model_;
  AtomicOutput& output_;
  std::unique_ptr<TableFile> table_;
  std::filesystem::path tablePath_, xdmfPath_;
  struct SurfaceStream {
    std::filesystem::path folder;
    std::FILE* pointCache = nullptr;
    // Kept for the glTF file only.
    std::vector<std::array<float, 3>> rest;
    std::vector<std::vector<std::array<float, 3>>> frames;
  };
  std::vector<SurfaceStream> surfaces_;
  SurfaceExports exports_;
  std::vector<float> lastVonMises_;  ///< MPa per element, of the last frame written
  std::vector<double> frameTimes_;
  std::int64_t frames_ = 0;
  bool finished_ = false;
};

/// Deformed position of every vertex of a bound surface (trilinear interpolation and extrapolation in
/// its element, paper eq. 6; blended, the blend's weighted sum of that over its elements).
std::vector<std::array<double, 3>> deformBoundSurface(const SolverModel& model, const BoundSurface& surface,
                                                      const std::vector<Vec4>& displacement);

}  // namespace hexflesh::solver
