#pragma once
// The report's pictures, rendered off-screen with VTK into PNG files (docs/report.md). Debian's VTK
// 9.1 renders through X only, so every function here needs an X display (requireDisplay).
#include <filesystem>
#include <string>

#include "hexflesh/report/ReportInputs.h"
#include "hexflesh/report/ReportViews.h"

namespace hexflesh::report {

/// Picture size, pixels.
struct PictureSize {
  int width = 1200, height = 900;
};

/// The colour of each category (RGB, 0 … 1): the usual tissue colours for the materials of Table 1
/// (and the carrying volume below its layers, as fat), a fixed palette for the others, in order.
std::vector<Vec3> categoryColours(const ElementCategories& categories);

/// Throws Error unless an X display can be opened (DISPLAY set and a server answering), saying to run
/// under `pipelines/with-display.sh` (a private Xvfb, Debian package xvfb) on a machine without one.
void requireDisplay();

/// The cut: every element the plane crosses as its cross-section, coloured by `categories`, with a
/// legend, a scale bar, the whole cut and a 4× detail around the element nearest its centre.
void renderCut(const ReportInputs& inputs, const ElementCategories& categories, const CutPlane& cut,
               const std::string& title, const PictureSize& size, const std::filesystem::path& png);

/// Fibre directions as tubes along each chosen glyph (chooseFibreGlyphs), coloured by muscle, over a
/// faint outline of the model; the camera frames the muscles.
void renderFibres(const ReportInputs& inputs, const ViewDirection& view, const PictureSize& size,
                  const std::filesystem::path& png);

/// Restricted nodes as points, sliding and rigid in two colours, over a faint model.
void renderBoundary(const ReportInputs& inputs, const ViewDirection& view, const PictureSize& size,
                    const std::filesystem::path& png);

/// The bound visual surfaces at the first (`after` false) or last frame, coloured by von Mises stress
/// (surfaceStress) on the scale 0 … `scaleTop` MPa, with a colour bar. `frame` is the camera's box
/// (the same for both frames).
void renderSkin(const ReportInputs& inputs, bool after, double scaleTop, const ViewDirection& view, const Box& frame,
                const PictureSize& size, const std::filesystem::path& png);

/// The deformed positions of every bound surface's vertices at the first or last frame, in order.
std::vector<std::vector<Vec3>> skinPositions(const ReportInputs& inputs, bool after);

}  // namespace hexflesh::report
