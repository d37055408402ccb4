// hexflesh-simulate: runs the TLED solver on model.h5 with the loading of a scenario file.
//
// Sample runs:
//   hexflesh-simulate --model work/model.h5 --work work/sim --scenario contraction.json
//   hexflesh-simulate --model work/model.h5 --work work/sim --backend cpu --duration 20 --frame-every 0.5
#include <CLI/CLI.hpp>

#include "hexflesh/solver/Simulation.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"
#include "hexflesh/util/StageLock.h"

int main(int argc, char** argv) {
  return hexflesh::runMain("hexflesh-simulate", [&]() -> int {
    using namespace hexflesh::solver;
    SimulateOptions options;
    std::string backend = "auto";
    std::int64_t steps = -1;
    double duration = -1, frameEvery = -1, timeStep = -1;
    CLI::App app{
        "Simulates a hexflesh model (model.h5) with the TLED solver on the GPU (CUDA) or the CPU (TBB).\n"
        "Writes sim.h5, sim.xdmf and, per bound surface, a PC2 point cache and its surface at rest (OBJ) into\n"
        "--work; with --obj-frames also an OBJ per frame.\n"
        "Units: mm, ms, g (force N, stress MPa). Formats: docs/solver.md.\n"
        "On the CPU the passes run in SIMD batches on the widest of AVX-512 and AVX2 the CPU has; the\n"
        "environment variable HEXFLESH_SIMD=avx512, avx2 or scalar forces one (the results are bitwise the same).",
        "hexflesh-simulate"};
    app.add_option("--model", options.model, "model.h5 written by hexflesh-assemble")->required();
    app.add_option("--work", options.work, "folder for the outputs (created if missing)")->required();
    app.add_option("--scenario", options.scenario,
                   "scenario JSON: activation curves, gravity, prescribed displacements, damping, time step");
    app.add_option("--backend", backend, "cuda, cpu, or auto (CUDA when a GPU is present)")
        ->check(CLI::IsMember({"auto", "cpu", "cuda"}));
    app.add_option("--steps", steps, "number of steps (overrides the scenario's steps and duration)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--duration", duration, "simulated time in ms (overrides the scenario's duration)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--frame-every", frameEvery, "ms between output frames (overrides the scenario)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--time-step", timeStep, "time step in ms (default: safety factor x critical step)")
        ->check(CLI::PositiveNumber);
    app.add_flag("--mass-scaling", options.massScaling,
                 "allow a time step above the critical one by scaling element densities (reported)");
    app.add_flag("--obj-frames", options.exports.objFrames,
                 "also write every frame of every bound surface as text, surfaces/<name>/<name>_NNNNN.obj (the "
                 "point cache surfaces/<name>.pc2 holds the same positions; surfaces/<name>.obj is the surface "
                 "at rest)");
    app.add_flag("--gltf", options.exports.gltf,
                 "also write surfaces/<name>.glb: the surface with one morph target per frame and an animation "
                 "(glTF 2.0, for web pages, Unreal, game engines; docs/solver.md)");
    app.add_flag("--gltf-stress-colours", options.exports.gltfStressColours,
                 "with --gltf, colour the vertices by the last frame's von Mises stress of their element")
        ->needs("--gltf");
    app.add_option("--gltf-seconds-per-ms", options.exports.gltfSecondsPerMs,
                   "with --gltf, seconds of animation per simulated ms (default 0.001: real time; 1 stretches "
                   "a 12 ms contraction to 12 s)")
        ->needs("--gltf")
        ->check(CLI::PositiveNumber);
    app.add_flag("--write-frames-inline", options.writeFramesInline,
                 "write each frame before the next step instead of on the writer threads while the solver steps on "
                 "(the same files; for comparison and debugging)");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& error) {
      return app.exit(error);
    }
    options.backend = parseBackendKind(backend);
    if (steps >= 0) options.steps = steps;
    if (duration >= 0) options.duration = duration;
    if (frameEvery >= 0) options.frameInterval = frameEvery;
    if (timeStep >= 0) options.timeStep = timeStep;
    // As every stage (docs/reliability.md): one run per work folder, the first thing it writes, and
    // what killed runs left taken away.
    const hexflesh::StageLock lock(options.work, "simulate");
    if (const int removed = hexflesh::removeStaleTemporaries(options.work))
      hexflesh::logInfo("removed {} temporary file(s) that killed runs left in {}", removed, options.work.string());
    runSimulation(options);
    return 0;
  });
}
