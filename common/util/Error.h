#pragma once
#include <stdexcept>
#include <string>

namespace hexflesh {

/// The one exception type of the library. Its message names the file, field or mesh at fault and what
/// is wrong with it; only a stage's main() catches it, prints it and exits non-zero.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace hexflesh
