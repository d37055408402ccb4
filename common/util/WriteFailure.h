#pragma once
#include <filesystem>
#include <fstream>
#include <string>

namespace hexflesh {

/// The message for a failed write of `path`, saying why where the file system tells: "no space left on
/// <folder>" when its disk is full (or errno says so), "read-only file system", or the system's
/// reason for `errno`. Libraries that write through their own buffers (HDF5, OpenVDB) report only
/// that they failed; this names the cause a user can act on. A temporary output is named by its final
/// name (materials.h5, not materials.h5.tmp-123); `what` says what was being written ("dataset 'x'").
std::string describeWriteFailure(const std::filesystem::path& path, int error = 0, const std::string& what = "");

/// Writes `text` to `path` (created or truncated), flushed and closed, every step checked: a stream's
/// error after its last write shows only once it is flushed. Throws Error(describeWriteFailure).
void writeTextFile(const std::filesystem::path& path, const std::string& text);

/// Flushes and closes `out`, the stream of `path`; throws Error(describeWriteFailure) if any write to
/// it failed. For files written piece by piece.
void closeWritten(std::ofstream& out, const std::filesystem::path& path);

/// Creates `folder` if missing; throws Error naming it when it cannot be made or is not a folder.
/// Returns the outermost folder it created (empty if `folder` was there), for a failed run to take
/// away again.
std::filesystem::path requireWritableFolder(const std::filesystem::path& folder);

/// Removes `folder` and its parents up to `outermost` (a folder requireWritableFolder made), as far as
/// they are empty.
void removeEmptyFolders(const std::filesystem::path& folder, const std::filesystem::path& outermost);

}  // namespace hexflesh
