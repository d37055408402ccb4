#pragma once
// The loading of one simulation run: a JSON scenario file (format: docs/solver.md, "Scenario").
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace hexflesh::solver {

/// A piecewise-linear function of time with 1 or 3 components; constant before the first and after
/// the last knot.
struct PiecewiseLinearCurve {
  std::vector<double> times;                  ///< ms, strictly increasing
  std::vector<std::array<double, 3>> values;  ///< one row per knot (scalar curves use [0])
  std::array<double, 3> at(double time) const;
};

struct Scenario {
  double timeStep = 0;                     ///< ms; 0 = safetyFactor × critical step
  double safetyFactor = 0.9;               ///< fraction of the critical step taken by default, (0, 1]
  bool massScaling = false;                ///< allow a step above the critical one by adding mass
  double duration = 0;                     ///< ms simulated (0 with steps = 0: one frame interval)
  std::int64_t steps = 0;                  ///< steps to run; overrides duration when > 0
  double frameInterval = 0;                ///< ms between output frames; 0 = only the first and last
  double damping = 0;                      ///< mass-proportional damping α, 1/ms
  double hourglassCoefficient = 1.0;       ///< hourglass stiffness, 1 = exact pure bending (ElementKernel.h)
  std::array<double, 3> gravity{0, 0, 0};  ///< mm/ms² (Earth: 9.81e-3)
  double blowupDisplacement = 0;           ///< mm; 0 = the model's bounding-box diagonal
  std::map<std::string, PiecewiseLinearCurve> activations;  ///< per muscle name: activation 0..1
  std::map<std::string, PiecewiseLinearCurve> prescribed;   ///< per rigid group name: displacement, mm
  std::map<std::string, PiecewiseLinearCurve> loads;        ///< per load group name: force per node, N
  /// The scenario file it was read from (or what else named it), for error messages; empty for one
  /// built in code, which errors call "scenario".
  std::string source;

  /// "<source>: <field>", the prefix of every error about `field` (a key such as "timeStep" or a curve
  /// such as "activations.frontalis").
  std::string where(const std::string& field) const;
  /// Throws Error naming the source and the field if a value is out of range or not finite.
  void check() const;
  /// Steps a run with time step `timeStep` (ms, > 0) takes: `steps` when > 0, else `duration` /
  /// `timeStep` rounded up (an excess below 1e-9 steps counts as rounding; at least 1), else 1. Throws
  /// Error naming the source and "duration" when that is more than maxSteps (2^53, the most a double
  /// counts exactly).
  std::int64_t stepCount(double timeStep) const;
  /// Steps between output frames: `frameInterval` / `timeStep` rounded to the nearest (at least 1, at
  /// most maxSteps), or `steps` (only the first and the last frame) when `frameInterval` is 0.
  std::int64_t frameEverySteps(double timeStep, std::int64_t steps) const;
  static constexpr std::int64_t maxSteps = std::int64_t(1) << 53;
};

/// Parses scenario JSON text (docs/solver.md, "Scenario") and checks it; `source` (the file's path)
/// starts every error message, followed by the key or curve at fault.
Scenario parseScenario(const std::string& text, const std::string& source);
/// Reads and parses a scenario file. Throws Error naming the path if it cannot be opened, is a
/// directory, or is larger than maxScenarioFileBytes (a scenario is a few lines of JSON; this stops a
/// device such as /dev/zero from filling memory).
Scenario readScenario(const std::filesystem::path& path);
constexpr std::size_t maxScenarioFileBytes = std::size_t(16) << 20;

}  // namespace hexflesh::solver
