#include "hexflesh/util/RunMain.h"

#include <exception>

#include "hexflesh/util/Log.h"

namespace hexflesh {

int runMain(const std::string& program, const std::function<int()>& body) {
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
