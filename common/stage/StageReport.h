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

}  // namespace hexflesh
