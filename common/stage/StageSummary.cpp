#include "hexflesh/stage/StageSummary.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

nlohmann::json stageRow(const std::string& stage, const nlohmann::json& report, const std::filesystem::path& path) {
  const auto bad = [&](const char* field) {
    return Error(fmt::format("{}: '{}' missing or not a number", path.string(), field));
  };
  if (!report.is_object() || !report.contains("seconds") || !report["seconds"].is_object() ||
      !report["seconds"].contains("total") || !report["seconds"]["total"].is_number())
    throw bad("seconds.total");
  if (!report.contains("peak_rss_bytes") || !report["peak_rss_bytes"].is_number()) throw bad("peak_rss_bytes");
  return {{"stage", stage},
          {"report", true},
          {"seconds", report["seconds"]["total"].get<double>()},
          {"peak_rss_bytes", report["peak_rss_bytes"].get<std::uint64_t>()}};
}

}  // namespace

nlohmann::json summariseStages(const std::filesystem::path& folder, const std::vector<std::string>& stages,
                               const ModelFigures& model, const nlohmann::json& own) {
  nlohmann::json rows = nlohmann::json::array();
  double seconds = 0;
  std::uint64_t peak = 0;
  for (const std::string& stage : stages) {
    const std::filesystem::path path = folder / (stage + ".report.json");
    nlohmann::json row;
    if (own.is_object() && own.value("stage", "") == stage) {
      row = stageRow(stage, own, path);
    } else if (std::filesystem::exists(path)) {
      std::ifstream in(path);
      const nlohmann::json report = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
      if (report.is_discarded()) throw Error(fmt::format("{}: not valid JSON", path.string()));
      row = stageRow(stage, report, path);
    } else {
      rows.push_back({{"stage", stage}, {"report", false}});
      continue;
    }
    seconds += row["seconds"].get<double>();
    peak = std::max(peak, row["peak_rss_bytes"].get<std::uint64_t>());
    rows.push_back(row);
  }
  return {{"model", model.name},
          {"nodes", model.nodes},
          {"elements", model.elements},
          {"element_size_mm", model.voxelSize},
          {"samples_per_axis", model.samplesPerAxis},
          {"critical_time_step_ms", model.criticalTimeStep},
          {"stages", rows},
          {"total_seconds", seconds},
          {"peak_rss_bytes", peak}};
}

std::string groupedDigits(std::int64_t value) {
  std::string digits = std::to_string(value < 0 ? -value : value), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return value < 0 ? "-" + out : out;
}

std::string summaryMarkdown(const nlohmann::json& summary) {
  const auto size = summary["element_size_mm"].get<std::array<double, 3>>();
  const std::string edge = size[0] == size[1] && size[1] == size[2]
                               ? fmt::format("{}³", size[0])
                               : fmt::format("{} × {} × {}", size[0], size[1], size[2]);
  const double total = summary["total_seconds"].get<double>();
  std::string out = fmt::format("| | {} |\n|---|---|\n", summary["model"].get<std::string>());
  out += fmt::format("| Nodes | {} |\n", groupedDigits(summary["nodes"].get<std::int64_t>()));
  out += fmt::format("| Elements | {} |\n", groupedDigits(summary["elements"].get<std::int64_t>()));
  out += fmt::format("| Element size (mm³) | {} |\n", edge);
  out += fmt::format("| Voxel samples | {}³ |\n", summary["samples_per_axis"].get<int>());
  out += "| **Model generation** | time (s), peak memory (MB) |\n";
  for (const auto& row : summary["stages"]) {
    if (!row["report"].get<bool>()) {
      out += fmt::format("| {} | no report |\n", row["stage"].get<std::string>());
      continue;
    }
    out += fmt::format("| {} | {:.2f} s, {:.0f} MB |\n", row["stage"].get<std::string>(), row["seconds"].get<double>(),
                       row["peak_rss_bytes"].get<double>() / 1e6);
  }
  const long wholeSeconds = std::lround(total);
  out += fmt::format("| Time (mins:secs) | {}:{:02} |\n", wholeSeconds / 60, wholeSeconds % 60);
  out += fmt::format("| Memory (MB) | {:.0f} |\n", summary["peak_rss_bytes"].get<double>() / 1e6);
  out += "| **Simulation** | |\n";
  out += fmt::format("| Critical time step (ms) | {:.4g} |\n", summary["critical_time_step_ms"].get<double>());
  return out;
}

}  // namespace hexflesh
