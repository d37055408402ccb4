#pragma once
// The one-screen summary of a generated model in the shape of the paper's Table 2: model counts, then
// time and peak memory of every generation stage, read from the stages' <stage>.report.json.
#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hexflesh {

/// The model's column of Table 2.
struct ModelFigures {
  std::string name;  ///< the model (its folder's name)
  std::int64_t nodes = 0, elements = 0;
  std::array<double, 3> voxelSize{};  ///< mm
  std::int32_t samplesPerAxis = 0;    ///< n (n³ samples per voxel)
  double criticalTimeStep = 0;        ///< ms, the solver's stability limit (docs/solver.md)
};

/// Gathers the summary: `model`, then for each of `stages` (in pipeline order) the wall time
/// (`seconds.total`) and peak resident memory (`peak_rss_bytes`) of `folder`/<stage>.report.json, and
/// their totals (sum of times, largest peak). A stage whose report is missing is listed with
/// "report": false. `own` is the calling stage's row (its report is not written yet).
/// Throws Error naming a report that exists but is not such a JSON object.
nlohmann::json summariseStages(const std::filesystem::path& folder, const std::vector<std::string>& stages,
                               const ModelFigures& model, const nlohmann::json& own);

/// 146410 → "146,410", as the paper's Table 2 prints counts.
std::string groupedDigits(std::int64_t value);

/// The summary as a Markdown table (summary.md, and what the stage prints), one row per quantity.
std::string summaryMarkdown(const nlohmann::json& summary);

}  // namespace hexflesh
