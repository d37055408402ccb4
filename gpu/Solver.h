#pragma once
// The solver front end: resolves the time step, turns the scenario's curves into per-step loads, runs
// steps on a backend and collects frames. Tests, the benchmark and hexflesh-simulate all drive it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hexflesh/solver/Backend.h"
#include "hexflesh/solver/Scenario.h"
#include "hexflesh/solver/SolverData.h"
#include "hexflesh/solver/SolverModel.h"

namespace hexflesh::solver {

/// The step a run takes and why.
struct TimeStepChoice {
  double timeStep = 0;                ///< ms
  TimeStepEstimate critical;          ///< of the model as given
  TimeStepEstimate scaledCritical;    ///< after mass scaling (equal to critical without it)
  std::vector<double> densityFactor;  ///< per element; empty without mass scaling
  double addedMassFraction = 0;       ///< (scaled − original mass) / original mass
};

/// Default: safetyFactor × critical step. A requested step above the critical step is refused (Error
/// with both numbers and the element that sets the limit) unless scenario.massScaling, which then
/// scales the density of every element that needs it.
TimeStepChoice chooseTimeStep(const SolverModel& model, const Scenario& scenario);

/// One output frame: the state u_n of step n and its diagnostics.
struct Frame {
  std::int64_t step = 0;
  double time = 0;                 ///< ms
  std::vector<Vec4> displacement;  ///< N, mm
  DiagnosticArrays diagnostics;
  double kineticEnergy = 0, strainEnergy = 0, hourglassEnergy = 0;  ///< mJ
  double maxDisplacement = 0;                                       ///< mm
  /// The diagnostics while still on their way from the backend (Solver::stepWithPendingFrame).
  std::unique_ptr<PendingDiagnostics> pending;

  /// Receives the pending diagnostics into `diagnostics` (into the capacity its arrays already have),
  /// swaps their displacement into `displacement`, then sums the energies and finds the largest
  /// displacement; does nothing once they are in.
  void complete();
};

class Solver {
 public:
  /// `model` must outlive the solver.
  Solver(const SolverModel& model, const Scenario& scenario, BackendKind backend);

  const TimeStepChoice& timeStepChoice() const { return choice_; }
  double timeStep() const { return choice_.timeStep; }
  std::int64_t stepIndex() const { return step_; }
  double time() const { return static_cast<double>(step_) * choice_.timeStep; }
  const SolverData& data() const { return data_; }
  std::string backendDescription() const { return backend_->description(); }
  Backend& backend() { return *backend_; }

  /// Replaces the state: u_n = displacement, d_n = Δt · velocity (both N x 3, mm and mm/ms; velocity may
  /// be empty for rest). Rigid nodes take their prescribed displacement instead.
  void setState(const std::vector<std::array<double, 3>>& displacement,
                const std::vector<std::array<double, 3>>& velocity = {});
  /// Loads of step n (activation and loads at t_n, prescribed displacements at t_{n+1}).
  StepLoads loadsForStep(std::int64_t step, bool diagnostics) const;

  /// Runs `count` steps without diagnostics.
  void advance(std::int64_t count);
  /// Runs one step with diagnostics and returns the frame of the state it started from.
  Frame stepWithFrame();
  /// The same, but returns while the frame's diagnostics are still on their way to the host (at most
  /// kDiagnosticsInFlight at once): Frame::complete() waits for them, on the thread that writes the frame.
  Frame stepWithPendingFrame();
  /// Lowest blown-up node so far, or −1 (waits for the steps in flight).
  std::int32_t blowupNode() { return backend_->blowupNode(); }

  /// u_n as N x 3 doubles.
  std::vector<std::array<double, 3>> displacements();
  /// The element that looks worst in state `u` (N): the one whose corners move most relative to each
  /// other, with any non-finite value counting as worst. Returns its index and that spread (mm).
  std::pair<std::int32_t, double> worstElement(const std::vector<Vec4>& u) const;
  /// Per-element diagnostics (stresses and energies) of state `u`, evaluated on the host with the same
  /// element function, with the muscle stresses of the current step.
  std::vector<ElementDiagnostics> elementDiagnostics(const std::vector<Vec4>& u) const;

 private:
  const SolverModel& model_;
  Scenario scenario_;
  TimeStepChoice choice_;
  SolverData data_;
  std::unique_ptr<Backend> backend_;
  std::int64_t step_ = 0;
  double blowupDisplacement_ = 0;
  // Scenario curves resolved to model indices.
  std::vector<const PiecewiseLinearCurve*> activationOf_;  ///< per muscle, or null
  std::vector<const PiecewiseLinearCurve*> prescribedOf_;  ///< per rigid group, or null
  std::vector<const PiecewiseLinearCurve*> loadOf_;        ///< per load group, or null
};

}  // namespace hexflesh::solver
