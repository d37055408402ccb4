#include "hexflesh/util/Log.h"

#include <sys/resource.h>

#include <cstdio>

namespace hexflesh {
namespace {
std::string& logPrefix() {
  static std::string prefix = "hexflesh";
  return prefix;
}
std::mutex& logMutex() {
  static std::mutex mutex;
  return mutex;
}
}  // namespace

void setLogPrefix(const std::string& prefix) { logPrefix() = prefix; }

void logLine(const std::string& line) {
  std::lock_guard<std::mutex> lock(logMutex());
  std::fprintf(stderr, "%s: %s\n", logPrefix().c_str(), line.c_str());
  std::fflush(stderr);
}

Progress::Progress(std::string label, std::uint64_t total) : label_(std::move(label)), total_(total) {}

void Progress::advance(std::uint64_t done) {
  const std::uint64_t now = done_.fetch_add(done) + done;
  const double elapsed = clock_.seconds();
  if (elapsed < 2.0 || elapsed - lastPrint_.load() < 1.0) return;
  std::unique_lock<std::mutex> lock(printMutex_, std::try_to_lock);
  if (!lock.owns_lock() || elapsed - lastPrint_.load() < 1.0) return;
  lastPrint_ = elapsed;
  printed_ = true;
  logInfo("{}: {:.0f}% ({}/{}), {:.1f} s", label_, total_ ? 100.0 * now / total_ : 100.0, now, total_, elapsed);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(printMutex_);
  if (printed_) logInfo("{}: done in {:.1f} s", label_, clock_.seconds());
}

std::uint64_t peakResidentBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::uint64_t>(usage.ru_maxrss) * 1024u;  // Linux reports kilobytes
}

}  // namespace hexflesh
