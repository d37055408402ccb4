#include "hexflesh/util/RunMain.h"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <vector>

#include "hexflesh/util/Log.h"

namespace hexflesh {
namespace {

constexpr const char* kHugePagesTunable = "glibc.malloc.hugetlb=1";

/// The stages read and write tables of tens to hundreds of MB, and the first touch of every 4 KiB page of
/// a fresh buffer is a page fault: on the virtual machines measured (docs/benchmarks.md) those faults were
/// half of assemble's reading. Backed by transparent huge pages (where the kernel offers them, as
/// Debian's default "madvise" does) there are 512 times fewer. glibc asks for them only when its tunable
/// says so at start-up, so a process started without it starts itself again, once, with it; one started
/// with it (the pipeline and the benchmarks set it for their stages), or with the tunable set by the user
/// either way, runs as it is. If the restart fails, it runs as it is too.
void restartWithHugePages() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables && std::strstr(tunables, "glibc.malloc.hugetlb")) return;
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string line{std::istreambuf_iterator<char>(in), {}};
  if (line.empty()) return;
  // The arguments, each ended by a NUL.
  std::vector<char*> arguments;
  for (std::size_t start = 0; start < line.size();) {
    arguments.push_back(&line[start]);
    const std::size_t end = line.find('\0', start);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  arguments.push_back(nullptr);
  const std::string value = tunables && *tunables ? std::string(tunables) + ":" + kHugePagesTunable : kHugePagesTunable;
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", arguments.data());
}

}  // namespace

int runMain(const std::string& program, const std::function<int()>& body) {
  restartWithHugePages();
  setLogPrefix(program);
  try {
    return body();
  } catch (const std::exception& error) {
    logLine(std::string("error: ") + error.what());
  } catch (...) {
    logLine("error: unknown exception");
  }
  return 1;
}

}  // namespace hexflesh
