#include "hexflesh/fit-muscle/CentreLineFile.h"

#include <fmt/core.h>

#include <sstream>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/ReadTextFile.h"

namespace hexflesh {

std::vector<Eigen::Vector3d> parseCentreLine(const std::string& text, const std::string& source) {
  std::vector<Eigen::Vector3d> points;
  std::istringstream input(text);
  std::string line;
  for (std::size_t number = 1; std::getline(input, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::string word;
    if (!(std::istringstream(line) >> word)) continue;  // blank, or a comment only
    std::istringstream words(line);
    Eigen::Vector3d point;
    if (!(words >> point.x() >> point.y() >> point.z()) || (words >> word) || !point.allFinite())
      throw Error(fmt::format("{}:{}: expected three numbers 'x y z' (mm)", source, number));
    points.push_back(point);
  }
  if (points.size() < 2)
    throw Error(fmt::format("{}: a centre line needs at least 2 points, found {}", source, points.size()));
  return points;
}

std::vector<Eigen::Vector3d> readCentreLine(const std::filesystem::path& path) {
  return parseCentreLine(readTextFile(path, "centre line", maxCentreLineFileBytes, "one 'x y z' per line"),
                         path.string());
}

}  // namespace hexflesh
