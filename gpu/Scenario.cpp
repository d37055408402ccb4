#include "hexflesh/solver/Scenario.h"

#include <fmt/core.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hexflesh/util/Error.h"

namespace hexflesh::solver {

std::array<double, 3> PiecewiseLinearCurve::at(double time) const {
  if (times.empty()) return {0, 0, 0};
  if (time <= times.front()) return values.front();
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

/// Reads [[t, v], ...] (components = 1) or [[t, x, y, z], ...] (components = 3).
PiecewiseLinearCurve readCurve(const json& node, int components, const std::string& where) {
  if (!node.is_array() || node.empty())
    throw Error(
        fmt::format("{}: must be a non-empty list of [time, value{}] knots", where, components == 3 ? "s" : ""));
  PiecewiseLinearCurve curve;
  for (const json& knot : node) {
    if (!knot.is_array() || knot.size() != std::size_t(components + 1))
      throw Error(fmt::format("{}: each knot must be [time, {}]", where, components == 3 ? "x, y, z" : "value"));
    for (const json& number : knot)
      if (!number.is_number()) throw Error(fmt::format("{}: knots must hold numbers", where));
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

double readNumber(const json& root, const char* key, double fallback, const std::string& source) {
  if (!root.contains(key)) return fallback;
  if (!root[key].is_number()) throw Error(fmt::format("{}: '{}' must be a number", source, key));
  return root[key].get<double>();
}

}  // namespace

void Scenario::check() const {
  auto fail = [](const std::string& message) { throw Error("scenario: " + message); };
  if (!(timeStep >= 0) || !std::isfinite(timeStep)) fail(fmt::format("timeStep {} must be >= 0 ms", timeStep));
  if (!(safetyFactor > 0 && safetyFactor <= 1)) fail(fmt::format("safetyFactor {} must be in (0, 1]", safetyFactor));
  if (!(duration >= 0)) fail(fmt::format("duration {} must be >= 0 ms", duration));
  if (steps < 0) fail(fmt::format("steps {} must be >= 0", steps));
  if (!(frameInterval >= 0)) fail(fmt::format("frameInterval {} must be >= 0 ms", frameInterval));
  if (!(damping >= 0)) fail(fmt::format("damping {} must be >= 0 per ms", damping));
  if (!(hourglassCoefficient >= 0)) fail(fmt::format("hourglassCoefficient {} must be >= 0", hourglassCoefficient));
  if (!(blowupDisplacement >= 0)) fail(fmt::format("blowupDisplacement {} must be >= 0 mm", blowupDisplacement));
  for (const auto& [name, curve] : activations)
    for (const auto& value : curve.values)
      if (!(value[0] >= 0 && value[0] <= 1))
        fail(fmt::format("activation of muscle '{}' is {}, outside [0, 1]", name, value[0]));
}

Scenario parseScenario(const std::string& text, const std::string& source) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& error) {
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
  Scenario scenario;
  scenario.timeStep = readNumber(root, "timeStep", scenario.timeStep, source);
  scenario.safetyFactor = readNumber(root, "safetyFactor", scenario.safetyFactor, source);
  if (root.contains("massScaling")) {
    if (!root["massScaling"].is_boolean()) throw Error(source + ": 'massScaling' must be true or false");
    scenario.massScaling = root["massScaling"].get<bool>();
  }
  scenario.duration = readNumber(root, "duration", scenario.duration, source);
  if (root.contains("steps")) {
    if (!root["steps"].is_number_integer()) throw Error(source + ": 'steps' must be an integer");
    scenario.steps = root["steps"].get<std::int64_t>();
  }
  scenario.frameInterval = readNumber(root, "frameInterval", scenario.frameInterval, source);
  scenario.damping = readNumber(root, "damping", scenario.damping, source);
  scenario.hourglassCoefficient = readNumber(root, "hourglassCoefficient", scenario.hourglassCoefficient, source);
  scenario.blowupDisplacement = readNumber(root, "blowupDisplacement", scenario.blowupDisplacement, source);
  if (root.contains("gravity")) {
    const json& g = root["gravity"];
    if (!g.is_array() || g.size() != 3 || !g[0].is_number() || !g[1].is_number() || !g[2].is_number())
      throw Error(source + ": 'gravity' must be [gx, gy, gz] in mm/ms^2");
    scenario.gravity = {g[0].get<double>(), g[1].get<double>(), g[2].get<double>()};
  }
  auto readCurves = [&](const char* key, int components, std::map<std::string, PiecewiseLinearCurve>& out) {
    if (!root.contains(key)) return;
    if (!root[key].is_object()) throw Error(fmt::format("{}: '{}' must map names to curves", source, key));
    for (const auto& item : root[key].items())
      out[item.key()] = readCurve(item.value(), components, fmt::format("{}: {}.{}", source, key, item.key()));
  };
  readCurves("activations", 1, scenario.activations);
  readCurves("prescribed", 3, scenario.prescribed);
  readCurves("loads", 3, scenario.loads);
  try {
    scenario.check();
  } catch (const Error& error) {
    throw Error(fmt::format("{}: {}", source, error.what()));
  }
  return scenario;
}

Scenario readScenario(const std::filesystem::path& path) {
  std::ifstream stream(path);
  if (!stream) throw Error(fmt::format("{}: cannot open the scenario file", path.string()));
  std::ostringstream text;
  text << stream.rdbuf();
  return parseScenario(text.str(), path.string());
}

}  // namespace hexflesh::solver
