#pragma once
#include <openvdb/openvdb.h>

#include <cstdint>
#include <filesystem>

namespace hexflesh {

/// Writes `grids` to the OpenVDB file `path` as openvdb::io::File does (seekable, so that readers may
/// load one grid by name), through a stream whose every failure is caught: io::File ignores errors
/// after it has opened the file, and a full disk would leave a cut file behind as if written. Throws
/// Error naming the file and the cause (describeWriteFailure: "no space left on ...").
/// `compression`: openvdb::io::COMPRESS_* flags, default io::File's.
void writeGridFile(const std::filesystem::path& path, const openvdb::GridPtrVec& grids,
                   std::uint32_t compression = openvdb::io::Archive::DEFAULT_COMPRESSION_FLAGS);

}  // namespace hexflesh
