#pragma once
// viewer.html: an interactive WebGL view (three.js) of one run's bound surfaces over all frames, or of
// two runs side by side with one camera and one frame slider (docs/report.md, "Viewer"). Everything it
// loads lies beside it: a page opened from file:// may run scripts from its folder, but neither fetch
// files nor load ES modules, so the data are scripts too, base64 inside one call each.
//
// Files, under the output folder:
//   viewer.html               the page
//   viewer/three.js           three.js and its OrbitControls, one classic script (MIT licence)
//   viewer/viewer.js          the viewer itself; viewer/viewer.css its style
//   viewer/runs.js            which runs the page opens
//   viewer/<key>/run.js       a run's surfaces at rest, triangles, fibre glyphs, restricted nodes, frame times
//   viewer/<key>/frame-NNNNN.js  one frame: every vertex's position (uint16 in the run's box) and the
//                             von Mises stress at it (uint16 over 0 … the run's largest)
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/report/ReportInputs.h"
#include "hexflesh/report/ReportViews.h"
#include "hexflesh/util/AtomicOutput.h"

namespace hexflesh::report {

/// One run the viewer shows: its work folder as read, and a label for its panel.
struct ViewerRun {
  const ReportInputs* inputs = nullptr;  ///< with a simulation and at least one bound surface
  std::string label;
};

/// Whether `inputs` can be shown: a simulation and a bound surface; otherwise why not, for the page's notes.
std::string viewerUnavailableReason(const ReportInputs& inputs);

/// Writes viewer.html and its files (above) into `folder` through `output`, seen from `view`. Returns the
/// written paths relative to `folder`. Throws Error if a run cannot be shown (viewerUnavailableReason).
std::vector<std::string> writeViewer(const std::vector<ViewerRun>& runs, const ViewDirection& view,
                                     const std::filesystem::path& folder, AtomicOutput& output);

/// Removes the files under `folder`/viewer that are not in `written` (relative to `folder`), and the
/// folders left empty: what an earlier run with more frames or runs left there.
void removeStaleViewerFiles(const std::filesystem::path& folder, const std::vector<std::string>& written);

/// The largest position error of the viewer's uint16 quantisation in `box`: half a step per axis, mm.
Vec3 viewerQuantisationError(const Box& box);

}  // namespace hexflesh::report
