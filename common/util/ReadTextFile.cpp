#include "hexflesh/util/ReadTextFile.h"

#include <fmt/core.h>

#include <fstream>

#include "hexflesh/util/Error.h"

namespace hexflesh {

std::string readTextFile(const std::filesystem::path& path, const std::string& kind, std::size_t maxBytes,
                         const std::string& holds) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    throw Error(fmt::format("{}: is a directory, not a {} file", path.string(), kind));
  std::ifstream input(path, std::ios::binary);
  if (!input) throw Error(fmt::format("{}: cannot open the {} file", path.string(), kind));
  std::string text;
  char buffer[65536];
  while (input.read(buffer, sizeof buffer) || input.gcount() > 0) {
    text.append(buffer, std::size_t(input.gcount()));
    if (text.size() > maxBytes)
      throw Error(fmt::format("{}: more than {} MiB, too large for a {} file ({})", path.string(), maxBytes >> 20, kind,
                              holds));
  }
  if (input.bad()) throw Error(fmt::format("{}: cannot read the {} file", path.string(), kind));
  return text;
}

}  // namespace hexflesh
