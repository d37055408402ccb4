#include "hexflesh/report/ReportHtml.h"

#include <fmt/core.h>

#include <cmath>

#include "hexflesh/Version.h"
#include "hexflesh/stage/StageSummary.h"

namespace hexflesh::report {
namespace {

std::string row(const std::string& name, const std::string& value) {
  return fmt::format("<tr><th>{}</th><td>{}</td></tr>\n", name, value);
}

std::string section(const std::string& name) {
  return fmt::format("<tr class=\"section\"><th colspan=\"2\">{}</th></tr>\n", name);
}

std::string elementSize(const nlohmann::json& size) {
  const auto s = size.get<std::array<double, 3>>();
  return s[0] == s[1] && s[1] == s[2] ? fmt::format("{}³", s[0]) : fmt::format("{} × {} × {}", s[0], s[1], s[2]);
}

std::string tableTwo(const ReportInputs& inputs) {
  const nlohmann::json& summary = inputs.summary;
  std::string table = "<table class=\"figures\">\n";
  table += row("Model", escapeHtml(inputs.name));
  table += row("Nodes", groupedDigits(summary["nodes"].get<std::int64_t>()));
  table += row("Elements", groupedDigits(summary["elements"].get<std::int64_t>()));
  table += row("Element size (mm³)", elementSize(summary["element_size_mm"]));
  const int n = summary["samples_per_axis"].get<int>();
  table += row("Voxel samples", fmt::format("{}³ = {}", n, n * n * n));
  table += section("Model generation: time (s), peak memory (MB)");
  for (const auto& stage : summary["stages"]) {
    const std::string name = escapeHtml(stage.value("stage", "?"));
    if (!stage.value("report", false)) {
      table += row(name, "no report");
      continue;
    }
    table += row(name, fmt::format("{:.2f} s, {:.0f} MB", stage["seconds"].get<double>(),
                                   stage["peak_rss_bytes"].get<double>() / 1e6));
  }
  if (summary.contains("total_seconds")) {
    const long seconds = std::lround(summary["total_seconds"].get<double>());
    table += row("Time (mins:secs)", fmt::format("{}:{:02}", seconds / 60, seconds % 60));
  }
  if (summary.contains("peak_rss_bytes"))
    table += row("Memory (MB, largest peak)", fmt::format("{:.0f}", summary["peak_rss_bytes"].get<double>() / 1e6));
  table += section("Simulation");
  if (summary.contains("critical_time_step_ms"))
    table += row("Critical time step (ms)", fmt::format("{:.4g}", summary["critical_time_step_ms"].get<double>()));
  if (inputs.simulation) {
    const SimulationFrames& sim = *inputs.simulation;
    table += row("Time step (ms)", fmt::format("{:.4g}", sim.timeStep));
    table += row("Steps, frames",
                 fmt::format("{}, {} ({:.4g} ms simulated)", groupedDigits(sim.steps), sim.frames, sim.lastTime));
    table += row("Backend", escapeHtml(sim.backend));
    table +=
        row("Milliseconds per step",
            sim.msPerStep ? fmt::format("{:.4g} (wall time, outputs included)", *sim.msPerStep)
                          : std::string("not recorded (logs/simulate.log, which the pipeline writes, is missing or "
                                        "has no timing line)"));
  } else {
    table += row("Time step, ms per step", "not simulated (no sim/sim.h5)");
  }
  return table + "</table>\n";
}

}  // namespace

std::string escapeHtml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string reportHtml(const ReportInputs& inputs, const std::vector<Picture>& pictures,
                       const std::vector<std::string>& notes, const std::string& viewer) {
  std::string page =
      fmt::format(R"(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>hexflesh report: {0}</title>
<style>
body {{ font-family: sans-serif; max-width: 1240px; margin: 2em auto; padding: 0 1em; color: #1f1f24; }}
h1 {{ margin-bottom: 0.2em; }}
p.meta {{ color: #555; margin-top: 0; }}
table.figures {{ border-collapse: collapse; margin: 1em 0 2em; }}
table.figures th, table.figures td {{ text-align: left; padding: 0.25em 1.2em 0.25em 0.4em; border-bottom: 1px solid #ddd; }}
table.figures th {{ font-weight: normal; color: #444; }}
tr.section th {{ font-weight: bold; color: #1f1f24; padding-top: 0.9em; }}
figure {{ margin: 0 0 2.5em; }}
figure img {{ max-width: 100%; height: auto; border: 1px solid #ddd; }}
figcaption {{ color: #444; margin-top: 0.4em; }}
p.note {{ background: #f4f1e8; padding: 0.6em 0.9em; }}
</style>
</head>
<body>
<h1>{0}</h1>
<p class="meta">Model assembled on {1} (model.h5); report by hexflesh-report {2} from <code>{3}</code>.</p>
<h2>Figures (the paper's Table 2)</h2>
)",
                  escapeHtml(inputs.name), inputs.assembledOn, kVersion, escapeHtml(inputs.work.string()));
  page += tableTwo(inputs);
  if (!viewer.empty())
    page += fmt::format(
        "<p class=\"viewer\"><a href=\"{}\">Open the 3-D viewer</a>: turn the bound surfaces round, play or scrub "
        "every frame, colour them by displacement or von Mises stress, show the fibres and the restricted nodes. "
        "It opens from this folder, offline.</p>\n",
        escapeHtml(viewer));
  page += "<h2>Pictures</h2>\n";
  for (const std::string& note : notes) page += fmt::format("<p class=\"note\">{}</p>\n", escapeHtml(note));
  for (const Picture& picture : pictures)
    page +=
        fmt::format("<figure>\n<h3>{0}</h3>\n<img src=\"{1}\" alt=\"{0}\">\n<figcaption>{2}</figcaption>\n</figure>\n",
                    escapeHtml(picture.heading), escapeHtml(picture.file), escapeHtml(picture.caption));
  return page + "</body>\n</html>\n";
}

}  // namespace hexflesh::report
