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

void finishStageRun(AtomicOutput& output, const StageCache& cache, nlohmann::json report, double writeSeconds,
                    double totalSeconds, std::vector<std::string> outputs) {
  report["seconds"]["write"] = writeSeconds;
  report["seconds"]["total"] = totalSeconds;
  report["peak_rss_bytes"] = peakResidentBytes();
  const std::string name = cache.stage() + ".report.json";
  writeStageReport(output, cache.folder() / name, report);
  output.commit();
  outputs.push_back(name);
  cache.record(outputs);
}

}  // namespace hexflesh
