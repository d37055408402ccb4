#pragma once
#include <fmt/core.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace hexflesh {

/// Prints one line to stderr, prefixed with the program name set by setLogPrefix().
void logLine(const std::string& line);
void setLogPrefix(const std::string& prefix);

template <typename... Args>
void logInfo(fmt::format_string<Args...> format, Args&&... args) {
  logLine(fmt::format(format, std::forward<Args>(args)...));
}
template <typename... Args>
void logWarning(fmt::format_string<Args...> format, Args&&... args) {
  logLine("warning: " + fmt::format(format, std::forward<Args>(args)...));
}

/// Wall-clock seconds since construction.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// Progress of a long loop, safe to advance from many threads. Silent for the first two seconds, so
/// that quick runs print nothing, then one line at most every second with the percentage done.
class Progress {
 public:
  Progress(std::string label, std::uint64_t total);
  void advance(std::uint64_t done = 1);
  /// Prints the closing line if anything was printed before.
  void finish();

 private:
  std::string label_;
  std::uint64_t total_;
  std::atomic<std::uint64_t> done_{0};
  Stopwatch clock_;
  std::atomic<double> lastPrint_{0.0};
  std::mutex printMutex_;
  bool printed_ = false;
};

/// Peak resident set size of this process so far, in bytes.
std::uint64_t peakResidentBytes();

}  // namespace hexflesh
