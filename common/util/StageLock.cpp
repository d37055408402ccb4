#include "hexflesh/util/StageLock.h"

#include <fcntl.h>
#include <fmt/core.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {
namespace {

/// The pid the holder wrote into the lock file, for the message; empty if it wrote none yet.
std::string holderOf(int descriptor) {
  char text[32] = {};
  const ssize_t size = pread(descriptor, text, sizeof text - 1, 0);
  return size > 0 ? std::string(text, static_cast<std::size_t>(size)) : std::string();
}

int lockWaiting(int descriptor, int operation) {
  int status;
  do status = flock(descriptor, operation);
  while (status != 0 && errno == EINTR);
  return status;
}

}  // namespace

std::filesystem::path StageLock::path(const std::filesystem::path& folder, const std::string& stage) {
  return folder / ("." + stage + ".lock");
}

StageLock::StageLock(const std::filesystem::path& folder, const std::string& stage) : path_(path(folder, stage)) {
  created_ = requireWritableFolder(folder);
  bool waited = false;
  for (;;) {
    descriptor_ = open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (descriptor_ < 0) throw Error(describeWriteFailure(path_, errno));
    if (lockWaiting(descriptor_, LOCK_EX | LOCK_NB) != 0) {
      if (errno != EWOULDBLOCK) fail("cannot lock");
      if (!waited) {
        const std::string holder = holderOf(descriptor_);
        logInfo("waiting for the run of hexflesh-{}{} that is writing {}", stage,
                holder.empty() ? std::string() : " (pid " + holder + ")", folder.string());
        waited = true;
      }
      if (lockWaiting(descriptor_, LOCK_EX) != 0) fail("cannot lock");
    }
    // The holder removes the file as it lets go (so that no lock file outlives its runs): a lock
    // taken on a file no longer at the path locks nothing, and the path is opened again.
    struct stat held {
    }, named{};
    if (fstat(descriptor_, &held) == 0 && stat(path_.c_str(), &named) == 0 && held.st_dev == named.st_dev &&
        held.st_ino == named.st_ino)
      break;
    close(descriptor_);
  }
  const std::string pid = std::to_string(static_cast<long>(getpid()));
  if (ftruncate(descriptor_, 0) != 0 || pwrite(descriptor_, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
    const int error = errno;
    unlink(path_.c_str());
    close(descriptor_);
    throw Error(describeWriteFailure(path_, error));
  }
}

void StageLock::fail(const char* what) {
  const int error = errno;
  close(descriptor_);
  descriptor_ = -1;
  throw Error(fmt::format("{}: {}: {}", path_.string(), what, std::strerror(error)));
}

StageLock::~StageLock() {
  if (descriptor_ < 0) return;
  unlink(path_.c_str());
  close(descriptor_);
}

}  // namespace hexflesh
