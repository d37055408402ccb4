#include "hexflesh/solver/Solver.h"

#include <fmt/core.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <cmath>
#include <limits>

#include "hexflesh/solver/StepKernels.h"
#include "hexflesh/util/Error.h"

namespace hexflesh::solver {
namespace {

std::string elementLabel(const SolverModel& model, std::int32_t e) {
  const auto& ijk = model.elementIjk[e];
  if (ijk[0] < 0) return fmt::format("element {}", e);
  return fmt::format("element {} (voxel {} {} {})", e, ijk[0], ijk[1], ijk[2]);
}

template <typename Names>
std::string joinNames(const Names& names) {
  std::string text;
  for (const auto& name : names) text += (text.empty() ? "" : ", ") + name;
  return text.empty() ? "none" : text;
}

/// Matches each curve of the scenario's `key` (activations, prescribed, loads) to a model name; an unknown
/// name is an error naming the scenario file and the curve, and listing the names the model has.
std::vector<const PiecewiseLinearCurve*> resolveCurves(const Scenario& scenario, const char* key,
                                                       const std::map<std::string, PiecewiseLinearCurve>& curves,
                                                       const std::vector<std::string>& names, const char* what) {
  std::vector<const PiecewiseLinearCurve*> resolved(names.size(), nullptr);
  for (const auto& [name, curve] : curves) {
    bool found = false;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) {
        resolved[i] = &curve;
        found = true;
      }
    if (!found)
      throw Error(fmt::format("{}: {} '{}' is not in the model (it has: {})",
                              scenario.where(std::string(key) + "." + name), what, name, joinNames(names)));
  }
  return resolved;
}

}  // namespace

TimeStepChoice chooseTimeStep(const SolverModel& model, const Scenario& scenario) {
  TimeStepChoice choice;
  choice.critical = estimateCriticalTimeStep(model);
  choice.scaledCritical = choice.critical;
  if (scenario.timeStep == 0) {
    choice.timeStep = scenario.safetyFactor * choice.critical.criticalStep;
    return choice;
  }
  choice.timeStep = scenario.timeStep;
  if (scenario.timeStep <= choice.critical.criticalStep) return choice;
  if (!scenario.massScaling)
    throw Error(fmt::format(
        "time step {:.6g} ms is above the critical step {:.6g} ms (characteristic length {:.4g} mm / dilatational "
        "wave speed {:.4g} mm/ms of {}, mu {:.4g} MPa, kappa {:.4g} MPa, density {:.4g} g/mm^3); use at most "
        "{:.6g} ms, or ask for mass scaling",
        scenario.timeStep, choice.critical.criticalStep, characteristicLength(model.frame.voxelSize),
        choice.critical.waveSpeed, elementLabel(model, choice.critical.stiffestElement),
        model.mu[choice.critical.stiffestElement], model.kappa[choice.critical.stiffestElement],
        model.density[choice.critical.stiffestElement], choice.critical.criticalStep));
  choice.densityFactor = massScalingFactors(model, scenario.timeStep, scenario.safetyFactor);
  choice.scaledCritical = estimateCriticalTimeStep(model, choice.densityFactor);
  double original = 0, scaled = 0;
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    original += model.density[e];
    scaled += model.density[e] * choice.densityFactor[e];
  }
  choice.addedMassFraction = (scaled - original) / original;
  return choice;
}

Solver::Solver(const SolverModel& model, const Scenario& scenario, BackendKind backend)
    : model_(model), scenario_(scenario) {
  scenario_.check();
  std::vector<std::string> muscleNames;
  for (const Muscle& muscle : model.muscles) muscleNames.push_back(muscle.name);
  activationOf_ = resolveCurves(scenario_, "activations", scenario_.activations, muscleNames, "muscle");
  prescribedOf_ = resolveCurves(scenario_, "prescribed", scenario_.prescribed, model.rigidGroupNames, "rigid group");
  loadOf_ = resolveCurves(scenario_, "loads", scenario_.loads, model.loadGroupNames, "load group");
  choice_ = chooseTimeStep(model, scenario_);
  data_ = buildSolverData(model, choice_.densityFactor);
  backend_ = makeBackend(backend, data_);

  blowupDisplacement_ = scenario_.blowupDisplacement;
  if (blowupDisplacement_ == 0) {
    std::array<double, 3> low{1e300, 1e300, 1e300}, high{-1e300, -1e300, -1e300};
    for (std::size_t n = 0; n < model.nodeCount(); ++n) {
      const auto p = model.nodePosition(n);
      for (int axis = 0; axis < 3; ++axis) {
        low[axis] = std::min(low[axis], p[axis]);
        high[axis] = std::max(high[axis], p[axis]);
      }
    }
    blowupDisplacement_ = std::sqrt((high[0] - low[0]) * (high[0] - low[0]) + (high[1] - low[1]) * (high[1] - low[1]) +
                                    (high[2] - low[2]) * (high[2] - low[2]));
  }
  setState(std::vector<std::array<double, 3>>(model.nodeCount(), {0, 0, 0}));
}

void Solver::setState(const std::vector<std::array<double, 3>>& displacement,
                      const std::vector<std::array<double, 3>>& velocity) {
  const std::size_t N = model_.nodeCount();
  if (displacement.size() != N || (!velocity.empty() && velocity.size() != N))
    throw Error(fmt::format("solver state needs {} displacements and velocities", N));
  // Rigid nodes start where their curve puts them at t_n, with the increment from t_{n−1}.
  const StepLoads previousLoads = loadsForStep(step_ - 1, false), olderLoads = loadsForStep(step_ - 2, false);
  std::vector<Vec4> current(N), increment(N);
  for (std::size_t n = 0; n < N; ++n) {
    if (model_.nodeKind[n] == NodeKindCode::Rigid) {
      const Vec3 now = previousLoads.groupDisplacement[model_.rigidGroup[n] + 1];
      const Vec3 before = olderLoads.groupDisplacement[model_.rigidGroup[n] + 1];
      current[n] = withW(now, 0.0f);
      increment[n] = withW(now - before, 0.0f);
      continue;
    }
    current[n] = {float(displacement[n][0]), float(displacement[n][1]), float(displacement[n][2]), 0.0f};
    if (!velocity.empty())
      increment[n] = {float(choice_.timeStep * velocity[n][0]), float(choice_.timeStep * velocity[n][1]),
                      float(choice_.timeStep * velocity[n][2]), 0.0f};
  }
  backend_->setState(current, increment);
}

StepLoads Solver::loadsForStep(std::int64_t step, bool diagnostics) const {
  StepLoads loads;
  const double dt = choice_.timeStep;
  const double time = static_cast<double>(step) * dt;
  for (std::size_t m = 0; m < model_.muscles.size(); ++m)
    loads.muscleStress[m] =
        activationOf_[m] ? static_cast<float>(activationOf_[m]->at(time)[0] * model_.muscles[m].maxStress) : 0.0f;
  for (std::size_t g = 0; g < model_.rigidGroupNames.size(); ++g) {
    if (!prescribedOf_[g]) continue;
    const auto u = prescribedOf_[g]->at(time + dt);  // rigid nodes are set to u_{n+1}
    loads.groupDisplacement[g + 1] = {float(u[0]), float(u[1]), float(u[2])};
  }
  for (std::size_t l = 0; l < model_.loadGroupNames.size(); ++l) {
    if (!loadOf_[l]) continue;
    const auto f = loadOf_[l]->at(time);
    loads.loadForce[l] = {float(f[0]), float(f[1]), float(f[2])};
  }
  loads.gravity = {float(scenario_.gravity[0]), float(scenario_.gravity[1]), float(scenario_.gravity[2])};
  loads.timeStepSquared = static_cast<float>(dt * dt);
  loads.dampingTerm = static_cast<float>(0.5 * scenario_.damping * dt);
  loads.inverseStepSquared = static_cast<float>(1.0 / (dt * dt));
  loads.hourglassCoefficient = static_cast<float>(scenario_.hourglassCoefficient);
  loads.blowupDisplacementSquared = static_cast<float>(blowupDisplacement_ * blowupDisplacement_);
  loads.diagnostics = diagnostics ? 1 : 0;
  return loads;
}

void Solver::advance(std::int64_t count) {
  for (std::int64_t i = 0; i < count; ++i) {
    backend_->step(loadsForStep(step_, false));
    ++step_;
  }
}

Frame Solver::stepWithPendingFrame() {
  Frame frame;
  frame.step = step_;
  frame.time = time();
  backend_->step(loadsForStep(step_, true));
  ++step_;
  frame.pending = backend_->startDiagnostics();
  return frame;
}

Frame Solver::stepWithFrame() {
  Frame frame = stepWithPendingFrame();
  frame.complete();
  return frame;
}

void Frame::complete() {
  if (!pending) return;
  pending->receive(diagnostics);
  pending.reset();
  displacement.swap(diagnostics.displacement);
  for (float value : diagnostics.strainEnergy) strainEnergy += value;
  for (float value : diagnostics.hourglassEnergy) hourglassEnergy += value;
  for (float value : diagnostics.kineticEnergy) kineticEnergy += value;
  // The largest is the same found in any order, so the nodes are searched side by side.
  maxDisplacement = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, displacement.size(), 4096), 0.0,
      [&](const tbb::blocked_range<std::size_t>& range, double largest) {
        for (std::size_t n = range.begin(); n < range.end(); ++n) {
          const Vec4& u = displacement[n];
          largest = std::max(largest, std::sqrt(double(u.x) * u.x + double(u.y) * u.y + double(u.z) * u.z));
        }
        return largest;
      },
      [](double a, double b) { return std::max(a, b); });
}

std::vector<std::array<double, 3>> Solver::displacements() {
  std::vector<Vec4> current;
  backend_->getState(&current, nullptr);
  std::vector<std::array<double, 3>> u(current.size());
  for (std::size_t n = 0; n < current.size(); ++n) u[n] = {current[n].x, current[n].y, current[n].z};
  return u;
}

std::pair<std::int32_t, double> Solver::worstElement(const std::vector<Vec4>& u) const {
  std::int32_t worst = 0;
  double worstSpread = -1;
  for (std::size_t e = 0; e < model_.elementCount(); ++e) {
    double mean[3] = {0, 0, 0};
    bool finite = true;
    for (std::int32_t n : model_.elementNodes[e]) {
      const Vec4& v = u[n];
      finite = finite && std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
      mean[0] += v.x / 8.0;
      mean[1] += v.y / 8.0;
      mean[2] += v.z / 8.0;
    }
    double spread = 0;
    if (!finite) {
      spread = std::numeric_limits<double>::infinity();
    } else {
      for (std::int32_t n : model_.elementNodes[e]) {
        const Vec4& v = u[n];
        const double d = std::sqrt((v.x - mean[0]) * (v.x - mean[0]) + (v.y - mean[1]) * (v.y - mean[1]) +
                                   (v.z - mean[2]) * (v.z - mean[2]));
        spread = std::max(spread, d);
      }
    }
    if (spread > worstSpread) {
      worstSpread = spread;
      worst = static_cast<std::int32_t>(e);
      if (std::isinf(spread)) break;  // the first non-finite element, in index order
    }
  }
  return {worst, worstSpread};
}

std::vector<ElementDiagnostics> Solver::elementDiagnostics(const std::vector<Vec4>& u) const {
  const StepLoads loads = loadsForStep(step_, true);
  std::vector<ElementDiagnostics> result(model_.elementCount());
  for (std::size_t e = 0; e < model_.elementCount(); ++e) {
    Vec3 corner[kCorners];
    for (int c = 0; c < kCorners; ++c) corner[c] = xyz(u[model_.elementNodes[e][c]]);
    const std::int32_t begin = data_.fibreOffsets[e];
    auto fibreAt = [&](int k) {
      const Vec4 record = data_.fibreDirectionWeight[begin + k];
      return FibreStress{xyz(record), record.w * loads.muscleStress[data_.fibreMuscle[begin + k]]};
    };
    Vec3 force[kCorners];
    computeElementForces(data_.shape, corner, data_.elementMu[e], data_.elementKappa[e], loads.hourglassCoefficient,
                         data_.fibreOffsets[e + 1] - begin, fibreAt, force, &result[e]);
  }
  return result;
}

}  // namespace hexflesh::solver
