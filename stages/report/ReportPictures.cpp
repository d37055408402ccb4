#include "hexflesh/report/ReportPictures.h"

#include <X11/Xlib.h>
#include <fmt/core.h>
#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkColorTransferFunction.h>
#include <vtkCoordinate.h>
#include <vtkDoubleArray.h>
#include <vtkGeometryFilter.h>
#include <vtkLightKit.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>

#include "hexflesh/solver/SimulationOutput.h"
#include "hexflesh/util/Error.h"

namespace hexflesh::report {
namespace {

namespace fs = std::filesystem;
using Colour = std::array<double, 3>;

constexpr Colour kBackground{1, 1, 1};
constexpr Colour kInk{0.12, 0.12, 0.14};

// Where the parts of a picture go, as fractions of the window (VTK viewports: 0 at the left and the
// bottom): a title bar across the top, a legend column at the right below it, the scene in the rest.
constexpr double kTitleBottom = 0.93;  ///< the title bar spans kTitleBottom … 1
constexpr double kLegendLeft = 0.78;   ///< the legend spans kLegendLeft … 1 across, 0 … kTitleBottom up
constexpr double kLegendWidth = 0.22;  ///< 1 − kLegendLeft, written out so that pixel sizes round as before
constexpr double kLegendTop = 0.97;    ///< the legend's heading, within the legend
// The cut's panels leave a gap under the title bar and a caption strip under each panel.
constexpr double kPanelTop = 0.92;
constexpr double kPanelBottom = 0.07;         ///< above the bottom caption strip
constexpr double kCaptionStrip = 0.05;        ///< height of the strip under a panel (label, scale bar)
constexpr double kStackedWholeBottom = 0.66;  ///< stacked: the whole cut above, kStackedWholeBottom … kPanelTop
constexpr double kStackedDetailTop = 0.59;    ///< and the detail below, kPanelBottom … kStackedDetailTop
constexpr double kPanelGap = 0.005;           ///< side by side: half the gap between the two panels
// The skin's pictures: the colour bar at the right, notes under the scene.
constexpr double kColourBarLeft = 0.86;
constexpr double kSkinNotesTop = 0.08;

/// Tissue colours a reader expects (fat yellow, muscle red, ...); other names take the palette.
std::optional<Colour> tissueColour(const std::string& key) {
  static const std::map<std::string, Colour> known{
      {"stratum_corneum", {0.55, 0.36, 0.20}},  {"epidermis", {0.55, 0.36, 0.20}},    {"dermis", {0.93, 0.60, 0.55}},
      {"hypodermis", {0.98, 0.86, 0.45}},       {"fat", {0.98, 0.86, 0.45}},          {"muscle", {0.78, 0.13, 0.16}},
      {"tendon", {0.62, 0.74, 0.86}},           {"galea", {0.62, 0.74, 0.86}},        {"bone", {0.90, 0.88, 0.80}},
      {"below the layers", {0.98, 0.86, 0.45}}, {"other volumes", {0.70, 0.70, 0.72}}};
  if (const auto it = known.find(key); it != known.end()) return it->second;
  return std::nullopt;
}

/// Distinct colours (Tableau 10) for muscles and for categories without a tissue colour.
Colour paletteColour(std::size_t index) {
  static const Colour palette[] = {{0.84, 0.15, 0.16}, {0.12, 0.47, 0.71}, {0.17, 0.63, 0.17}, {1.00, 0.50, 0.05},
                                   {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29}, {0.89, 0.47, 0.76}, {0.09, 0.75, 0.81},
                                   {0.74, 0.74, 0.13}, {0.50, 0.50, 0.50}};
  return palette[index % (sizeof(palette) / sizeof(palette[0]))];
}

vtkSmartPointer<vtkRenderWindow> newWindow(const PictureSize& size) {
  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetOffScreenRendering(1);
  window->SetSize(size.width, size.height);
  window->SetMultiSamples(8);
  // A white renderer under the panels: the window has no background of its own, gaps would be black.
  vtkNew<vtkRenderer> paper;
  paper->SetBackground(kBackground[0], kBackground[1], kBackground[2]);
  window->AddRenderer(paper);
  return window;
}

vtkSmartPointer<vtkRenderer> addRenderer(vtkRenderWindow* window, double x0, double y0, double x1, double y1) {
  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetViewport(x0, y0, x1, y1);
  renderer->SetBackground(kBackground[0], kBackground[1], kBackground[2]);
  window->AddRenderer(renderer);
  return renderer;
}

void writePng(vtkRenderWindow* window, const fs::path& png) {
  window->Render();
  vtkNew<vtkWindowToImageFilter> capture;
  capture->SetInput(window);
  capture->ReadFrontBufferOff();
  capture->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(png.string().c_str());
  writer->SetInputConnection(capture->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0 || !fs::exists(png) || fs::file_size(png) == 0)
    throw Error(fmt::format("{}: could not write the PNG", png.string()));
}

/// Text at (x, y) in the renderer's normalised viewport, `align` 0 left, 1 centre, 2 right; y is the
/// text's top for `top`, else its bottom.
void addText(vtkRenderer* renderer, const std::string& text, double x, double y, int points, bool bold = false,
             int align = 0, bool top = true, const Colour& colour = kInk) {
  vtkNew<vtkTextActor> actor;
  actor->SetInput(text.c_str());
  vtkTextProperty* property = actor->GetTextProperty();
  property->SetFontFamilyToArial();
  property->SetFontSize(points);
  property->SetBold(bold);
  property->SetColor(colour[0], colour[1], colour[2]);
  property->SetJustification(align);
  property->SetVerticalJustification(top ? VTK_TEXT_TOP : VTK_TEXT_BOTTOM);
  actor->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  actor->GetPositionCoordinate()->SetValue(x, y);
  renderer->AddActor2D(actor);
}

/// A filled rectangle in the renderer's normalised viewport.
void addSwatch(vtkRenderer* renderer, double x0, double y0, double x1, double y1, const Colour& colour) {
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(x0, y0, 0);
  points->InsertNextPoint(x1, y0, 0);
  points->InsertNextPoint(x1, y1, 0);
  points->InsertNextPoint(x0, y1, 0);
  vtkNew<vtkCellArray> quads;
  const vtkIdType quad[4] = {0, 1, 2, 3};
  quads->InsertNextCell(4, quad);
  vtkNew<vtkPolyData> polygon;
  polygon->SetPoints(points);
  polygon->SetPolys(quads);
  vtkNew<vtkCoordinate> normalised;
  normalised->SetCoordinateSystemToNormalizedViewport();
  vtkNew<vtkPolyDataMapper2D> mapper;
  mapper->SetInputData(polygon);
  mapper->SetTransformCoordinate(normalised);
  vtkNew<vtkActor2D> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  renderer->AddActor2D(actor);
}

/// A legend: one square swatch and label per entry, from `top` down, in a renderer of its own
/// (normalised coordinates there) of `widthPixels` × `heightPixels`.
void addLegend(vtkRenderer* renderer, const std::string& heading, const std::vector<std::string>& labels,
               const std::vector<Colour>& colours, double top, double widthPixels, double heightPixels) {
  const double line = 34.0 / heightPixels, box = 22.0 / heightPixels;
  addText(renderer, heading, 0.06, top, 17, true);
  double y = top - 1.3 * line;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    addSwatch(renderer, 0.06, y - box, 0.06 + box * heightPixels / widthPixels, y, colours[i]);
    addText(renderer, labels[i], 0.22, y - box / 2 + 8.0 / heightPixels, 15, false, 0, true);
    y -= line;
  }
}

vtkSmartPointer<vtkActor> surfaceActor(vtkPolyData* polygons, bool smooth) {
  vtkNew<vtkPolyDataMapper> mapper;
  if (smooth) {
    vtkNew<vtkPolyDataNormals> normals;
    normals->SetInputData(polygons);
    normals->SetFeatureAngle(60);
    normals->SplittingOff();
    normals->ConsistencyOn();
    mapper->SetInputConnection(normals->GetOutputPort());
  } else {
    mapper->SetInputData(polygons);
  }
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
}

/// The outer faces of the elements `keep` selects (all if empty), for an outline or a hull.
vtkSmartPointer<vtkPolyData> elementSurface(const ReportInputs& inputs, const std::vector<bool>& keep = {}) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(inputs.nodePositions.size()));
  for (std::size_t n = 0; n < inputs.nodePositions.size(); ++n) points->SetPoint(n, inputs.nodePositions[n].data());
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->Allocate(static_cast<vtkIdType>(inputs.model.elementCount()));
  for (std::size_t e = 0; e < inputs.model.elementCount(); ++e) {
    if (!keep.empty() && !keep[e]) continue;
    vtkIdType ids[8];
    for (int c = 0; c < 8; ++c) ids[c] = inputs.model.elementNodes[e][c];
    grid->InsertNextCell(VTK_HEXAHEDRON, 8, ids);
  }
  vtkNew<vtkGeometryFilter> faces;
  faces->SetInputData(grid);
  faces->Update();
  vtkSmartPointer<vtkPolyData> surface = faces->GetOutput();
  return surface;
}

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// An orthographic camera from `view` that frames `box` in the renderer's aspect, with `margin`.
void frameBox(vtkRenderer* renderer, const ViewDirection& view, const Box& box, double aspect, double margin) {
  const Vec3 right = cross(view.up, view.towardsCamera);  // towards the viewer's right
  double halfWidth = 0, halfHeight = 0, depth = 0;
  const Vec3 centre = box.centre();
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p{corner & 1 ? box.hi[0] : box.lo[0], corner & 2 ? box.hi[1] : box.lo[1],
                 corner & 4 ? box.hi[2] : box.lo[2]};
    const Vec3 d{p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]};
    halfWidth = std::max(halfWidth, std::abs(dot(d, right)));
    halfHeight = std::max(halfHeight, std::abs(dot(d, view.up)));
    depth = std::max(depth, std::abs(dot(d, view.towardsCamera)));
  }
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->ParallelProjectionOn();
  const double distance = 4 * (depth + halfWidth + halfHeight) + 1;
  camera->SetFocalPoint(centre.data());
  camera->SetPosition(centre[0] + distance * view.towardsCamera[0], centre[1] + distance * view.towardsCamera[1],
                      centre[2] + distance * view.towardsCamera[2]);
  camera->SetViewUp(view.up.data());
  camera->SetParallelScale(margin * std::max(halfHeight, halfWidth / aspect));
  renderer->ResetCameraClippingRange();
}

void addLights(vtkRenderer* renderer) {
  vtkNew<vtkLightKit> lights;
  lights->SetKeyLightIntensity(0.85);
  lights->AddLightsToRenderer(renderer);
}

std::string millimetres(double value) { return fmt::format("{:.4g} mm", value); }

/// A scale bar of a round length (1, 2 or 5 × 10ⁿ mm, about a fifth of the visible width) at the
/// right of a caption strip under a panel that shows `pixelsPerMm`, with its length beside it.
void addScaleBar(vtkRenderer* strip, double pixelsPerMm, double stripWidthPixels, double stripHeightPixels) {
  const double visible = stripWidthPixels / pixelsPerMm;
  const double target = visible / 5;
  const double decade = std::pow(10.0, std::floor(std::log10(target)));
  double length = decade;
  for (double step : {2.0, 5.0, 10.0})
    if (step * decade <= target) length = step * decade;
  const double right = 0.97, left = right - length * pixelsPerMm / stripWidthPixels;
  const double thickness = 4.0 / stripHeightPixels;
  addSwatch(strip, left, 0.5 - thickness / 2, right, 0.5 + thickness / 2, kInk);
  addText(strip, millimetres(length), left - 0.01, 0.5 - 7.0 / stripHeightPixels, 15, false, 2, false);
}

/// The outline of a rectangle in the cut plane (the detail window on the whole view).
void addRectangle(vtkRenderer* renderer, const CutPlane& cut, double h0, double v0, double h1, double v1) {
  vtkNew<vtkPoints> points;
  for (const auto& [h, v] : {std::pair{h0, v0}, {h1, v0}, {h1, v1}, {h0, v1}}) {
    Vec3 p{};
    p[cut.axis] = cut.at;
    p[cut.horizontal] = h;
    p[cut.vertical] = v;
    points->InsertNextPoint(p.data());
  }
  vtkNew<vtkCellArray> lines;
  const vtkIdType loop[5] = {0, 1, 2, 3, 0};
  lines->InsertNextCell(5, loop);
  vtkNew<vtkPolyData> outline;
  outline->SetPoints(points);
  outline->SetLines(lines);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(outline);
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(kInk[0], kInk[1], kInk[2]);
  actor->GetProperty()->SetLineWidth(2);
  actor->GetProperty()->LightingOff();
  renderer->AddActor(actor);
}

/// The cut drawn in its plane: one quad per cut element (its voxel's cross-section), coloured by
/// category, and the voxel edges, lifted a little towards the camera so that they do not fight with
/// the quads for depth.
struct CutSection {
  vtkSmartPointer<vtkPolyData> quads;
  vtkSmartPointer<vtkPolyData> edges;
  std::vector<bool> shown;  ///< per category: in the cut
  double hLo = 1e300, hHi = -1e300, vLo = 1e300, vHi = -1e300;
};

CutSection drawCutSection(const solver::SolverModel& model, const std::vector<std::int32_t>& elements,
                          const ElementCategories& categories, const std::vector<Colour>& colours,
                          const CutPlane& cut) {
  CutSection drawn;
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> quads, outlines;
  vtkNew<vtkUnsignedCharArray> cellColours;
  cellColours->SetNumberOfComponents(3);
  drawn.shown.assign(categories.names.size(), false);
  for (std::int32_t e : elements) {
    const auto corner = model.nodePosition(model.elementNodes[e][0]);
    const double h0 = corner[cut.horizontal], v0 = corner[cut.vertical];
    const double h1 = h0 + model.frame.voxelSize[cut.horizontal], v1 = v0 + model.frame.voxelSize[cut.vertical];
    drawn.hLo = std::min(drawn.hLo, h0), drawn.hHi = std::max(drawn.hHi, h1);
    drawn.vLo = std::min(drawn.vLo, v0), drawn.vHi = std::max(drawn.vHi, v1);
    vtkIdType ids[4];
    int k = 0;
    for (const auto& [h, v] : {std::pair{h0, v0}, {h1, v0}, {h1, v1}, {h0, v1}}) {
      Vec3 p{};
      p[cut.axis] = cut.at;
      p[cut.horizontal] = h;
      p[cut.vertical] = v;
      ids[k++] = points->InsertNextPoint(p.data());
    }
    quads->InsertNextCell(4, ids);
    for (int edge = 0; edge < 4; ++edge) {
      const vtkIdType line[2] = {ids[edge], ids[(edge + 1) % 4]};
      outlines->InsertNextCell(2, line);
    }
    const std::int32_t category = categories.ofElement[e];
    drawn.shown[category] = true;
    const Colour& c = colours[category];
    cellColours->InsertNextTuple3(255 * c[0], 255 * c[1], 255 * c[2]);
  }
  drawn.quads = vtkSmartPointer<vtkPolyData>::New();
  drawn.quads->SetPoints(points);
  drawn.quads->SetPolys(quads);
  drawn.quads->GetCellData()->SetScalars(cellColours);
  Vec3 lift{};
  {
    Vec3 eh{}, ev{};
    eh[cut.horizontal] = 1;
    ev[cut.vertical] = 1;
    const Vec3 towards = cross(eh, ev);
    for (int a = 0; a < 3; ++a) lift[a] = 0.01 * model.frame.voxelSize[cut.axis] * towards[a];
  }
  vtkNew<vtkPoints> gridPoints;
  gridPoints->SetNumberOfPoints(points->GetNumberOfPoints());
  for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i) {
    double p[3];
    points->GetPoint(i, p);
    gridPoints->SetPoint(i, p[0] + lift[0], p[1] + lift[1], p[2] + lift[2]);
  }
  drawn.edges = vtkSmartPointer<vtkPolyData>::New();
  drawn.edges->SetPoints(gridPoints);
  drawn.edges->SetLines(outlines);
  return drawn;
}

/// The centre of the cut element nearest (hMid, vMid): the detail is drawn around it, since a curved
/// shell's cut may be empty in the middle of its box.
std::pair<double, double> nearestCutElementCentre(const solver::SolverModel& model,
                                                  const std::vector<std::int32_t>& elements, const CutPlane& cut,
                                                  double hMid, double vMid) {
  double best = 1e300, hCentre = hMid, vCentre = vMid;
  for (std::int32_t e : elements) {
    const auto corner = model.nodePosition(model.elementNodes[e][0]);
    const double h = corner[cut.horizontal] + model.frame.voxelSize[cut.horizontal] / 2;
    const double v = corner[cut.vertical] + model.frame.voxelSize[cut.vertical] / 2;
    const double d = (h - hMid) * (h - hMid) + (v - vMid) * (v - vMid);
    if (d < best) best = d, hCentre = h, vCentre = v;
  }
  return {hCentre, vCentre};
}

/// A panel of the cut's picture: where it goes in the window and the part of the plane it shows.
struct CutPanel {
  double x0, y0, x1, y1;  ///< viewport
  double h0, v0, h1, v1;  ///< world window
  std::string label;
};

/// The whole cut and a detail (a quarter of the cut's longer side, magnified): stacked for a long, thin
/// cut, side by side otherwise. A panel's world window is its content (w × h around hc, vc) with a 10%
/// margin; under each panel a caption strip (y0 − kCaptionStrip … y0) holds its label and scale bar.
std::vector<CutPanel> layoutCutPanels(const CutSection& drawn, double hCentre, double vCentre,
                                      const PictureSize& size) {
  const double cutWidth = drawn.hHi - drawn.hLo, cutHeight = drawn.vHi - drawn.vLo;
  const double hMid = (drawn.hLo + drawn.hHi) / 2, vMid = (drawn.vLo + drawn.vHi) / 2;
  const bool stacked = cutWidth >= 2.5 * cutHeight;
  const double zoom = 4;
  std::vector<CutPanel> panels;
  const auto place = [&](double x0, double y0, double x1, double y1, double hc, double vc, double w, double h,
                         const std::string& label) {
    const double aspect = (x1 - x0) * size.width / ((y1 - y0) * size.height);
    const double halfH = 0.55 * std::max(h, w / aspect), halfW = halfH * aspect;
    panels.push_back({x0, y0, x1, y1, hc - halfW, vc - halfH, hc + halfW, vc + halfH, label});
  };
  const std::string detail = fmt::format("detail (x{:g})", zoom);
  if (stacked) {
    place(0, kStackedWholeBottom, kLegendLeft, kPanelTop, hMid, vMid, cutWidth, cutHeight, "whole cut");
    place(0, kPanelBottom, kLegendLeft, kStackedDetailTop, hCentre, vCentre, std::max(cutWidth, cutHeight) / zoom, 0,
          detail);
  } else {
    const double half = kLegendLeft / 2;
    place(0, kPanelBottom, half - kPanelGap, kPanelTop, hMid, vMid, cutWidth, cutHeight, "whole cut");
    place(half + kPanelGap, kPanelBottom, kLegendLeft, kPanelTop, hCentre, vCentre,
          std::max(cutWidth, cutHeight) / zoom, 0, detail);
  }
  return panels;
}

/// One panel: the section (with its voxel edges where an element is large enough on the picture to
/// show them), an orthographic camera looking along e_vertical × e_horizontal so that horizontal is
/// right and vertical up, and the caption strip under it.
vtkSmartPointer<vtkRenderer> renderCutPanel(vtkRenderWindow* window, const CutPanel& panel, const CutSection& drawn,
                                            const solver::SolverModel& model, const CutPlane& cut,
                                            const PictureSize& size) {
  auto renderer = addRenderer(window, panel.x0, panel.y0, panel.x1, panel.y1);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(drawn.quads);
  mapper->SetColorModeToDirectScalars();
  mapper->SetScalarModeToUseCellData();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->LightingOff();
  const double pixelsPerVoxel =
      (panel.x1 - panel.x0) * size.width / (panel.h1 - panel.h0) * model.frame.voxelSize[cut.horizontal];
  if (pixelsPerVoxel >= 8) {
    vtkNew<vtkPolyDataMapper> gridMapper;
    gridMapper->SetInputData(drawn.edges);
    vtkNew<vtkActor> gridActor;
    gridActor->SetMapper(gridMapper);
    gridActor->GetProperty()->SetColor(0.35, 0.35, 0.38);
    gridActor->GetProperty()->LightingOff();
    renderer->AddActor(gridActor);
  }
  renderer->AddActor(actor);
  Vec3 eh{}, ev{};
  eh[cut.horizontal] = 1;
  ev[cut.vertical] = 1;
  const Vec3 towardsCamera = cross(eh, ev);
  Vec3 centre{};
  centre[cut.axis] = cut.at;
  centre[cut.horizontal] = (panel.h0 + panel.h1) / 2;
  centre[cut.vertical] = (panel.v0 + panel.v1) / 2;
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(centre.data());
  const double distance = 10 * ((drawn.hHi - drawn.hLo) + (drawn.vHi - drawn.vLo));
  camera->SetPosition(centre[0] + distance * towardsCamera[0], centre[1] + distance * towardsCamera[1],
                      centre[2] + distance * towardsCamera[2]);
  camera->SetViewUp(ev.data());
  camera->SetParallelScale((panel.v1 - panel.v0) / 2);
  renderer->ResetCameraClippingRange();
  const double strip = kCaptionStrip;
  auto caption = addRenderer(window, panel.x0, panel.y0 - strip, panel.x1, panel.y0);
  addText(caption,
          fmt::format("{}: {} across, {} up", panel.label, std::string(1, "xyz"[cut.horizontal]),
                      std::string(1, "xyz"[cut.vertical])),
          0.01, 0.5 - 7.0 / (strip * size.height), 15, false, 0, false);
  const double widthPixels = (panel.x1 - panel.x0) * size.width;
  addScaleBar(caption, widthPixels / (panel.h1 - panel.h0), widthPixels, strip * size.height);
  return renderer;
}

}  // namespace

std::vector<Colour> categoryColours(const ElementCategories& categories) {
  std::vector<Colour> colours;
  std::size_t unknown = 0;
  // The palette starts at its second colour: its first, red, would read as muscle.
  for (const std::string& key : categories.colourKeys)
    colours.push_back(tissueColour(key).value_or(paletteColour(1 + unknown++)));
  return colours;
}

void requireDisplay() {
  const char* name = std::getenv("DISPLAY");
  Display* display = XOpenDisplay(nullptr);
  if (!display)
    throw Error(fmt::format(
        "no X display ({}): Debian's VTK 9.1 renders off-screen only through an X server; on a machine without a "
        "display run it as `pipelines/with-display.sh hexflesh-report ...` (a private Xvfb, Debian package xvfb)",
        name && *name ? fmt::format("DISPLAY={} does not answer", name) : std::string("DISPLAY is not set")));
  XCloseDisplay(display);
}

void renderCut(const ReportInputs& inputs, const ElementCategories& categories, const CutPlane& cut,
               const std::string& title, const PictureSize& size, const fs::path& png) {
  const solver::SolverModel& model = inputs.model;
  const std::vector<std::int32_t> elements = cutElements(model, cut);
  if (elements.empty()) throw Error(fmt::format("the cut at {} = {} mm crosses no element", "xyz"[cut.axis], cut.at));
  const std::vector<Colour> colours = categoryColours(categories);
  const CutSection drawn = drawCutSection(model, elements, categories, colours, cut);
  const auto [hCentre, vCentre] =
      nearestCutElementCentre(model, elements, cut, (drawn.hLo + drawn.hHi) / 2, (drawn.vLo + drawn.vHi) / 2);

  auto window = newWindow(size);
  auto titleBar = addRenderer(window, 0, kTitleBottom, 1, 1);
  addText(titleBar, title, 0.5, 0.85, 22, true, 1);
  auto legend = addRenderer(window, kLegendLeft, 0, 1, kTitleBottom);
  std::vector<std::string> labels;
  std::vector<Colour> legendColours;
  for (std::size_t c = 0; c < categories.names.size(); ++c)
    if (drawn.shown[c]) labels.push_back(categories.names[c]), legendColours.push_back(colours[c]);
  addLegend(legend, "In the cut", labels, legendColours, kLegendTop, kLegendWidth * size.width,
            kTitleBottom * size.height);
  addText(legend,
          fmt::format("{} elements cut\nvoxel {} x {} mm", elements.size(), model.frame.voxelSize[cut.horizontal],
                      model.frame.voxelSize[cut.vertical]),
          0.06, 0.04, 14, false, 0, false);

  const std::vector<CutPanel> panels = layoutCutPanels(drawn, hCentre, vCentre, size);
  for (std::size_t p = 0; p < panels.size(); ++p) {
    auto renderer = renderCutPanel(window, panels[p], drawn, model, cut, size);
    // The whole cut outlines where the detail is.
    if (p == 0) addRectangle(renderer, cut, panels[1].h0, panels[1].v0, panels[1].h1, panels[1].v1);
  }
  writePng(window, png);
}

std::vector<std::vector<Vec3>> skinPositions(const ReportInputs& inputs, bool after) {
  const SimulationFrames& sim = *inputs.simulation;
  const std::vector<solver::Vec4> displacement = sim.displacementOf(after ? sim.frames - 1 : 0);
  std::vector<std::vector<Vec3>> positions;
  for (const auto& surface : inputs.model.boundSurfaces)
    positions.push_back(solver::deformBoundSurface(inputs.model, surface, displacement));
  return positions;
}

void renderFibres(const ReportInputs& inputs, const ViewDirection& view, const PictureSize& size, const fs::path& png) {
  int stride = 1;
  const std::vector<FibreGlyph> glyphs = chooseFibreGlyphs(inputs.model, 0.5, 40, 4000, &stride);
  const double edge = *std::min_element(inputs.model.frame.voxelSize.begin(), inputs.model.frame.voxelSize.end());
  const double half = 0.42 * stride * edge;
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetNumberOfComponents(3);
  std::vector<Vec3> ends;
  for (const FibreGlyph& glyph : glyphs) {
    Vec3 a{}, b{};
    for (int i = 0; i < 3; ++i)
      a[i] = glyph.centre[i] - half * glyph.direction[i], b[i] = glyph.centre[i] + half * glyph.direction[i];
    const vtkIdType ids[2] = {points->InsertNextPoint(a.data()), points->InsertNextPoint(b.data())};
    lines->InsertNextCell(2, ids);
    const Colour c = paletteColour(glyph.muscle);
    for (int k = 0; k < 2; ++k) colours->InsertNextTuple3(255 * c[0], 255 * c[1], 255 * c[2]);
    ends.push_back(a), ends.push_back(b);
  }
  auto window = newWindow(size);
  auto titleBar = addRenderer(window, 0, kTitleBottom, 1, 1);
  addText(titleBar, fmt::format("{}: muscle fibre directions", inputs.name), 0.5, 0.85, 22, true, 1);
  auto legend = addRenderer(window, kLegendLeft, 0, 1, kTitleBottom);
  auto scene = addRenderer(window, 0, 0, kLegendLeft, kTitleBottom);
  std::vector<std::string> labels;
  std::vector<Colour> legendColours;
  std::vector<std::size_t> perMuscle(inputs.model.muscles.size(), 0);
  for (const FibreGlyph& glyph : glyphs) ++perMuscle[glyph.muscle];
  for (std::size_t m = 0; m < inputs.model.muscles.size(); ++m) {
    labels.push_back(fmt::format("{} ({})", inputs.model.muscles[m].name, perMuscle[m]));
    legendColours.push_back(paletteColour(m));
  }
  addLegend(legend, "Muscles (glyphs)", labels, legendColours, kLegendTop, kLegendWidth * size.width,
            kTitleBottom * size.height);
  addText(legend,
          fmt::format("one glyph per {0} x {0} x {0}\nvoxels where a muscle's\nweight > 0.5; length\n{1:.3g} mm",
                      stride, 2 * half),
          0.06, 0.04, 14, false, 0, false);

  vtkNew<vtkPolyData> outline;
  outline->DeepCopy(elementSurface(inputs));
  auto outlineActor = surfaceActor(outline, false);
  outlineActor->GetProperty()->SetColor(0.75, 0.75, 0.78);
  outlineActor->GetProperty()->SetOpacity(0.07);
  scene->AddActor(outlineActor);
  // Each muscle's elements (weight > 0.5) as a translucent hull around its glyphs.
  for (std::size_t m = 0; m < inputs.model.muscles.size(); ++m) {
    std::vector<bool> keep(inputs.model.elementCount(), false);
    bool any = false;
    for (const auto& fibre : inputs.model.fibres)
      if (fibre.muscle == std::int32_t(m) && fibre.weight > 0.5) keep[fibre.element] = any = true;
    if (!any) continue;
    vtkNew<vtkPolyData> hull;
    hull->DeepCopy(elementSurface(inputs, keep));
    auto hullActor = surfaceActor(hull, false);
    const Colour c = paletteColour(m);
    hullActor->GetProperty()->SetColor(c[0], c[1], c[2]);
    hullActor->GetProperty()->SetOpacity(0.15);
    scene->AddActor(hullActor);
  }
  if (!glyphs.empty()) {
    vtkNew<vtkPolyData> segments;
    segments->SetPoints(points);
    segments->SetLines(lines);
    segments->GetPointData()->SetScalars(colours);
    vtkNew<vtkTubeFilter> tubes;
    tubes->SetInputData(segments);
    tubes->SetRadius(0.07 * stride * edge);
    tubes->SetNumberOfSides(10);
    tubes->CappingOn();
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(tubes->GetOutputPort());
    mapper->SetColorModeToDirectScalars();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    scene->AddActor(actor);
  } else {
    addText(scene, "no element has a muscle weight above 0.5", 0.5, 0.5, 20, false, 1);
  }
  addLights(scene);
  // Frame the muscles, not the whole model: the fibres are what this picture is about.
  const Box box = ends.empty() ? boundingBox(inputs.nodePositions) : boundingBox(ends);
  frameBox(scene, view, box, kLegendLeft * size.width / (kTitleBottom * size.height), 1.12);
  writePng(window, png);
}

void renderBoundary(const ReportInputs& inputs, const ViewDirection& view, const PictureSize& size,
                    const fs::path& png) {
  const Colour sliding{0.12, 0.47, 0.71}, rigid{0.84, 0.15, 0.16};
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> vertices;
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetNumberOfComponents(3);
  std::size_t slidingCount = 0, rigidCount = 0;
  for (std::size_t n = 0; n < inputs.model.nodeCount(); ++n) {
    const auto kind = inputs.model.nodeKind[n];
    if (kind == solver::NodeKindCode::Free) continue;
    const vtkIdType id = points->InsertNextPoint(inputs.nodePositions[n].data());
    vertices->InsertNextCell(1, &id);
    const Colour& c = kind == solver::NodeKindCode::Sliding ? sliding : rigid;
    ++(kind == solver::NodeKindCode::Sliding ? slidingCount : rigidCount);
    colours->InsertNextTuple3(255 * c[0], 255 * c[1], 255 * c[2]);
  }
  auto window = newWindow(size);
  auto titleBar = addRenderer(window, 0, kTitleBottom, 1, 1);
  addText(titleBar, fmt::format("{}: restricted nodes", inputs.name), 0.5, 0.85, 22, true, 1);
  auto legend = addRenderer(window, kLegendLeft, 0, 1, kTitleBottom);
  auto scene = addRenderer(window, 0, 0, kLegendLeft, kTitleBottom);
  // Which surfaces slide and which regions hold, for the legend.
  std::vector<std::string> slidingOn, rigidBy;
  std::vector<bool> surfaceSliding(inputs.restrictionNames.size(), false),
      surfaceRigid(inputs.restrictionNames.size(), false);
  std::vector<bool> groupUsed(inputs.model.rigidGroupNames.size(), false);
  bool fixed = false;
  for (std::size_t n = 0; n < inputs.model.nodeCount(); ++n) {
    const auto kind = inputs.model.nodeKind[n];
    const std::int32_t r = inputs.nodeRestriction[n];
    if (kind == solver::NodeKindCode::Sliding && r >= 0) surfaceSliding[r] = true;
    if (kind == solver::NodeKindCode::Rigid) {
      if (r >= 0) surfaceRigid[r] = true;
      if (inputs.model.rigidGroup[n] >= 0)
        groupUsed[inputs.model.rigidGroup[n]] = true;
      else if (r < 0)
        fixed = true;
    }
  }
  for (std::size_t r = 0; r < inputs.restrictionNames.size(); ++r) {
    if (surfaceSliding[r]) slidingOn.push_back(inputs.restrictionNames[r]);
    if (surfaceRigid[r]) rigidBy.push_back(inputs.restrictionNames[r]);
  }
  for (std::size_t g = 0; g < groupUsed.size(); ++g)
    if (groupUsed[g]) rigidBy.push_back(inputs.model.rigidGroupNames[g]);
  if (fixed && rigidBy.empty()) rigidBy.push_back("fixed");
  const auto joined = [](const std::vector<std::string>& names) {
    std::string text;
    for (const auto& name : names) text += (text.empty() ? "" : ", ") + name;
    return text.empty() ? std::string("-") : text;
  };
  addLegend(legend, "Restricted nodes",
            {fmt::format("sliding ({})", slidingCount), fmt::format("rigid ({})", rigidCount)}, {sliding, rigid},
            kLegendTop, kLegendWidth * size.width, kTitleBottom * size.height);
  addText(legend,
          fmt::format("sliding over:\n  {}\nrigid: \n  {}\nfree: {} of {} nodes", joined(slidingOn), joined(rigidBy),
                      inputs.model.nodeCount() - slidingCount - rigidCount, inputs.model.nodeCount()),
          0.06, 0.04, 14, false, 0, false);

  vtkNew<vtkPolyData> outline;
  outline->DeepCopy(elementSurface(inputs));
  auto outlineActor = surfaceActor(outline, false);
  outlineActor->GetProperty()->SetColor(0.80, 0.80, 0.83);
  outlineActor->GetProperty()->SetOpacity(0.25);
  scene->AddActor(outlineActor);
  vtkNew<vtkPolyData> nodes;
  nodes->SetPoints(points);
  nodes->SetVerts(vertices);
  nodes->GetPointData()->SetScalars(colours);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(nodes);
  mapper->SetColorModeToDirectScalars();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetPointSize(4);
  actor->GetProperty()->RenderPointsAsSpheresOn();
  scene->AddActor(actor);
  addLights(scene);
  frameBox(scene, view, boundingBox(inputs.nodePositions), kLegendLeft * size.width / (kTitleBottom * size.height),
           1.05);
  writePng(window, png);
}

void renderSkin(const ReportInputs& inputs, bool after, double scaleTop, const ViewDirection& view, const Box& frame,
                const PictureSize& size, const fs::path& png) {
  const SimulationFrames& sim = *inputs.simulation;
  const auto positions = skinPositions(inputs, after);
  auto window = newWindow(size);
  auto titleBar = addRenderer(window, 0, kTitleBottom, 1, 1);
  addText(titleBar,
          fmt::format("{}: skin {} (t = {:.4g} ms)", inputs.name, after ? "at the last frame" : "at rest",
                      after ? sim.lastTime : sim.firstTime),
          0.5, 0.85, 22, true, 1);
  auto scene = addRenderer(window, 0, kSkinNotesTop, kColourBarLeft, kTitleBottom);
  auto notes = addRenderer(window, 0, 0, kColourBarLeft, kSkinNotesTop);
  auto barPanel = addRenderer(window, kColourBarLeft, 0, 1, kTitleBottom);
  vtkNew<vtkColorTransferFunction> colours;
  // ParaView's "Cool to Warm": blue at no stress, red at the top of the scale.
  colours->SetColorSpaceToDiverging();
  colours->AddRGBPoint(0.0, 0.23, 0.30, 0.75);
  colours->AddRGBPoint(scaleTop, 0.71, 0.02, 0.15);
  for (std::size_t s = 0; s < inputs.model.boundSurfaces.size(); ++s) {
    const auto& surface = inputs.model.boundSurfaces[s];
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    for (const Vec3& p : positions[s]) points->InsertNextPoint(p.data());
    vtkNew<vtkCellArray> triangles;
    for (const auto& t : surface.triangles) {
      const vtkIdType ids[3] = {t[0], t[1], t[2]};
      triangles->InsertNextCell(3, ids);
    }
    const std::vector<double> stress =
        surfaceStress(inputs.model, surface, sim.vonMisesOf(after ? sim.frames - 1 : 0));
    vtkNew<vtkDoubleArray> values;
    values->SetName("von Mises");
    for (double value : stress) values->InsertNextValue(value);
    vtkNew<vtkPolyData> mesh;
    mesh->SetPoints(points);
    mesh->SetPolys(triangles);
    mesh->GetPointData()->SetScalars(values);
    auto actor = surfaceActor(mesh, true);
    auto* mapper = vtkPolyDataMapper::SafeDownCast(actor->GetMapper());
    mapper->SetLookupTable(colours);
    mapper->SetScalarRange(0, scaleTop);
    mapper->SetUseLookupTableScalarRange(1);
    mapper->InterpolateScalarsBeforeMappingOn();
    actor->GetProperty()->SetSpecular(0.25);
    actor->GetProperty()->SetSpecularPower(30);
    scene->AddActor(actor);
  }
  addLights(scene);
  frameBox(scene, view, frame, 0.86 * size.width / (0.85 * size.height), 1.05);
  vtkNew<vtkScalarBarActor> bar;
  bar->SetLookupTable(colours);
  bar->SetTitle("von Mises\n(MPa)");
  bar->SetNumberOfLabels(6);
  bar->SetMaximumNumberOfColors(256);
  bar->SetLabelFormat("%.3g");
  bar->SetMaximumWidthInPixels(static_cast<int>(0.12 * size.width));
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(0.1, 0.1);
  bar->SetWidth(0.8);
  bar->SetHeight(0.8);
  for (vtkTextProperty* text : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty()}) {
    text->SetColor(kInk[0], kInk[1], kInk[2]);
    text->SetFontFamilyToArial();
    text->ShadowOff();
    text->ItalicOff();
  }
  bar->GetTitleTextProperty()->SetFontSize(16);
  bar->GetLabelTextProperty()->SetFontSize(14);
  bar->UnconstrainedFontSizeOn();
  barPanel->AddActor2D(bar);
  addText(notes,
          fmt::format("frame {} of {}, step {} of {}; the same scale in both pictures, stresses above {:.3g} MPa "
                      "(the last frame's 99th percentile) in red",
                      after ? sim.frames : 1, sim.frames, after ? sim.steps : 0, sim.steps, scaleTop),
          0.02, 0.5, 14, false, 0, false);
  writePng(window, png);
}

}  // namespace hexflesh::report
