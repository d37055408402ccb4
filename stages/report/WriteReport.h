#pragma once
// One run of hexflesh-report: read the work folder, render the pictures, write report.html and the
// viewer, all under temporary names renamed together at the end (docs/report.md); or the viewer of two
// runs side by side.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hexflesh/report/ReportPictures.h"

namespace hexflesh::report {

struct ReportOptions {
  std::filesystem::path work;    ///< the pipeline's work folder
  std::filesystem::path output;  ///< where the pictures and report.html go; empty: <work>/report
  PictureSize size;              ///< pixels of every picture
  std::optional<int> cutAxis;    ///< 0, 1, 2 for x, y, z; default: the model's longest axis
  std::optional<double> cutAt;   ///< mm along the cut axis; default: the model's centre
  std::optional<Vec3> view;      ///< direction from the model towards the camera; default: chooseView
  Vec3 up{0, 0, 1};              ///< the pictures' up direction
  /// Throws Error naming the bad option.
  void check() const;
};

/// Every file a report may hold, in the order it writes them: a file of this list that a run does not
/// write (no simulation, no layers) is removed from the output folder, so the folder never shows a
/// picture of an earlier run.
const std::vector<std::string>& reportFileNames();

/// Writes the report; returns the names of the files written (beside each other in the output folder).
std::vector<std::string> writeReport(const ReportOptions& options);

/// Writes viewer.html of two runs side by side, one camera and one frame slider for both (the layered
/// and the single-layer forehead, say), into `output` (empty: <first>/compare), seen from `view` if given,
/// else as the first run's report would be. Needs no display. Returns the files written, relative to the folder.
std::vector<std::string> writeComparison(const std::filesystem::path& first, const std::filesystem::path& second,
                                         const std::filesystem::path& output, const std::optional<Vec3>& view,
                                         const Vec3& up);

}  // namespace hexflesh::report
