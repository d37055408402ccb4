#pragma once
#include <functional>
#include <string>

namespace hexflesh {

/// The top of every executable: sets the log prefix to `program`, runs `body` and returns its exit
/// status. An Error or any other exception is printed as one "program: error: …" line and gives exit
/// status 1; nothing else in the code base catches to report.
int runMain(const std::string& program, const std::function<int()>& body);

}  // namespace hexflesh
