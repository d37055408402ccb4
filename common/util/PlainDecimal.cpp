#include "hexflesh/util/PlainDecimal.h"

#include <fmt/core.h>

#include <cstdlib>

namespace hexflesh {

std::string plainDecimal(double value) {
  // fmt's shortest form gives the fewest digits that read back as the same double, with an exponent
  // where that is shorter: move the decimal point instead.
  const std::string shortest = fmt::format("{}", value);
  const auto e = shortest.find_first_of("eE");
  if (e == std::string::npos) return shortest;
  const bool negative = shortest[0] == '-';
  std::string digits;
  for (std::size_t i = negative ? 1 : 0; i < e; ++i)
    if (shortest[i] != '.') digits += shortest[i];
  const long exponent = std::strtol(shortest.c_str() + e + 1, nullptr, 10);  // of the first digit
  std::string out = negative ? "-" : "";
  if (exponent < 0) {
    out += "0." + std::string(std::size_t(-exponent - 1), '0') + digits;
  } else if (std::size_t(exponent) + 1 >= digits.size()) {
    out += digits + std::string(std::size_t(exponent) + 1 - digits.size(), '0');
  } else {
    out += digits.substr(0, std::size_t(exponent) + 1) + "." + digits.substr(std::size_t(exponent) + 1);
  }
  return out;
}

}  // namespace hexflesh
