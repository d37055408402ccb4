#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "hexflesh/stage/StageCache.h"
#include "hexflesh/util/AtomicOutput.h"

namespace hexflesh {

/// Writes a stage's <stage>.report.json among its other outputs (under a temporary name until
/// output.commit()). Throws Error naming the file if it cannot be written.
void writeStageReport(AtomicOutput& output, const std::filesystem::path& path, const nlohmann::json& report);

/// Ends a stage run: puts the write phase's and the whole run's seconds and the peak memory into
/// `report` (`seconds.write`, `seconds.total`, `peak_rss_bytes`), writes it as
/// <folder>/<stage>.report.json among the outputs, commits them all, and records them with the
/// report in the stage cache, last, so that a run killed before this point is never taken as done.
/// @param[in] outputs  the stage's other outputs, file names in the cache's folder
void finishStageRun(AtomicOutput& output, const StageCache& cache, nlohmann::json report, double writeSeconds,
                    double totalSeconds, std::vector<std::string> outputs);

}  // namespace hexflesh
