#include "hexflesh/vdb/WriteGridFile.h"

#include <fmt/core.h>
#include <openvdb/io/Archive.h>

#include <cerrno>
#include <fstream>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {
namespace {

/// io::File's writing onto a stream of ours: Archive's seekable write is protected.
class SeekableArchive : public openvdb::io::Archive {
 public:
  explicit SeekableArchive(std::uint32_t compression) { setCompression(compression); }
  void writeTo(std::ostream& out, const openvdb::GridPtrVec& grids) const {
    Archive::write(out, grids, /*seekable=*/true);
  }
};

}  // namespace

void writeGridFile(const std::filesystem::path& path, const openvdb::GridPtrVec& grids, std::uint32_t compression) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(describeWriteFailure(path, errno));
  try {
    SeekableArchive(compression).writeTo(out, grids);
  } catch (const openvdb::Exception& error) {
    throw Error(fmt::format("{}: cannot write grids: {}", path.string(), error.what()));
  }
  closeWritten(out, path);
}

}  // namespace hexflesh
