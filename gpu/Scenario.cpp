#include "hexflesh/solver/Scenario.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/ReadTextFile.h"

namespace hexflesh::solver {

std::array<double, 3> PiecewiseLinearCurve::at(double time) const {
  if (times.empty()) return {0, 0, 0};
  if (!(time > times.front())) return values.front();  // a NaN time too
  if (time >= times.back()) return values.back();
  std::size_t upper = 1;
  while (times[upper] < time) ++upper;
  const double s = (time - times[upper - 1]) / (times[upper] - times[upper - 1]);
  std::array<double, 3> value{};
  for (int k = 0; k < 3; ++k) value[k] = values[upper - 1][k] + s * (values[upper][k] - values[upper - 1][k]);
  return value;
}

namespace {

using nlohmann::json;

/// "saw <the node's JSON>", shortened, for messages.
std::string saw(const json& node) {
  std::string text = node.dump(-1, ' ', false, json::error_handler_t::replace);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return "saw " + text;
}

/// Reads [[t, v], ...] (components = 1) or [[t, x, y, z], ...] (components = 3); `where` is
/// "<file>: <key>.<name>".
PiecewiseLinearCurve readCurve(const json& node, int components, const std::string& where) {
  if (!node.is_array() || node.empty())
    throw Error(
        fmt::format("{}: must be a non-empty list of [time, value{}] knots", where, components == 3 ? "s" : ""));
  PiecewiseLinearCurve curve;
  for (const json& knot : node) {
    if (!knot.is_array() || knot.size() != std::size_t(components + 1))
      throw Error(fmt::format("{}: each knot must be [time, {}]", where, components == 3 ? "x, y, z" : "value"));
    for (const json& number : knot)
      if (!number.is_number()) throw Error(fmt::format("{}: knots must hold numbers ({})", where, saw(number)));
    const double time = knot[0].get<double>();
    if (!curve.times.empty() && !(time > curve.times.back()))
      throw Error(fmt::format("{}: knot times must increase (saw {} after {})", where, time, curve.times.back()));
    curve.times.push_back(time);
    std::array<double, 3> value{0, 0, 0};
    for (int k = 0; k < components; ++k) value[k] = knot[k + 1].get<double>();
    curve.values.push_back(value);
  }
  return curve;
}

double readNumber(const json& root, const char* key, double fallback, const Scenario& scenario) {
  if (!root.contains(key)) return fallback;
  const json& node = root.at(key);
  if (!node.is_number()) throw Error(fmt::format("{}: must be a number ({})", scenario.where(key), saw(node)));
  return node.get<double>();
}

/// Checks a curve made in code the way readCurve checks one read from a file.
void checkCurve(const PiecewiseLinearCurve& curve, const std::string& where) {
  if (curve.times.empty() || curve.times.size() != curve.values.size())
    throw Error(fmt::format("{}: needs one value per knot time and at least one knot ({} times, {} values)", where,
                            curve.times.size(), curve.values.size()));
  for (std::size_t k = 0; k < curve.times.size(); ++k) {
    if (!std::isfinite(curve.times[k]) || !std::isfinite(curve.values[k][0]) || !std::isfinite(curve.values[k][1]) ||
        !std::isfinite(curve.values[k][2]))
      throw Error(fmt::format("{}: knot {} holds a non-finite number", where, k));
    if (k > 0 && !(curve.times[k] > curve.times[k - 1]))
      throw Error(
          fmt::format("{}: knot times must increase (saw {} after {})", where, curve.times[k], curve.times[k - 1]));
  }
}

}  // namespace

std::string Scenario::where(const std::string& field) const {
  return fmt::format("{}: {}", source.empty() ? "scenario" : source, field);
}

void Scenario::check() const {
  auto fail = [&](const char* field, const std::string& message) {
    throw Error(fmt::format("{}: {}", where(field), message));
  };
  if (!(timeStep >= 0) || !std::isfinite(timeStep)) fail("timeStep", fmt::format("{} must be >= 0 ms", timeStep));
  if (!(safetyFactor > 0 && safetyFactor <= 1)) fail("safetyFactor", fmt::format("{} must be in (0, 1]", safetyFactor));
  if (!(duration >= 0) || !std::isfinite(duration)) fail("duration", fmt::format("{} must be >= 0 ms", duration));
  if (steps < 0 || steps > maxSteps) fail("steps", fmt::format("{} must be in [0, {}]", steps, maxSteps));
  if (!(frameInterval >= 0) || !std::isfinite(frameInterval))
    fail("frameInterval", fmt::format("{} must be >= 0 ms", frameInterval));
  if (!(damping >= 0) || !std::isfinite(damping)) fail("damping", fmt::format("{} must be >= 0 per ms", damping));
  if (!(hourglassCoefficient >= 0) || !std::isfinite(hourglassCoefficient))
    fail("hourglassCoefficient", fmt::format("{} must be >= 0", hourglassCoefficient));
  if (!(blowupDisplacement >= 0) || !std::isfinite(blowupDisplacement))
    fail("blowupDisplacement", fmt::format("{} must be >= 0 mm", blowupDisplacement));
  if (!std::isfinite(gravity[0]) || !std::isfinite(gravity[1]) || !std::isfinite(gravity[2]))
    fail("gravity", fmt::format("({}, {}, {}) must be finite", gravity[0], gravity[1], gravity[2]));
  const std::pair<const char*, const std::map<std::string, PiecewiseLinearCurve>*> curveSets[] = {
      {"activations", &activations}, {"prescribed", &prescribed}, {"loads", &loads}};
  for (const auto& [key, curves] : curveSets)
    for (const auto& [name, curve] : *curves) checkCurve(curve, where(fmt::format("{}.{}", key, name)));
  for (const auto& [name, curve] : activations)
    for (std::size_t k = 0; k < curve.values.size(); ++k)
      if (!(curve.values[k][0] >= 0 && curve.values[k][0] <= 1))
        throw Error(fmt::format("{}: the activation of muscle '{}' at {} ms is {}, outside [0, 1]",
                                where("activations." + name), name, curve.times[k], curve.values[k][0]));
}

std::int64_t Scenario::stepCount(double step) const {
  if (steps > 0) return steps;
  if (!(duration > 0)) return 1;
  const double count = std::ceil(duration / step - 1e-9);
  if (!(count <= double(maxSteps)))
    throw Error(
        fmt::format("{}: {} ms at a time step of {:.6g} ms would be {:.4g} steps, more than the {} a run "
                    "can count",
                    where("duration"), duration, step, count, maxSteps));
  // A duration below a billionth of a step still takes one step (0 would leave no frame interval).
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(count));
}

std::int64_t Scenario::frameEverySteps(double step, std::int64_t runSteps) const {
  if (!(frameInterval > 0)) return std::max<std::int64_t>(1, runSteps);
  const double ratio = frameInterval / step;
  // An interval longer than any run frames the first and the last step only.
  if (!(ratio < double(maxSteps))) return maxSteps;
  return std::max<std::int64_t>(1, std::llround(ratio));
}

Scenario parseScenario(const std::string& text, const std::string& source) {
  Scenario scenario;
  scenario.source = source;
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& error) {
    // parse_error, and out_of_range for a number beyond the double range (1e400), which JSON allows.
    throw Error(fmt::format("{}: not valid JSON: {}", source, error.what()));
  }
  if (!root.is_object()) throw Error(fmt::format("{}: the scenario must be a JSON object", source));
  static const char* known[] = {"timeStep",    "safetyFactor",
                                "massScaling", "duration",
                                "steps",       "frameInterval",
                                "damping",     "hourglassCoefficient",
                                "gravity",     "blowupDisplacement",
                                "activations", "prescribed",
                                "loads",       "comment"};
  for (const auto& item : root.items()) {
    bool found = false;
    for (const char* key : known) found = found || item.key() == key;
    if (!found) throw Error(fmt::format("{}: unknown key '{}'", source, item.key()));
  }
  scenario.timeStep = readNumber(root, "timeStep", scenario.timeStep, scenario);
  scenario.safetyFactor = readNumber(root, "safetyFactor", scenario.safetyFactor, scenario);
  if (root.contains("massScaling")) {
    if (!root["massScaling"].is_boolean()) throw Error(scenario.where("massScaling") + ": must be true or false");
    scenario.massScaling = root["massScaling"].get<bool>();
  }
  scenario.duration = readNumber(root, "duration", scenario.duration, scenario);
  if (root.contains("steps")) {
    const json& steps = root["steps"];
    // An unsigned beyond the int64 range would wrap on get<std::int64_t>().
    if (!steps.is_number_integer() ||
        (steps.is_number_unsigned() && steps.get<std::uint64_t>() > std::uint64_t(Scenario::maxSteps)))
      throw Error(fmt::format("{}: must be an integer in [0, {}] ({})", scenario.where("steps"), Scenario::maxSteps,
                              saw(steps)));
    scenario.steps = steps.get<std::int64_t>();
  }
  scenario.frameInterval = readNumber(root, "frameInterval", scenario.frameInterval, scenario);
  scenario.damping = readNumber(root, "damping", scenario.damping, scenario);
  scenario.hourglassCoefficient = readNumber(root, "hourglassCoefficient", scenario.hourglassCoefficient, scenario);
  scenario.blowupDisplacement = readNumber(root, "blowupDisplacement", scenario.blowupDisplacement, scenario);
  if (root.contains("gravity")) {
    const json& g = root["gravity"];
    if (!g.is_array() || g.size() != 3) throw Error(scenario.where("gravity") + ": must be [gx, gy, gz] in mm/ms^2");
    for (const json& component : g)
      if (!component.is_number())
        throw Error(fmt::format("{}: must be [gx, gy, gz] in mm/ms^2 ({})", scenario.where("gravity"), saw(component)));
    scenario.gravity = {g[0].get<double>(), g[1].get<double>(), g[2].get<double>()};
  }
  auto readCurves = [&](const char* key, int components, std::map<std::string, PiecewiseLinearCurve>& out) {
    if (!root.contains(key)) return;
    if (!root[key].is_object()) throw Error(scenario.where(key) + ": must map names to curves");
    for (const auto& item : root[key].items())
      out[item.key()] = readCurve(item.value(), components, scenario.where(fmt::format("{}.{}", key, item.key())));
  };
  readCurves("activations", 1, scenario.activations);
  readCurves("prescribed", 3, scenario.prescribed);
  readCurves("loads", 3, scenario.loads);
  scenario.check();
  return scenario;
}

Scenario readScenario(const std::filesystem::path& path) {
  return parseScenario(readTextFile(path, "scenario", maxScenarioFileBytes, "a few lines of JSON"), path.string());
}

}  // namespace hexflesh::solver
