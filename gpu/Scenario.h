#pragma once
// The loading of one simulation run: a JSON scenario file (format: docs/solver.md, "Scenario").
#include <array>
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

  /// Throws Error naming the field if a value is out of range.
  void check() const;
};

/// Parses scenario JSON text; `source` names it in error messages.
Scenario parseScenario(const std::string& text, const std::string& source);
Scenario readScenario(const std::filesystem::path& path);

}  // namespace hexflesh::solver
