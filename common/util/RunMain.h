#pragma once
#include <functional>
#include <string>

namespace hexflesh {

/// The top of every executable: restarts the process once with glibc's transparent huge pages on
/// (GLIBC_TUNABLES=glibc.malloc.hugetlb=1) unless it was started with that tunable, sets the log prefix
/// to `program`, runs `body` and returns its exit status. An Error or any other exception is printed as one "program: error: …" line and gives exit
/// status 1; nothing else in the code base catches to report.
int runMain(const std::string& program, const std::function<int()>& body);

}  // namespace hexflesh
