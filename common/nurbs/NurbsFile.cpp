#include "hexflesh/nurbs/NurbsFile.h"

#include <fmt/core.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

constexpr const char* kMagic = "hexflesh-nurbs-surface";
constexpr int kVersion = 1;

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

  int direction(const Line& line, std::size_t word) const {
    const std::string& text = line.words.at(word);
    if (text == "u") return 0;
    if (text == "v") return 1;
    fail(line.number, fmt::format("direction '{}' must be u or v", text));
  }

  void expectWords(const Line& line, std::size_t count, const char* usage) const {
    if (line.words.size() != count)
      fail(line.number, fmt::format("expected '{}', found {} words", usage, line.words.size()));
  }

  NurbsSurface parse() {
    if (lines_.empty()) fail(0, fmt::format("empty file, expected '{} {}'", kMagic, kVersion));
    const Line& first = lines_[0];
    if (first.words[0] != kMagic)
      fail(first.number, fmt::format("not a hexflesh NURBS surface (first line must be '{} {}')", kMagic, kVersion));
    expectWords(first, 2, "hexflesh-nurbs-surface <version>");
    if (integer(first, 1, "version") != kVersion)
      fail(first.number,
           fmt::format("version {} is not supported (this program reads version {})", first.words[1], kVersion));
    NurbsSurface surface;
    std::map<std::string, int> seen;  // keyword -> line, to reject repeats and report missing ones
    std::array<int, 2> knotLines{0, 0};
    int closedLine = 0, alongLine = 0;
    std::size_t index = 1;
    for (; index < lines_.size(); ++index) {
      const Line& line = lines_[index];
      const std::string& keyword = line.words[0];
      std::string key = keyword;
      if (keyword == "knots" && line.words.size() >= 2) key += " " + line.words[1];
      if (seen.count(key)) fail(line.number, fmt::format("'{}' given twice (first on line {})", key, seen[key]));
      seen[key] = line.number;
      if (keyword == "name") {
        expectWords(line, 2, "name <muscle>");
        surface.name = line.words[1];
        name_ = surface.name;
      } else if (keyword == "degrees") {
        expectWords(line, 3, "degrees <degree u> <degree v>");
        for (int d = 0; d < 2; ++d) surface.degrees[d] = integer(line, 1 + d, "degree");
      } else if (keyword == "counts") {
        expectWords(line, 3, "counts <control points along u> <along v>");
        for (int d = 0; d < 2; ++d) {
          surface.counts[d] = integer(line, 1 + d, "count");
          if (surface.counts[d] < 1 || surface.counts[d] > 100000)
            fail(line.number, fmt::format("count {} is outside 1..100000", surface.counts[d]));
        }
      } else if (keyword == "closed") {
        expectWords(line, 2, "closed <u|v>");
        surface.closedDirection = direction(line, 1);
        closedLine = line.number;
      } else if (keyword == "along") {
        expectWords(line, 2, "along <u|v>");
        surface.alongDirection = direction(line, 1);
        alongLine = line.number;
      } else if (keyword == "knots") {
        if (line.words.size() < 2) fail(line.number, "expected 'knots <u|v> <values...>'");
        const int d = direction(line, 1);
        knotLines[d] = line.number;
        for (std::size_t w = 2; w < line.words.size(); ++w) surface.knots[d].push_back(number(line, w, "knot"));
      } else if (keyword == "points") {
        expectWords(line, 1, "points");
        ++index;
        break;
      } else {
        fail(line.number, fmt::format("unknown keyword '{}'", keyword));
      }
    }
    for (const char* required : {"name", "degrees", "counts", "closed", "along", "knots u", "knots v", "points"})
      if (!seen.count(required)) fail(0, fmt::format("missing '{}' line", required));
    if (surface.closedDirection == surface.alongDirection)
      fail(alongLine, fmt::format("the along direction must differ from the closed direction (line {})", closedLine));
    const int total = surface.counts[0] * surface.counts[1];
    std::vector<int> pointLines;
    for (; index < lines_.size() && static_cast<int>(pointLines.size()) < total; ++index) {
      const Line& line = lines_[index];
      expectWords(line, 4, "x y z weight");
      surface.controlPoints.emplace_back(number(line, 0, "x"), number(line, 1, "y"), number(line, 2, "z"));
      surface.weights.push_back(number(line, 3, "weight"));
      pointLines.push_back(line.number);
    }
    if (static_cast<int>(pointLines.size()) < total)
      fail(lines_.back().number, fmt::format("{} control points, but counts {} x {} need {}", pointLines.size(),
                                             surface.counts[0], surface.counts[1], total));
    if (index < lines_.size()) fail(lines_[index].number, fmt::format("content after the {} control points", total));
    if (auto defect = findNurbsSurfaceDefect(surface)) {
      int lineNumber = seen["degrees"];
      if (defect->where == NurbsSurfaceDefect::Where::Knots) lineNumber = knotLines[defect->direction];
      if (defect->where == NurbsSurfaceDefect::Where::ControlPoint) lineNumber = pointLines[defect->controlPointIndex];
      fail(lineNumber, defect->message);
    }
    return surface;
  }

 private:
  std::string source_;
  std::string name_;
  std::vector<Line> lines_;
};

}  // namespace

NurbsSurface readNurbsSurface(std::istream& input, const std::string& sourceName) {
  return Parser(input, sourceName).parse();
}

NurbsSurface readNurbsSurface(const std::filesystem::path& path) {
  std::ifstream input(path);
  if (!input) throw Error(fmt::format("{}: cannot open NURBS surface file", path.string()));
  return readNurbsSurface(input, path.string());
}

void writeNurbsSurface(const NurbsSurface& surface, std::ostream& output) {
  const char* direction[2] = {"u", "v"};
  output << fmt::format("{} {}\n", kMagic, kVersion);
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
  if (surface.name.empty() || surface.name.find_first_of(" \t\n#") != std::string::npos)
    throw Error(fmt::format("{}: muscle name '{}' must be one word without '#'", path.string(), surface.name));
  AtomicOutput outputs;
  const auto temporary = outputs.add(path);
  {
    std::ofstream output(temporary);
    if (!output) throw Error(fmt::format("{}: cannot write NURBS surface file", path.string()));
    writeNurbsSurface(surface, output);
    output.flush();
    if (!output) throw Error(fmt::format("{}: writing the NURBS surface failed", path.string()));
  }
  outputs.commit();
}

}  // namespace hexflesh
