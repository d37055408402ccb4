#include "hexflesh/stage/StageReport.h"

#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {

void writeStageReport(AtomicOutput& output, const std::filesystem::path& path, const nlohmann::json& report) {
  writeTextFile(output.add(path), report.dump(2) + "\n");
}

}  // namespace hexflesh
