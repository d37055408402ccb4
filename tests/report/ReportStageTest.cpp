// hexflesh-report end to end on the skin block at 1 mm voxels, through every stage and a short
// simulation: every picture decodes at the requested size, is not one flat colour, the cut shows each
// material its plane crosses in the legend's colour, the skin shows each vertex's stress in the colour
// the documented scale gives it, and report.html links exactly the files written and carries the
// summary's counts.
#include <gtest/gtest.h>
#include <unistd.h>
#include <vtkColorTransferFunction.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <fmt/core.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "Scratch.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/report/ReportHtml.h"
#include "hexflesh/report/ReportInputs.h"
#include "hexflesh/report/ReportPictures.h"
#include "hexflesh/solver/SolverModel.h"
#include "hexflesh/solver/SyntheticModels.h"
#include "hexflesh/stage/StageSummary.h"

namespace hexflesh {
namespace {

namespace fs = std::filesystem;
using test::readText;
using test::runCommand;

const std::string kReport = test::executable("report", "hexflesh-report");
constexpr int kWidth = 640, kHeight = 480;

bool haveXvfb() { return runCommand("command -v Xvfb").exitCode == 0; }

/// The report's command line, under a private Xvfb (the machine may have no display).
std::string reportCommand(const std::string& arguments) {
  return std::string(HEXFLESH_SOURCE_DIR) + "/pipelines/with-display.sh " + kReport + " " + arguments;
}

struct Image {
  int width = 0, height = 0;
  std::map<std::array<int, 3>, int> pixels;  ///< RGB → pixel count
  std::vector<std::array<int, 3>> rgb;       ///< row by row from the bottom, as VTK reads them
  const std::array<int, 3>& at(int x, int y) const { return rgb[std::size_t(y) * width + x]; }
};

Image readPng(const fs::path& path) {
  vtkNew<vtkPNGReader> reader;
  EXPECT_TRUE(reader->CanReadFile(path.string().c_str())) << path;
  reader->SetFileName(path.string().c_str());
  reader->Update();
  vtkImageData* data = reader->GetOutput();
  Image image;
  int dims[3];
  data->GetDimensions(dims);
  image.width = dims[0];
  image.height = dims[1];
  const int components = data->GetNumberOfScalarComponents();
  if (image.width <= 0 || components < 3) return image;
  const auto* bytes = static_cast<const unsigned char*>(data->GetScalarPointer());
  for (int p = 0; p < image.width * image.height; ++p) {
    image.rgb.push_back({bytes[p * components], bytes[p * components + 1], bytes[p * components + 2]});
    ++image.pixels[image.rgb.back()];
  }
  return image;
}

/// Pixels within 2 of `rgb` in every channel.
int pixelsNear(const Image& image, const std::array<int, 3>& rgb) {
  int count = 0;
  for (const auto& [colour, n] : image.pixels)
    if (std::abs(colour[0] - rgb[0]) <= 2 && std::abs(colour[1] - rgb[1]) <= 2 && std::abs(colour[2] - rgb[2]) <= 2)
      count += n;
  return count;
}

/// The bytes of base64 `text` (RFC 4648, padded), decoded here independently of the writer.
std::vector<std::uint8_t> fromBase64(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> bytes;
  std::uint32_t bits = 0;
  int count = 0;
  for (char c : text) {
    if (c == '=') break;
    const auto at = alphabet.find(c);
    EXPECT_NE(at, std::string::npos) << "not base64: " << c;
    bits = (bits << 6) | static_cast<std::uint32_t>(at);
    if ((count += 6) >= 8) bytes.push_back(static_cast<std::uint8_t>(bits >> (count -= 8)));
  }
  return bytes;
}

template <typename T>
std::vector<T> valuesOf(const std::string& base64) {
  const std::vector<std::uint8_t> bytes = fromBase64(base64);
  EXPECT_EQ(bytes.size() % sizeof(T), 0u);
  std::vector<T> values(bytes.size() / sizeof(T));
  std::memcpy(values.data(), bytes.data(), values.size() * sizeof(T));
  return values;
}

/// The JSON argument of the one call a viewer data script makes, `Name(...);`.
nlohmann::json callArgument(const fs::path& script, const std::string& call) {
  const std::string text = readText(script);
  EXPECT_EQ(text.rfind(call + "(", 0), 0u) << script;
  const auto open = call.size() + 1, close = text.rfind(");");
  return nlohmann::json::parse(text.substr(open, close - open));
}

/// Where Debian's chromium and npm's playwright-core are missing, what is missing (else empty).
std::string browserMissing() {
  if (!fs::exists("/usr/bin/chromium")) return "/usr/bin/chromium (Debian chromium)";
  if (!fs::exists(fs::path(HEXFLESH_SOURCE_DIR) / ".node/node_modules/playwright-core"))
    return ".node/node_modules/playwright-core (scripts/install-deps.sh)";
  if (runCommand("command -v node").exitCode != 0) return "node (Node.js)";
  return "";
}

/// Runs tests/report/check_viewer.js on the viewer in `folder`; its screenshots go into `shots`.
test::CommandResult checkViewerInChromium(const fs::path& folder, const fs::path& shots) {
  return runCommand("NODE_PATH=" + std::string(HEXFLESH_SOURCE_DIR) + "/.node/node_modules node " +
                    HEXFLESH_SOURCE_DIR + "/tests/report/check_viewer.js " + folder.string() + " " + shots.string());
}

/// What the Firefox check needs and this machine lacks, or "".
std::string firefoxMissing() {
  if (!fs::exists("/usr/bin/firefox-esr")) return "/usr/bin/firefox-esr (Debian firefox-esr)";
  if (!fs::exists(fs::path(HEXFLESH_SOURCE_DIR) / ".node/node_modules/puppeteer-core"))
    return ".node/node_modules/puppeteer-core (scripts/install-deps.sh)";
  if (runCommand("command -v node").exitCode != 0) return "node (Node.js)";
  if (runCommand("command -v Xvfb").exitCode != 0) return "Xvfb";
  return "";
}

/// Every bound vertex (the surfaces one after another) at one frame, computed here from model.h5 and sim.h5:
/// its position Σ N_c(w) (X_c + u_c) over its element (paper eq. 6), and the element stresses averaged
/// to the nodes and interpolated alike, no lower than 0 (docs/report.md, "The pictures").
struct BoundVertices {
  std::vector<std::array<double, 3>> rest, position;
  std::vector<double> stress;
};

BoundVertices boundVerticesAt(const solver::SolverModel& model, const std::vector<float>& u,
                              const std::vector<float>& vonMises, std::size_t frame) {
  const std::size_t n = model.nodeCount(), e = model.elementCount();
  std::vector<int> elementsAt(n, 0);
  for (const auto& nodes : model.elementNodes)
    for (std::int32_t node : nodes) ++elementsAt[node];
  std::vector<double> nodeStress(n, 0.0);
  for (std::size_t el = 0; el < e; ++el)
    for (std::int32_t node : model.elementNodes[el]) nodeStress[node] += vonMises[frame * e + el] / elementsAt[node];
  BoundVertices vertices;
  for (const auto& surface : model.boundSurfaces)
    for (std::size_t i = 0; i < surface.element.size(); ++i) {
      const auto& w = surface.weights[i];
      const auto& corners = model.elementNodes[surface.element[i]];
      // VTK's corner order: (0,0,0) (1,0,0) (1,1,0) (0,1,0), then the same at z = 1.
      static const int cx[8] = {0, 1, 1, 0, 0, 1, 1, 0}, cy[8] = {0, 0, 1, 1, 0, 0, 1, 1},
                       cz[8] = {0, 0, 0, 0, 1, 1, 1, 1};
      std::array<double, 3> p{0, 0, 0}, p0{0, 0, 0};
      double stress = 0;
      for (int c = 0; c < 8; ++c) {
        // w_i is the weight of the corner at the lower end of axis i (paper eq. 6).
        const double shape = (cx[c] ? 1 - w[0] : w[0]) * (cy[c] ? 1 - w[1] : w[1]) * (cz[c] ? 1 - w[2] : w[2]);
        const auto X = model.nodePosition(corners[c]);
        for (int a = 0; a < 3; ++a) {
          p0[a] += shape * X[a];
          p[a] += shape * (X[a] + u[(frame * n + corners[c]) * 3 + a]);
        }
        stress += shape * nodeStress[corners[c]];
      }
      vertices.rest.push_back(p0);
      vertices.position.push_back(p);
      // Extrapolated vertices (weights outside [0, 1]) show no stress below 0.
      vertices.stress.push_back(std::max(stress, 0.0));
    }
  return vertices;
}

/// The skin block at 1 mm voxels through every stage and the first ms of its contraction (5 frames), once
/// for the suite.
class ReportSkinBlock : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = fs::temp_directory_path() / "hexflesh-tests" / ("ReportSkinBlock-" + std::to_string(getpid()));
    fs::remove_all(folder_);
    fs::create_directories(folder_ / "model");
    test::copyExample("skin_block", folder_ / "model");
    std::string yaml = readText(folder_ / "model" / "model.yaml");
    yaml.replace(yaml.find("voxel_size: 0.5"), 15, "voxel_size: 1.0");
    test::writeText(folder_ / "model" / "model.yaml", yaml);
    const std::string model = (folder_ / "model" / "model.yaml").string();
    work_ = folder_ / "work";
    for (const char* stage : {"voxelise", "layers", "fibres", "boundary", "bind", "assemble"}) {
      const auto run = runCommand(test::stageCommand(stage, work_, "", model));
      ASSERT_EQ(run.exitCode, 0) << stage << ": " << run.output;
    }
    // As the pipeline does: the solver's log in logs/simulate.log, which holds the ms per step.
    fs::create_directories(work_ / "logs");
    const auto simulate = runCommand(
        test::executable("simulate", "hexflesh-simulate") + " --model " + (work_ / "model.h5").string() + " --work " +
        (work_ / "sim").string() + " --scenario " + (folder_ / "model" / "contraction.json").string() +
        " --backend cpu --duration 1 --frame-every 0.25 > " + (work_ / "logs" / "simulate.log").string());
    ASSERT_EQ(simulate.exitCode, 0) << simulate.output << readText(work_ / "logs" / "simulate.log");
  }
  static void TearDownTestSuite() { fs::remove_all(folder_); }
  void SetUp() override {
    if (!haveXvfb()) GTEST_SKIP() << "Xvfb is not installed (Debian xvfb): report tests skipped";
  }
  static fs::path folder_, work_;
};
fs::path ReportSkinBlock::folder_, ReportSkinBlock::work_;

// VTK opens a connection for each render window, and the report opens one first to check the display.
// A server that resets when its last client leaves drops connections made during the reset: a process
// that reconnects 300 times must never be refused.
TEST(PrivateDisplay, TakesEveryConnectionOfAProcessThatReconnects) {
  if (!haveXvfb()) GTEST_SKIP() << "Xvfb is not installed (Debian xvfb): display test skipped";
  const auto run = runCommand(std::string(HEXFLESH_SOURCE_DIR) + "/pipelines/with-display.sh " +
                              HEXFLESH_RECONNECT_TO_DISPLAY + " 300");
  EXPECT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(run.output.find("0 of 300 connections failed"), std::string::npos) << run.output;
}

TEST_F(ReportSkinBlock, WritesEveryPictureAtItsSizeAndAPageLinkingExactlyThem) {
  const fs::path out = test::scratchFolder();
  const auto run = runCommand(reportCommand("--work " + work_.string() + " --output " + out.string() + " --width " +
                                            std::to_string(kWidth) + " --height " + std::to_string(kHeight)));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const std::set<std::string> pictures{"cut.png",      "cut-layers.png",  "fibres.png",
                                       "boundary.png", "skin-before.png", "skin-after.png"};
  std::set<std::string> files;
  for (const auto& entry : fs::directory_iterator(out)) files.insert(entry.path().filename().string());
  std::set<std::string> expected = pictures;
  expected.insert({"report.html", "viewer.html", "viewer"});
  EXPECT_EQ(files, expected);  // nothing else, no temporary files left
  for (const std::string& name : pictures) {
    const Image image = readPng(out / name);
    EXPECT_EQ(image.width, kWidth) << name;
    EXPECT_EQ(image.height, kHeight) << name;
    // White background, text, and the picture's own colours: far more than a flat image has.
    std::size_t common = 0;
    for (const auto& [colour, n] : image.pixels) common += n >= 20;
    EXPECT_GE(common, 6u) << name << ": " << image.pixels.size() << " colours";
  }

  // The cut: each material that is dominant in an element of the plane x = 30 (found here by
  // brute force over model.h5) covers pixels of its legend colour.
  const TableFile model(work_ / "model.h5", TableFile::Mode::Read);
  const auto names = model.readStrings("display/materials/names");
  const auto dominant = model.read<std::int32_t>("display/elements/dominant_material");
  const auto nodes = model.read<std::int32_t>("elements/nodes");
  const auto ijk = model.read<std::int32_t>("nodes/ijk");
  const double originX = model.doubleAttribute("/", "gridOrigin").at(0), sizeX = model.doubleAttribute("/", "voxelSize").at(0);
  std::set<std::string> cutMaterials, modelMaterials;
  for (std::size_t e = 0; e < dominant.size(); ++e) {
    modelMaterials.insert(names[dominant[e]]);
    const double x0 = originX + ijk[3 * nodes[8 * e]] * sizeX;  // corner 0's position along x
    if (x0 <= 30.0 && 30.0 < x0 + 1.0) cutMaterials.insert(names[dominant[e]]);
  }
  EXPECT_EQ(cutMaterials, modelMaterials);  // the centre cut crosses every tissue of the block
  EXPECT_GE(cutMaterials.size(), 3u);       // dermis, hypodermis and muscle at 1 mm
  const report::ReportInputs inputs = report::readReportInputs(work_);
  const auto colours = report::categoryColours(inputs.materials);
  const Image cut = readPng(out / "cut.png");
  for (const std::string& material : cutMaterials) {
    const auto at = std::find(inputs.materials.names.begin(), inputs.materials.names.end(), material);
    ASSERT_NE(at, inputs.materials.names.end()) << material;
    const auto& c = colours[at - inputs.materials.names.begin()];
    const std::array<int, 3> rgb{int(255 * c[0]), int(255 * c[1]), int(255 * c[2])};
    EXPECT_GE(pixelsNear(cut, rgb), 30) << material << " does not show in cut.png";
  }
  // The skin pictures' colours: TheSkinPicturesShowEachVertexsStressInTheDocumentedColours.

  const std::string html = readText(out / "report.html");
  std::set<std::string> linked;
  const std::regex image(R"re(<img src="([^"]+)")re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), image); it != std::sregex_iterator(); ++it)
    linked.insert((*it)[1].str());
  EXPECT_EQ(linked, pictures);
  std::ifstream summaryFile(work_ / "summary.json");
  const auto summary = nlohmann::json::parse(summaryFile);
  const std::string elements = groupedDigits(summary["elements"].get<std::int64_t>());
  const std::string nodeCount = groupedDigits(summary["nodes"].get<std::int64_t>());
  EXPECT_NE(html.find("<th>Elements</th><td>" + elements + "</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<th>Nodes</th><td>" + nodeCount + "</td>"), std::string::npos) << html;
  ASSERT_TRUE(inputs.simulation && inputs.simulation->msPerStep);
  EXPECT_NE(html.find(fmt::format("{:.4g} (wall time", *inputs.simulation->msPerStep)), std::string::npos) << html;
}

/// The documented colour scale (docs/report.md, "The pictures"): ParaView's "Cool to Warm", Moreland's
/// diverging map (Moreland 2009, "Diverging Color Maps for Scientific Visualization") from his blue
/// (59, 76, 192) at 0 to his red (180, 4, 38) at `top`, clamped beyond.
std::array<double, 3> coolToWarm(double value, double top) {
  vtkNew<vtkColorTransferFunction> map;
  map->SetColorSpaceToDiverging();
  map->AddRGBPoint(0.0, 59 / 255.0, 76 / 255.0, 192 / 255.0);
  map->AddRGBPoint(top, 180 / 255.0, 4 / 255.0, 38 / 255.0);
  std::array<double, 3> rgb;
  map->GetColor(std::clamp(value, 0.0, top), rgb.data());
  return rgb;
}

// The skin from straight above (--view 0,0,1), so that the block's flat top is a square on the picture,
// each vertex at a pixel found from the square's corners. Every vertex where the stress is smooth (its
// neighbours within a tenth of the scale) must show the colour of its stress, computed here from sim.h5, on the
// scale 0 … the last frame's 99th percentile rounded up to two digits: up to the lighting, which on a flat
// face is one affine map per channel (a gain and an offset, fitted here over both pictures).
TEST_F(ReportSkinBlock, TheSkinPicturesShowEachVertexsStressInTheDocumentedColours) {
  const fs::path out = test::scratchFolder();
  const auto run = runCommand(reportCommand("--work " + work_.string() + " --output " + out.string() + " --width " +
                                            std::to_string(kWidth) + " --height " + std::to_string(kHeight) +
                                            " --view 0,0,1 --up 0,1,0"));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const solver::SolverModel model = solver::readModel(work_ / "model.h5");
  ASSERT_EQ(model.boundSurfaces.size(), 1u);  // skin_top
  const TableFile sim(work_ / "sim" / "sim.h5", TableFile::Mode::Read);
  std::vector<std::uint64_t> shape;
  const auto u = sim.read<float>("frames/displacement", &shape);
  const auto vonMises = sim.read<float>("frames/vonMises");
  const std::size_t last = shape[0] - 1;
  const BoundVertices atRest = boundVerticesAt(model, u, vonMises, 0),
                      atLast = boundVerticesAt(model, u, vonMises, last);
  std::vector<double> sorted = atLast.stress;
  std::sort(sorted.begin(), sorted.end());
  const double percentile = sorted[std::size_t(0.99 * double(sorted.size() - 1))];
  const double digit = std::pow(10.0, std::floor(std::log10(percentile)) - 1);
  const double top = std::ceil(percentile / digit - 1e-9) * digit;

  // The square: the picture's saturated pixels left of the colour bar (not the grey text) in the rest picture.
  const Image before = readPng(out / "skin-before.png"), after = readPng(out / "skin-after.png");
  int left = kWidth, right = -1, bottom = kHeight, upper = -1;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < 0.8 * kWidth; ++x) {
      const auto& c = before.at(x, y);
      if (*std::max_element(c.begin(), c.end()) - *std::min_element(c.begin(), c.end()) < 60) continue;
      left = std::min(left, x), right = std::max(right, x), bottom = std::min(bottom, y), upper = std::max(upper, y);
    }
  std::array<double, 3> low{1e300, 1e300, 1e300}, high{-1e300, -1e300, -1e300};
  for (const auto& p : atRest.rest)
    for (int a = 0; a < 3; ++a) low[a] = std::min(low[a], p[a]), high[a] = std::max(high[a], p[a]);
  const double pixelsPerMm = (right + 1 - left) / (high[0] - low[0]);
  ASSERT_GT(pixelsPerMm, 3.0);
  ASSERT_NEAR((upper + 1 - bottom) / (high[1] - low[1]), pixelsPerMm, 0.02 * pixelsPerMm);  // seen from above

  // How far each vertex's stress is from its neighbours'.
  const auto& triangles = model.boundSurfaces[0].triangles;
  std::vector<double> roughness(atLast.stress.size(), 0.0);
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        roughness[t[k]] = std::max(roughness[t[k]], std::abs(atLast.stress[t[k]] - atLast.stress[t[j]]));

  // Per channel: the pixels against the scale's colours, and the least-squares gain and offset between them.
  std::vector<std::array<double, 3>> expected, seen;
  std::array<int, 4> quarters{0, 0, 0, 0};
  for (std::size_t v = 0; v < atLast.stress.size(); ++v) {
    if (roughness[v] > 0.1 * top) continue;
    const BoundVertices* frames[2] = {&atRest, &atLast};
    const Image* pictures[2] = {&before, &after};
    for (int k = 0; k < 2; ++k) {
      const auto& p = frames[k]->position[v];
      const double x = left + (p[0] - low[0]) * pixelsPerMm, y = bottom + (p[1] - low[1]) * pixelsPerMm;
      if (x < left + 3 || x > right - 3 || y < bottom + 3 || y > upper - 3) continue;
      // Pixel (i, j) covers [i, i + 1) × [j, j + 1): the colour at the vertex, bilinearly between centres.
      const int i = int(std::floor(x - 0.5)), j = int(std::floor(y - 0.5));
      const double fx = x - 0.5 - i, fy = y - 0.5 - j;
      std::array<double, 3> colour{0, 0, 0};
      for (int a = 0; a < 3; ++a)
        colour[a] = (1 - fx) * (1 - fy) * pictures[k]->at(i, j)[a] + fx * (1 - fy) * pictures[k]->at(i + 1, j)[a] +
                    (1 - fx) * fy * pictures[k]->at(i, j + 1)[a] + fx * fy * pictures[k]->at(i + 1, j + 1)[a];
      expected.push_back(coolToWarm(frames[k]->stress[v], top));
      seen.push_back(colour);
      if (k == 1) ++quarters[std::min(3, int(4 * frames[k]->stress[v] / top))];
    }
  }
  for (int q = 0; q < 4; ++q) EXPECT_GE(quarters[q], 20) << "vertices stressed in quarter " << q << " of the scale";
  const double count = double(expected.size());
  for (int c = 0; c < 3; ++c) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      sx += expected[i][c], sy += seen[i][c], sxx += expected[i][c] * expected[i][c];
      sxy += expected[i][c] * seen[i][c];
    }
    const double gain = (count * sxy - sx * sy) / (count * sxx - sx * sx), offset = (sy - gain * sx) / count;
    // The lights dim and tint the colours but keep their order.
    EXPECT_GT(gain, 0.5 * 255) << "channel " << c;
    EXPECT_LT(gain, 1.5 * 255) << "channel " << c;
    double worst = 0;
    std::size_t worstAt = 0;
    for (std::size_t i = 0; i < expected.size(); ++i)
      if (const double off = std::abs(seen[i][c] - gain * expected[i][c] - offset); off > worst)
        worst = off, worstAt = i;
    // 12 of 255: the lights vary by 3 over the face (the rest picture), and a vertex's stress by up to a
    // tenth of the scale between neighbours 3 pixels apart, a few levels over the pixel it is read at.
    EXPECT_LE(worst, 12.0) << "channel " << c << ": gain " << gain << ", offset " << offset << "; seen "
                           << seen[worstAt][c] << " for the scale's " << expected[worstAt][c] << " of " << count;
  }
}

TEST_F(ReportSkinBlock, WithoutASimulationSkipsTheSkinAndRemovesAnEarlierRunsPictures) {
  const fs::path out = test::scratchFolder();
  const fs::path work = out / "work";
  fs::copy(work_, work, fs::copy_options::recursive);
  const std::string command = reportCommand("--work " + work.string() + " --width 320 --height 240");
  ASSERT_EQ(runCommand(command).exitCode, 0);
  ASSERT_TRUE(fs::exists(work / "report" / "skin-after.png"));
  fs::remove_all(work / "sim");
  const auto run = runCommand(command);
  ASSERT_EQ(run.exitCode, 0) << run.output;
  EXPECT_FALSE(fs::exists(work / "report" / "skin-before.png"));
  EXPECT_FALSE(fs::exists(work / "report" / "skin-after.png"));
  EXPECT_TRUE(fs::exists(work / "report" / "cut.png"));
  const std::string html = readText(work / "report" / "report.html");
  EXPECT_NE(html.find("No skin pictures: the work folder has no simulation"), std::string::npos) << html;
  EXPECT_NE(html.find("No 3-D viewer: the work folder has no simulation"), std::string::npos) << html;
  EXPECT_EQ(html.find("skin-after.png"), std::string::npos);
  EXPECT_EQ(html.find("viewer.html"), std::string::npos);
  EXPECT_FALSE(fs::exists(work / "report" / "viewer.html"));
  EXPECT_FALSE(fs::exists(work / "report" / "viewer"));
}

TEST_F(ReportSkinBlock, MissingOrIncompleteWorkFoldersAndNoDisplayFailClearly) {
  const fs::path out = test::scratchFolder();
  const auto missing = runCommand(reportCommand("--work " + (out / "nowhere").string()));
  EXPECT_NE(missing.exitCode, 0);
  EXPECT_NE(missing.output.find("no such work folder"), std::string::npos) << missing.output;
  fs::create_directories(out / "empty");
  const auto empty = runCommand(reportCommand("--work " + (out / "empty").string()));
  EXPECT_NE(empty.exitCode, 0);
  EXPECT_NE(empty.output.find("model.h5: missing; run hexflesh-assemble"), std::string::npos) << empty.output;
  // A simulation of another model is refused (its modelFileHash is not model.h5's).
  const fs::path work = out / "work";
  fs::copy(work_, work, fs::copy_options::recursive);
  solver::writeModel(out / "other.h5", solver::makeSkinBlockModel({4, 4, 2}, 1.0));
  fs::remove_all(work / "sim");
  ASSERT_EQ(runCommand(test::executable("simulate", "hexflesh-simulate") + " --model " + (out / "other.h5").string() +
                       " --work " + (work / "sim").string() + " --backend cpu --steps 1")
                .exitCode,
            0);
  const auto otherModel = runCommand(reportCommand("--work " + work.string()));
  EXPECT_NE(otherModel.exitCode, 0);
  EXPECT_NE(otherModel.output.find("simulates another model than"), std::string::npos) << otherModel.output;
  test::writeText(work / "summary.json", "{\"model\": 1");
  const auto badSummary = runCommand(reportCommand("--work " + work.string()));
  EXPECT_NE(badSummary.exitCode, 0);
  EXPECT_NE(badSummary.output.find("summary.json: not a JSON object"), std::string::npos) << badSummary.output;
  EXPECT_FALSE(fs::exists(work / "report" / "report.html"));
  const auto noDisplay = runCommand("env -u DISPLAY " + kReport + " --work " + work_.string() + " --output " +
                                    (out / "nodisplay").string());
  EXPECT_NE(noDisplay.exitCode, 0);
  EXPECT_NE(noDisplay.output.find("pipelines/with-display.sh hexflesh-report"), std::string::npos) << noDisplay.output;
  EXPECT_FALSE(fs::exists(out / "nodisplay" / "report.html"));
  const auto help = runCommand(kReport + " --help");
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.output.find("--cut-axis"), std::string::npos);
}

// Every frame of every bound vertex as the viewer gets it, against positions and stresses computed here
// from model.h5 and sim.h5: Σ N_c(w) (X_c + u_c) over the vertex's element (paper eq. 6), and the
// element stresses averaged to the nodes and interpolated alike; within the uint16 quantisation's half step.
TEST_F(ReportSkinBlock, TheViewersFramesHoldEveryVertexAndStressWithinTheQuantisationError) {
  const fs::path out = test::scratchFolder();
  const auto run =
      runCommand(reportCommand("--work " + work_.string() + " --output " + out.string() + " --width 320 --height 240"));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(readText(out / "report.html").find("<a href=\"viewer.html\">"), std::string::npos);
  for (const char* file : {"viewer.html", "viewer/three.js", "viewer/viewer.js", "viewer/viewer.css", "viewer/runs.js"})
    EXPECT_GT(fs::file_size(out / file), 100u) << file;
  EXPECT_NE(readText(out / "viewer/three.js").find("@license"), std::string::npos);  // three.js's MIT notice

  const solver::SolverModel model = solver::readModel(work_ / "model.h5");
  const TableFile sim(work_ / "sim" / "sim.h5", TableFile::Mode::Read);
  std::vector<std::uint64_t> shape;
  const auto u = sim.read<float>("frames/displacement", &shape);
  const auto vonMises = sim.read<float>("frames/vonMises");
  const auto times = sim.read<double>("frames/time");
  const std::size_t frames = shape[0];
  ASSERT_GE(frames, 3u);

  const nlohmann::json data = callArgument(out / "viewer/a/run.js", "HexfleshViewer.addRun");
  EXPECT_EQ(data["frameTimes"].get<std::vector<double>>(), times);
  const auto lo = data["box"]["lo"].get<std::array<double, 3>>(),
             step = data["box"]["step"].get<std::array<double, 3>>();
  const auto triangles = valuesOf<std::uint32_t>(data["triangles"]);
  const auto rest = valuesOf<float>(data["rest"]);
  const double stressMax = data["stress"]["max"];
  std::size_t vertices = 0, triangleIndex = 0;
  for (const auto& surface : model.boundSurfaces) {
    for (const auto& t : surface.triangles)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(triangles.at(triangleIndex++), vertices + t[k]);
    vertices += surface.element.size();
  }
  EXPECT_EQ(triangleIndex, triangles.size());
  ASSERT_EQ(rest.size(), 3 * vertices);

  double worstPosition = 0, worstStress = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    const fs::path script = out / fmt::format("viewer/a/frame-{:05d}.js", f);
    const std::string text = readText(script);
    // HexfleshViewer.addFrame("a", F, "POSITIONS", "STRESSES");\n (std::regex overflows the stack on megabytes)
    const std::string head = fmt::format("HexfleshViewer.addFrame(\"a\", {}, \"", f);
    ASSERT_EQ(text.rfind(head, 0), 0u) << script;
    const std::size_t split = text.find("\", \"", head.size());
    ASSERT_NE(split, std::string::npos) << script;
    ASSERT_EQ(text.substr(text.size() - 4), "\");\n") << script;
    const auto positions = valuesOf<std::uint16_t>(text.substr(head.size(), split - head.size()));
    const auto stresses = valuesOf<std::uint16_t>(text.substr(split + 4, text.size() - 4 - split - 4));
    ASSERT_EQ(positions.size(), 3 * vertices);
    ASSERT_EQ(stresses.size(), vertices);
    const BoundVertices expected = boundVerticesAt(model, u, vonMises, f);
    for (std::size_t v = 0; v < vertices; ++v) {
      for (int a = 0; a < 3; ++a) {
        const double decoded = lo[a] + positions[3 * v + a] * step[a];
        worstPosition = std::max(worstPosition, std::abs(decoded - expected.position[v][a]) / (step[a] / 2));
        if (f == 0) {
          EXPECT_NEAR(rest[3 * v + a], expected.rest[v][a], 1e-5 * (1 + std::abs(expected.rest[v][a])));
        }
      }
      worstStress = std::max(worstStress,
                             std::abs(stresses[v] * stressMax / 65535 - expected.stress[v]) / (stressMax / 65535 / 2));
    }
  }
  // In half steps of the quantisation.
  EXPECT_LE(worstPosition, 1.01);
  EXPECT_LE(worstStress, 1.01);
  EXPECT_GT(stressMax, 0.0);
}

// The viewer in Debian's chromium, headless: from file:// and from a local web server that is the only
// address it may reach, the canvas shows the surface, the contracted region changes colour between the
// first and the last frame and the held edge does not, the slider changes the picture and the time,
// the node overlay draws, and the console stays free of errors (tests/report/check_viewer.js).
TEST_F(ReportSkinBlock, TheViewerPlaysEveryFrameInChromiumFromFileAndFromAWebServer) {
  if (const std::string missing = browserMissing(); !missing.empty())
    GTEST_SKIP() << missing << " is missing: the viewer's browser test skipped";
  const fs::path out = test::scratchFolder();
  const auto run = runCommand(reportCommand("--work " + work_.string() + " --output " + (out / "report").string() +
                                            " --width 320 --height 240"));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const auto browser = checkViewerInChromium(out / "report", out / "screenshots");
  EXPECT_EQ(browser.exitCode, 0) << browser.output << "\nscreenshots kept in " << (out / "screenshots").string();
  if (!HasFailure()) fs::remove_all(out / "screenshots");
}

// The same viewer in Debian's Firefox ESR, from file:// and from a local web server: every frame loads,
// the canvas shows the surface, the slider changes the picture and the time, no console errors
// (tests/report/check_viewer_firefox.js). Firefox's WebGL needs an X server here (Xvfb, as the report's
// pictures do): headless, it finds no GL driver.
TEST_F(ReportSkinBlock, TheViewerPlaysEveryFrameInFirefoxFromFileAndFromAWebServer) {
  if (const std::string missing = firefoxMissing(); !missing.empty())
    GTEST_SKIP() << missing << " is missing: the viewer's Firefox test skipped";
  const fs::path out = test::scratchFolder();
  const auto run = runCommand(reportCommand("--work " + work_.string() + " --output " + (out / "report").string() +
                                            " --width 320 --height 240"));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const auto browser =
      runCommand("NODE_PATH=" + std::string(HEXFLESH_SOURCE_DIR) + "/.node/node_modules " + HEXFLESH_SOURCE_DIR +
                 "/pipelines/with-display.sh node " + HEXFLESH_SOURCE_DIR + "/tests/report/check_viewer_firefox.js " +
                 (out / "report").string() + " " + (out / "screenshots").string());
  EXPECT_EQ(browser.exitCode, 0) << browser.output << "\nscreenshots kept in " << (out / "screenshots").string();
  EXPECT_NE(browser.output.find("\"version\":\"firefox/"), std::string::npos) << browser.output;
  if (!HasFailure()) fs::remove_all(out / "screenshots");
}

// Two runs side by side: one camera (dragging over one panel turns both), one slider, and the files of
// an earlier comparison with more frames are gone. Needs no display.
TEST_F(ReportSkinBlock, CompareShowsTwoRunsWithOneCameraAndOneSlider) {
  const fs::path out = test::scratchFolder();
  fs::create_directories(out / "compare" / "viewer" / "c");
  test::writeText(out / "compare" / "viewer" / "c" / "frame-00099.js", "stale");
  const auto run = runCommand("env -u DISPLAY " + kReport + " --compare " + work_.string() + " " + work_.string() +
                              " --output " + (out / "compare").string());
  ASSERT_EQ(run.exitCode, 0) << run.output;
  EXPECT_FALSE(fs::exists(out / "compare" / "viewer" / "c"));
  EXPECT_EQ(readText(out / "compare" / "viewer/runs.js").rfind("HexfleshViewer.open([\"a\",\"b\"]", 0), 0u);
  const auto a = callArgument(out / "compare/viewer/a/run.js", "HexfleshViewer.addRun");
  const auto b = callArgument(out / "compare/viewer/b/run.js", "HexfleshViewer.addRun");
  EXPECT_EQ(a["rest"], b["rest"]);
  EXPECT_EQ(readText(out / "compare/viewer/a/frame-00002.js").substr(30),
            readText(out / "compare/viewer/b/frame-00002.js").substr(30));
  const auto one = runCommand(kReport + " --compare " + work_.string());
  EXPECT_NE(one.exitCode, 0);
  const auto both =
      runCommand(kReport + " --compare " + work_.string() + " " + work_.string() + " --work " + work_.string());
  EXPECT_NE(both.exitCode, 0);
  EXPECT_NE(both.output.find("excludes"), std::string::npos) << both.output;
  if (const std::string missing = browserMissing(); !missing.empty())
    GTEST_SKIP() << missing << " is missing: the comparison's browser test skipped";
  const auto browser = checkViewerInChromium(out / "compare", out / "screenshots");
  EXPECT_EQ(browser.exitCode, 0) << browser.output << "\nscreenshots kept in " << (out / "screenshots").string();
  EXPECT_NE(browser.output.find("\"linkedCamera\":true"), std::string::npos) << browser.output;
  if (!HasFailure()) fs::remove_all(out / "screenshots");
}

}  // namespace
}  // namespace hexflesh
