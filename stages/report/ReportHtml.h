#pragma once
// report.html: the pictures and the Table 2 figures of a run on one self-contained page.
#include <string>
#include <vector>

#include "hexflesh/report/ReportInputs.h"

namespace hexflesh::report {

/// A picture on the page: its file name (beside report.html) and what it shows.
struct Picture {
  std::string file, heading, caption;
};

/// The page: title (model and date), the Table 2 figures of `inputs.summary` and the simulation, a link
/// to `viewer` (the interactive viewer's page beside it; none if empty), each picture with its caption,
/// and each of `notes` (pictures not made, and why). Images are linked by relative file name; the CSS is
/// inline, so the folder can be moved or mailed as it is.
std::string reportHtml(const ReportInputs& inputs, const std::vector<Picture>& pictures,
                       const std::vector<std::string>& notes, const std::string& viewer = "");

/// Text with &, <, >, " escaped for HTML.
std::string escapeHtml(const std::string& text);

}  // namespace hexflesh::report
