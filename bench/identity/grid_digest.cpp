// bench_grid_digest: prints one line per grid of an OpenVDB file, with its name, type, transform,
// background, metadata (every item but the file's own UUID) and a hash of its active values with
// their coordinates, in the tree's order. Two writes of the same grids give the same lines, although
// the files differ (each write stamps a fresh UUID), so compare_outputs.sh compares grids by these.
//
//   ./build/bench/identity/bench_grid_digest work/skin_block/voxels.vdb
#include <openvdb/openvdb.h>
#define XXH_INLINE_ALL
#include <xxhash.h>

#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>

namespace {

class ValueDigest {
 public:
  ValueDigest() : state_(XXH3_createState()) { XXH3_128bits_reset(state_); }
  ~ValueDigest() { XXH3_freeState(state_); }
  ValueDigest(const ValueDigest&) = delete;
  ValueDigest& operator=(const ValueDigest&) = delete;
  void add(const void* data, std::size_t size) { XXH3_128bits_update(state_, data, size); }
  std::string hex() const {
    const XXH128_hash_t h = XXH3_128bits_digest(state_);
    char text[33];
    std::snprintf(text, sizeof text, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                  static_cast<unsigned long long>(h.low64));
    return text;
  }

 private:
  XXH3_state_t* state_;
};

// Active values and tiles with their bounding boxes: a tile of the same value over the same voxels as
// a set of leaf voxels would hash differently, which is right, since the trees then differ.
template <typename GridT>
std::string digestValues(const GridT& grid, openvdb::Index64& count) {
  ValueDigest digest;
  count = 0;
  for (auto it = grid.cbeginValueOn(); it; ++it) {
    const openvdb::CoordBBox box = it.getBoundingBox();
    const auto value = it.getValue();
    digest.add(box.min().data(), 3 * sizeof(openvdb::Int32));
    digest.add(box.max().data(), 3 * sizeof(openvdb::Int32));
    digest.add(&value, sizeof value);
    ++count;
  }
  const auto background = grid.background();
  digest.add(&background, sizeof background);
  return digest.hex();
}

std::string describeMetadata(const openvdb::MetaMap& meta) {
  std::ostringstream out;
  for (auto it = meta.beginMeta(); it != meta.endMeta(); ++it) {
    if (it->first == "uuid") continue;
    out << ' ' << it->first << '=' << it->second->str();
  }
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::fprintf(stderr,
                 "usage: bench_grid_digest FILE.vdb\n"
                 "Prints a digest of every grid's values and metadata, one line per grid.\n");
    return argc == 2 ? 0 : 2;
  }
  try {
    openvdb::initialize();
    openvdb::io::File file(argv[1]);
    file.open(false);
    const openvdb::GridPtrVecPtr grids = file.getGrids();
    file.close();
    for (const openvdb::GridBase::Ptr& base : *grids) {
      openvdb::Index64 count = 0;
      std::string values;
      if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(base))
        values = digestValues(*f, count);
      else if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(base))
        values = digestValues(*d, count);
      else if (auto i = openvdb::gridPtrCast<openvdb::Int32Grid>(base))
        values = digestValues(*i, count);
      else if (auto l = openvdb::gridPtrCast<openvdb::Int64Grid>(base))
        values = digestValues(*l, count);
      else if (auto b = openvdb::gridPtrCast<openvdb::BoolGrid>(base))
        values = digestValues(*b, count);
      else if (auto v = openvdb::gridPtrCast<openvdb::Vec3SGrid>(base))
        values = digestValues(*v, count);
      else {
        std::fprintf(stderr, "bench_grid_digest: %s: grid '%s' has type %s, which this tool does not read\n", argv[1],
                     base->getName().c_str(), base->type().c_str());
        return 1;
      }
      std::ostringstream transform;
      base->transform().print(transform);
      std::string oneLine = transform.str();
      for (char& c : oneLine)
        if (c == '\n') c = ' ';
      std::printf("%s %s values=%s active=%llu transform=[%s]%s\n", base->getName().c_str(), base->type().c_str(),
                  values.c_str(), static_cast<unsigned long long>(count), oneLine.c_str(),
                  describeMetadata(*base).c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_grid_digest: %s: %s\n", argv[1], e.what());
    return 1;
  }
  return 0;
}
