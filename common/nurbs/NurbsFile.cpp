#include "hexflesh/nurbs/NurbsFile.h"

#include <fmt/core.h>

#include <cmath>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include <Eigen/Core>

#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/CoordinateRange.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

constexpr const char* kSurfaceMagic = "hexflesh-nurbs-surface";
constexpr const char* kVolumeMagic = "hexflesh-nurbs-volume";
constexpr int kVersion = 1;
constexpr const char* kDirectionNames[3] = {"u", "v", "w"};

/// A file's contents before they become a surface or a volume, with the lines each part came from.
struct NurbsNet {
  int dimensions = 2;
  std::string name;
  std::array<int, 3> degrees{0, 0, 0}, counts{0, 0, 0};
  std::array<std::vector<double>, 3> knots;
  int closed = -1, along = -1, collapsed = -1;
  std::vector<Eigen::Vector4d> points;  ///< x y z w
  std::vector<int> pointLines;
  std::map<std::string, int> lines;  ///< keyword -> line
};

struct Line {
  int number = 0;
  std::vector<std::string> words;
};

class Parser {
 public:
  Parser(std::istream& input, std::string source) : source_(std::move(source)) {
    std::string text;
    int number = 0;
    while (std::getline(input, text)) {
      ++number;
      const auto hash = text.find('#');
      if (hash != std::string::npos) text.resize(hash);
      std::istringstream words(text);
      Line line{number, {}};
      for (std::string word; words >> word;) line.words.push_back(word);
      if (!line.words.empty()) lines_.push_back(std::move(line));
    }
  }

  [[noreturn]] void fail(int lineNumber, const std::string& message) const {
    const std::string muscle = name_.empty() ? std::string() : fmt::format(" muscle '{}':", name_);
    if (lineNumber > 0) throw Error(fmt::format("{}:{}:{} {}", source_, lineNumber, muscle, message));
    throw Error(fmt::format("{}:{} {}", source_, muscle, message));
  }

  double number(const Line& line, std::size_t word, const char* what) const {
    const std::string& text = line.words.at(word);
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || errno == ERANGE)
      fail(line.number, fmt::format("{} '{}' is not a number", what, text));
    return value;
  }

  int integer(const Line& line, std::size_t word, const char* what) const {
    const std::string& text = line.words.at(word);
    char* end = nullptr;
    const long value = std::strtol(text.c_str(), &end, 10);
    if (end != text.c_str() + text.size() || value < -1000000000L || value > 1000000000L)
      fail(line.number, fmt::format("{} '{}' is not an integer", what, text));
    return static_cast<int>(value);
  }

  /// u, v (and w in a volume), or -1 for "none" where `noneAllowed`.
  int direction(const Line& line, std::size_t word, int dimensions, bool noneAllowed = false) const {
    const std::string& text = line.words.at(word);
    if (noneAllowed && text == "none") return -1;
    for (int d = 0; d < dimensions; ++d)
      if (text == kDirectionNames[d]) return d;
    fail(line.number, fmt::format("direction '{}' must be {}{}", text, dimensions == 2 ? "u or v" : "u, v or w",
                                  noneAllowed ? " or none" : ""));
  }

  void expectWords(const Line& line, std::size_t count, const char* usage) const {
    if (line.words.size() != count)
      fail(line.number, fmt::format("expected '{}', found {} words", usage, line.words.size()));
  }

  /// The first line: which form (2 for a surface, 3 for a volume), version checked.
  int form() const {
    if (lines_.empty())
      fail(0, fmt::format("empty file, expected '{} {}' or '{} {}'", kSurfaceMagic, kVersion, kVolumeMagic, kVersion));
    const Line& first = lines_[0];
    const int dimensions = first.words[0] == kSurfaceMagic ? 2 : first.words[0] == kVolumeMagic ? 3 : 0;
    if (dimensions == 0)
      fail(first.number, fmt::format("not a hexflesh NURBS file (first line must be '{} {}' or '{} {}')", kSurfaceMagic,
                                     kVersion, kVolumeMagic, kVersion));
    expectWords(first, 2, dimensions == 2 ? "hexflesh-nurbs-surface <version>" : "hexflesh-nurbs-volume <version>");
    if (integer(first, 1, "version") != kVersion)
      fail(first.number,
           fmt::format("version {} is not supported (this program reads version {})", first.words[1], kVersion));
    return dimensions;
  }

  /// Parses the header and the control points of a file of `dimensions` parametric directions.
  NurbsNet parseNet(int dimensions) {
    NurbsNet net;
    net.dimensions = dimensions;
    std::map<std::string, int> seen;  // keyword -> line, to reject repeats and report missing ones
    std::size_t index = 1;
    for (; index < lines_.size(); ++index) {
      const Line& line = lines_[index];
      const std::string& keyword = line.words[0];
      std::string key = keyword;
      if (keyword == "knots" && line.words.size() >= 2) key += " " + line.words[1];
      if (seen.count(key)) fail(line.number, fmt::format("'{}' given twice (first on line {})", key, seen[key]));
      seen[key] = line.number;
      if (keyword == "points") {
        expectWords(line, 1, "points");
        ++index;
        break;
      }
      parseHeaderLine(line, net);
    }
    net.lines = seen;
    std::vector<std::string> required = {"name",  "degrees", "counts",  "closed",
                                         "along", "knots u", "knots v", "points"};
    if (dimensions == 3) required.insert(required.end(), {"collapsed", "knots w"});
    for (const auto& keyword : required)
      if (!seen.count(keyword)) fail(0, fmt::format("missing '{}' line", keyword));
    if (dimensions == 2 && net.closed == net.along)
      fail(seen["along"],
           fmt::format("the along direction must differ from the closed direction (line {})", seen["closed"]));
    if (dimensions == 3 && net.collapsed >= 0 && (net.collapsed == net.along || net.collapsed == net.closed))
      fail(seen["collapsed"], "the collapsed direction must differ from the along and the closed direction");
    std::size_t total = 1;
    for (int d = 0; d < dimensions; ++d) total *= std::size_t(net.counts[d]);
    for (; index < lines_.size() && net.points.size() < total; ++index) {
      const Line& line = lines_[index];
      expectWords(line, 4, "x y z weight");
      net.points.emplace_back(number(line, 0, "x"), number(line, 1, "y"), number(line, 2, "z"),
                              number(line, 3, "weight"));
      for (int a = 0; a < 3; ++a)
        if (!(std::abs(net.points.back()[a]) <= kFarthestCoordinate))
          fail(line.number, fmt::format("control point {} lies more than {:g} mm from the origin (a stray value, or "
                                        "other units than mm)",
                                        net.points.size() - 1, kFarthestCoordinate));
      net.pointLines.push_back(line.number);
    }
    if (net.points.size() < total)
      fail(lines_.back().number,
           fmt::format("{} control points, but counts {} need {}", net.points.size(),
                       dimensions == 2 ? fmt::format("{} x {}", net.counts[0], net.counts[1])
                                       : fmt::format("{} x {} x {}", net.counts[0], net.counts[1], net.counts[2]),
                       total));
    if (index < lines_.size()) fail(lines_[index].number, fmt::format("content after the {} control points", total));
    return net;
  }

 private:
  void parseHeaderLine(const Line& line, NurbsNet& net) {
    const std::string& keyword = line.words[0];
    const int dims = net.dimensions;
    if (keyword == "name") {
      expectWords(line, 2, "name <muscle>");
      net.name = line.words[1];
      name_ = net.name;
    } else if (keyword == "degrees") {
      expectWords(line, std::size_t(1 + dims), dims == 2 ? "degrees <u> <v>" : "degrees <u> <v> <w>");
      for (int d = 0; d < dims; ++d) net.degrees[d] = integer(line, std::size_t(1 + d), "degree");
    } else if (keyword == "counts") {
      expectWords(line, std::size_t(1 + dims), dims == 2 ? "counts <u> <v>" : "counts <u> <v> <w>");
      for (int d = 0; d < dims; ++d) {
        net.counts[d] = integer(line, std::size_t(1 + d), "count");
        if (net.counts[d] < 1 || net.counts[d] > 100000)
          fail(line.number, fmt::format("count {} is outside 1..100000", net.counts[d]));
      }
      if (std::int64_t(net.counts[0]) * net.counts[1] * (dims == 3 ? net.counts[2] : 1) > 10000000)
        fail(line.number, "more than 10 million control points");
    } else if (keyword == "closed") {
      expectWords(line, 2, "closed <direction>");
      net.closed = direction(line, 1, dims, dims == 3);
    } else if (keyword == "along") {
      expectWords(line, 2, "along <direction>");
      net.along = direction(line, 1, dims);
    } else if (keyword == "collapsed" && dims == 3) {
      expectWords(line, 2, "collapsed <direction>");
      net.collapsed = direction(line, 1, dims, true);
    } else if (keyword == "knots") {
      if (line.words.size() < 2) fail(line.number, "expected 'knots <direction> <values...>'");
      const int d = direction(line, 1, dims);
      for (std::size_t w = 2; w < line.words.size(); ++w) net.knots[d].push_back(number(line, w, "knot"));
    } else {
      fail(line.number, fmt::format("unknown keyword '{}'", keyword));
    }
  }

 private:
  std::string source_;
  std::string name_;
  std::vector<Line> lines_;
};

/// The surface of a 2-direction file, validated; a defect names its line.
NurbsSurface surfaceFromNet(const Parser& parser, const NurbsNet& net) {
  NurbsSurface surface;
  surface.name = net.name;
  for (int d = 0; d < 2; ++d) {
    surface.degrees[d] = net.degrees[d];
    surface.counts[d] = net.counts[d];
    surface.knots[d] = net.knots[d];
  }
  surface.closedDirection = net.closed;
  surface.alongDirection = net.along;
  for (const auto& point : net.points) {
    surface.controlPoints.push_back(point.head<3>());
    surface.weights.push_back(point[3]);
  }
  if (auto defect = findNurbsSurfaceDefect(surface)) {
    int lineNumber = net.lines.at("degrees");
    if (defect->where == NurbsSurfaceDefect::Where::Knots)
      lineNumber = net.lines.at(std::string("knots ") + kDirectionNames[defect->direction]);
    if (defect->where == NurbsSurfaceDefect::Where::ControlPoint)
      lineNumber = net.pointLines[std::size_t(defect->controlPointIndex)];
    parser.fail(lineNumber, defect->message);
  }
  return surface;
}

/// Writes a muscle's file through a temporary renamed into place, so that a failure leaves no partial
/// file; the name must be one word (the format's `name` line).
template <class Write>
void writeThroughTemporary(const std::filesystem::path& path, const std::string& name, const char* form, Write write) {
  if (name.empty() || name.find_first_of(" \t\n#") != std::string::npos)
    throw Error(fmt::format("{}: muscle name '{}' must be one word without '#'", path.string(), name));
  AtomicOutput outputs;
  const auto temporary = outputs.add(path);
  {
    std::ofstream output(temporary);
    if (!output) throw Error(fmt::format("{}: cannot write NURBS {} file", path.string(), form));
    write(output);
    output.flush();
    if (!output) throw Error(fmt::format("{}: writing the NURBS {} failed", path.string(), form));
  }
  outputs.commit();
}

}  // namespace

NurbsSurface readNurbsSurface(std::istream& input, const std::string& sourceName) {
  Parser parser(input, sourceName);
  if (parser.form() != 2) parser.fail(0, "this is a NURBS volume (hexflesh-nurbs-volume), where a surface is expected");
  return surfaceFromNet(parser, parser.parseNet(2));
}

NurbsSurface readNurbsSurface(const std::filesystem::path& path) {
  std::ifstream input(path);
  if (!input) throw Error(fmt::format("{}: cannot open NURBS surface file", path.string()));
  return readNurbsSurface(input, path.string());
}

NurbsVolume readNurbsMuscleVolume(std::istream& input, const std::string& sourceName) {
  Parser parser(input, sourceName);
  const int dimensions = parser.form();
  const NurbsNet net = parser.parseNet(dimensions);
  if (dimensions == 2) return makeNurbsVolumeFromSurface(surfaceFromNet(parser, net));
  NurbsVolume volume;
  volume.name = net.name;
  volume.degrees = net.degrees;
  volume.counts = net.counts;
  volume.knots = net.knots;
  volume.closedDirection = net.closed;
  volume.alongDirection = net.along;
  volume.collapsedDirection = net.collapsed;
  for (const auto& point : net.points) {
    const Eigen::Vector3d position = point.head<3>();
    volume.homogeneousControlPoints.push_back(Eigen::Vector4d(0, 0, 0, point[3]));
    volume.homogeneousControlPoints.back().head<3>() = point[3] * position;
  }
  try {
    checkNurbsVolume(volume, fmt::format("muscle '{}'", net.name));
  } catch (const Error& error) {
    throw Error(fmt::format("{}:{}: {}", sourceName, net.lines.at("degrees"), error.what()));
  }
  return volume;
}

NurbsVolume readNurbsMuscleVolume(const std::filesystem::path& path) {
  std::ifstream input(path);
  if (!input) throw Error(fmt::format("{}: cannot open NURBS file", path.string()));
  return readNurbsMuscleVolume(input, path.string());
}

void writeNurbsSurface(const NurbsSurface& surface, std::ostream& output) {
  const char* direction[2] = {"u", "v"};
  output << fmt::format("{} {}\n", kSurfaceMagic, kVersion);
  output << "# hexflesh muscle surface; format: docs/nurbs-format.md\n";
  output << fmt::format("name {}\n", surface.name);
  output << fmt::format("degrees {} {}\n", surface.degrees[0], surface.degrees[1]);
  output << fmt::format("counts {} {}\n", surface.counts[0], surface.counts[1]);
  output << fmt::format("closed {}\n", direction[surface.closedDirection]);
  output << fmt::format("along {}\n", direction[surface.alongDirection]);
  for (int d = 0; d < 2; ++d) {
    output << "knots " << direction[d];
    for (double knot : surface.knots[d]) output << fmt::format(" {:.17g}", knot);
    output << "\n";
  }
  output << "points  # x y z weight, u varies fastest\n";
  for (std::size_t i = 0; i < surface.controlPoints.size(); ++i) {
    const auto& point = surface.controlPoints[i];
    output << fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", point.x(), point.y(), point.z(), surface.weights[i]);
  }
}

void writeNurbsSurface(const NurbsSurface& surface, const std::filesystem::path& path) {
  checkNurbsSurface(surface, fmt::format("{}: muscle '{}'", path.string(), surface.name));
  writeThroughTemporary(path, surface.name, "surface",
                        [&](std::ostream& output) { writeNurbsSurface(surface, output); });
}

}  // namespace hexflesh

namespace hexflesh {

void writeNurbsVolume(const NurbsVolume& volume, std::ostream& output) {
  auto name = [](int direction) { return direction < 0 ? "none" : kDirectionNames[direction]; };
  output << fmt::format("{} {}\n", kVolumeMagic, kVersion);
  output << "# hexflesh muscle volume; format: docs/nurbs-format.md\n";
  output << fmt::format("name {}\n", volume.name);
  output << fmt::format("degrees {} {} {}\n", volume.degrees[0], volume.degrees[1], volume.degrees[2]);
  output << fmt::format("counts {} {} {}\n", volume.counts[0], volume.counts[1], volume.counts[2]);
  output << fmt::format("closed {}\n", name(volume.closedDirection));
  output << fmt::format("along {}\n", name(volume.alongDirection));
  output << fmt::format("collapsed {}\n", name(volume.collapsedDirection));
  for (int d = 0; d < 3; ++d) {
    output << "knots " << kDirectionNames[d];
    for (double knot : volume.knots[d]) output << fmt::format(" {:.17g}", knot);
    output << "\n";
  }
  output << "points  # x y z weight, u fastest, then v, then w\n";
  for (const auto& h : volume.homogeneousControlPoints) {
    const Eigen::Vector3d point = h.head<3>() / h[3];
    output << fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", point.x(), point.y(), point.z(), h[3]);
  }
}

void writeNurbsVolume(const NurbsVolume& volume, const std::filesystem::path& path) {
  checkNurbsVolume(volume, fmt::format("{}: muscle '{}'", path.string(), volume.name));
  writeThroughTemporary(path, volume.name, "volume", [&](std::ostream& output) { writeNurbsVolume(volume, output); });
}

}  // namespace hexflesh
