#include "hexflesh/stage/StageReport.h"

#include <fmt/core.h>

#include <fstream>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"

namespace hexflesh {

void writeStageReport(AtomicOutput& output, const std::filesystem::path& path, const nlohmann::json& report) {
  std::ofstream out(output.add(path));
  out << report.dump(2) << '\n';
  if (!out) throw Error(fmt::format("{}: cannot write the report", path.string()));
}

}  // namespace hexflesh
