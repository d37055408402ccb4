#include "hexflesh/util/WriteFailure.h"

#include <fmt/core.h>
#include <sys/statvfs.h>

#include <cerrno>
#include <cstring>

#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

/// The nearest folder of `path` that exists, whose file system the write went to.
std::filesystem::path existingFolderOf(const std::filesystem::path& path) {
  std::filesystem::path folder = path.parent_path();
  std::error_code ignored;
  while (!folder.empty() && !std::filesystem::is_directory(folder, ignored)) folder = folder.parent_path();
  return folder.empty() ? std::filesystem::path(".") : folder;
}

// A file system with less than this left is full for our writes: HDF5 and OpenVDB write in blocks of
// up to a few MiB, and a tmpfs reports a few free blocks after refusing one.
constexpr unsigned long long kFullBelowBytes = 4ull << 20;

}  // namespace

std::string describeWriteFailure(const std::filesystem::path& path, int error, const std::string& what) {
  const std::filesystem::path folder = existingFolderOf(path);
  const std::string head =
      fmt::format("{}: cannot write{}", finalPathOf(path).string(), what.empty() ? "" : " " + what);
  struct statvfs status {};
  const bool known = statvfs(folder.c_str(), &status) == 0;
  const bool readOnly = error == EROFS || (error == 0 && known && (status.f_flag & ST_RDONLY));
  if (readOnly) return fmt::format("{}: {} is on a read-only file system", head, folder.string());
  if (error == ENOSPC || error == EDQUOT ||
      (known && static_cast<unsigned long long>(status.f_bavail) * status.f_frsize < kFullBelowBytes))
    return fmt::format("{}: no space left on {}", head, folder.string());
  if (error != 0) return fmt::format("{}: {}", head, std::strerror(error));
  return head;
}

void writeTextFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(describeWriteFailure(path, errno));
  out << text;
  closeWritten(out, path);
}

void closeWritten(std::ofstream& out, const std::filesystem::path& path) {
  out.flush();
  if (!out) throw Error(describeWriteFailure(path, errno));
  out.close();
  if (out.fail()) throw Error(describeWriteFailure(path, errno));
}

std::filesystem::path requireWritableFolder(const std::filesystem::path& folder) {
  std::error_code error;
  std::filesystem::path outermost;
  for (std::filesystem::path at = folder; !at.empty() && !std::filesystem::exists(at, error); at = at.parent_path())
    outermost = at;
  std::filesystem::create_directories(folder, error);
  if (error) throw Error(describeWriteFailure(folder / ".", error.value()));
  if (!std::filesystem::is_directory(folder))
    throw Error(fmt::format("{}: not a folder; give --work a folder (it is created if missing)", folder.string()));
  return outermost;
}

void removeEmptyFolders(const std::filesystem::path& folder, const std::filesystem::path& outermost) {
  if (outermost.empty()) return;
  std::error_code error;
  for (std::filesystem::path at = folder;; at = at.parent_path()) {
    if (!std::filesystem::remove(at, error)) return;  // not empty, or gone
    if (at == outermost || at.empty()) return;
  }
}

}  // namespace hexflesh
