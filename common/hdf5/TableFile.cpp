#include "hexflesh/hdf5/TableFile.h"

#include <fmt/core.h>
#include <hdf5.h>
#include <libdeflate.h>
#include <tbb/parallel_for.h>

#include <cerrno>
#include <cstring>
#include <functional>
#include <memory>
#include <numeric>
#include <set>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {
namespace {

template <typename T>
hid_t nativeType();
template <>
hid_t nativeType<float>() {
  return H5T_NATIVE_FLOAT;
}
template <>
hid_t nativeType<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t nativeType<std::int8_t>() {
  return H5T_NATIVE_INT8;
}
template <>
hid_t nativeType<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}
template <>
hid_t nativeType<std::int32_t>() {
  return H5T_NATIVE_INT32;
}
template <>
hid_t nativeType<std::uint32_t>() {
  return H5T_NATIVE_UINT32;
}
template <>
hid_t nativeType<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
hid_t nativeType<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}

/// Chunks of about this many bytes: large enough to compress, small enough to read piecewise and to
/// compress several of a dataset at once.
constexpr std::size_t kChunkBytes = std::size_t{1} << 18;
/// A frame is written while the solver steps on: its chunks are smaller, so that more threads deflate
/// one frame side by side (deflate's window is 32 KiB, so they compress about as well).
constexpr std::size_t kFrameChunkBytes = std::size_t{1} << 16;
constexpr int kDeflateLevel = 1;

/// One chunk as HDF5's shuffle and deflate filters store it: the bytes of its elements grouped by
/// their place in the element (the shuffle), then a zlib stream of them, which the deflate filter
/// inflates on reading. libdeflate makes that stream about three times as fast as zlib's compress2 at the
/// same size (docs/benchmarks.md), and the same bytes for the same chunk on every thread.
std::vector<unsigned char> shuffleAndDeflate(const unsigned char* chunk, std::size_t bytes, std::size_t elementSize) {
  std::vector<unsigned char> shuffled(bytes);
  const std::size_t elements = bytes / elementSize;
  for (std::size_t e = 0; e < elements; ++e)
    for (std::size_t b = 0; b < elementSize; ++b) shuffled[b * elements + e] = chunk[e * elementSize + b];
  // A compressor holds about 1 MB of tables: one per thread, kept for the thread's life.
  thread_local const std::unique_ptr<libdeflate_compressor, void (*)(libdeflate_compressor*)> compressor(
      libdeflate_alloc_compressor(kDeflateLevel), libdeflate_free_compressor);
  if (!compressor) throw Error("libdeflate could not allocate a compressor (out of memory)");
  std::vector<unsigned char> deflated(libdeflate_zlib_compress_bound(compressor.get(), bytes));
  const std::size_t size =
      libdeflate_zlib_compress(compressor.get(), shuffled.data(), bytes, deflated.data(), deflated.size());
  if (size == 0) throw Error("libdeflate could not compress a chunk");
  deflated.resize(size);
  return deflated;
}

/// Closes an HDF5 handle on scope exit.
class Handle {
 public:
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

/// The `slices` consecutive chunks of `count` values of `elementSize` bytes, `sliceElements` each, as the
/// shuffle and deflate filters store them: slice k holds the values from k · sliceElements on (the
/// last may be short and is padded with zeros to the whole chunk). Compressed in parallel: the same
/// bytes for any thread count.
std::vector<std::vector<unsigned char>> deflateSlices(const void* data, std::size_t elementSize, std::size_t count,
                                                      std::size_t sliceElements) {
  const std::size_t slices = (count + sliceElements - 1) / sliceElements, sliceBytes = sliceElements * elementSize;
  const auto* bytes = static_cast<const unsigned char*>(data);
  std::vector<std::vector<unsigned char>> deflated(slices);
  tbb::parallel_for(std::size_t{0}, slices, [&](std::size_t k) {
    const std::size_t first = k * sliceBytes, length = std::min(sliceBytes, count * elementSize - first);
    if (length == sliceBytes) {
      deflated[k] = shuffleAndDeflate(bytes + first, sliceBytes, elementSize);
    } else {
      std::vector<unsigned char> padded(sliceBytes, 0);
      std::memcpy(padded.data(), bytes + first, length);
      deflated[k] = shuffleAndDeflate(padded.data(), sliceBytes, elementSize);
    }
  });
  return deflated;
}

/// Stores compressed chunks (deflateSlices) of a chunked dataset whose filters are shuffle and deflate,
/// chunk k at chunk offset `offsetOf(k)`, in order with H5Dwrite_chunk.
void writeDeflatedChunks(hid_t dataset, const std::vector<std::vector<unsigned char>>& deflated,
                         const std::function<std::vector<hsize_t>(std::size_t)>& offsetOf,
                         const std::filesystem::path& path, const std::string& name) {
  for (std::size_t k = 0; k < deflated.size(); ++k)
    if (H5Dwrite_chunk(dataset, H5P_DEFAULT, 0, offsetOf(k).data(), deflated[k].size(), deflated[k].data()) < 0)
      throw Error(describeWriteFailure(path, 0, fmt::format("dataset '{}' (chunk {})", name, k)));
}

/// HDF5 prints a stack of its own on every failure; our messages say what failed instead. And HDF5's
/// clean-up at exit is not registered: after a write failed (a full disk), a file whose close failed
/// stays half-closed in HDF5's tables, and closing it again at exit crashes inside the library. Every
/// file this program writes is closed, and its close checked, before exit (TableFile::close), so
/// nothing is left for that clean-up to do.
struct SilenceHdf5 {
  SilenceHdf5() {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
};
const SilenceHdf5 silenceHdf5;

std::uint64_t product(const std::vector<std::uint64_t>& shape) {
  return std::accumulate(shape.begin(), shape.end(), std::uint64_t{1}, std::multiplies<>());
}

std::string shapeText(const std::vector<std::uint64_t>& shape) {
  std::string text;
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? " x " : "") + std::to_string(shape[i]);
  return text.empty() ? "scalar" : text;
}

std::string parentOf(const std::string& name) {
  const auto slash = name.rfind('/');
  return slash == std::string::npos || slash == 0 ? std::string() : name.substr(0, slash);
}

/// Property list that keeps object times out of the file.
Handle untimedCreationList(hid_t propertyClass) {
  Handle list(H5Pcreate(propertyClass), H5Pclose);
  H5Pset_obj_track_times(list, false);
  return list;
}

}  // namespace

TableFile::TableFile(const std::filesystem::path& path, Mode mode) : path_(path) {
  if (mode == Mode::Read) {
    if (!std::filesystem::exists(path)) throw Error(fmt::format("{}: no such file", path.string()));
    file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file_ < 0) throw Error(fmt::format("{}: not a readable HDF5 file", path.string()));
  } else {
    Handle fileList = untimedCreationList(H5P_FILE_CREATE);
    file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fileList, H5P_DEFAULT);
    if (file_ < 0) throw Error(describeWriteFailure(path, errno, "HDF5 file"));
  }
}

TableFile::~TableFile() {
  if (file_ >= 0) H5Fclose(file_);
}

TableFile::TableFile(TableFile&& other) noexcept
    : path_(std::move(other.path_)), file_(other.file_), rowLayouts_(std::move(other.rowLayouts_)) {
  other.file_ = -1;
}

void TableFile::close() {
  if (file_ < 0) return;
  const herr_t status = H5Fclose(file_);
  file_ = -1;
  if (status < 0) throw Error(describeWriteFailure(path_, 0, "(closing the file)"));
}

bool TableFile::exists(const std::string& object) const {
  if (object.empty() || object == "/") return true;
  // H5Lexists fails on a missing intermediate group, so test each level.
  std::string prefix;
  std::size_t start = object[0] == '/' ? 1 : 0;
  while (start <= object.size()) {
    const auto slash = object.find('/', start);
    prefix = object.substr(0, slash);
    if (H5Lexists(file_, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return true;
}

void TableFile::createGroup(const std::string& group) {
  if (group.empty() || exists(group)) return;
  createGroup(parentOf(group));
  Handle groupList = untimedCreationList(H5P_GROUP_CREATE);
  Handle id(H5Gcreate2(file_, group.c_str(), H5P_DEFAULT, groupList, H5P_DEFAULT), H5Gclose);
  if (!id.valid()) throw Error(describeWriteFailure(path_, 0, fmt::format("group '{}'", group)));
}

template <typename T>
void TableFile::write(const std::string& name, const T* data, std::size_t count,
                      const std::vector<std::uint64_t>& shape, bool compress) {
  if (product(shape) != count)
    throw Error(
        fmt::format("{}: dataset '{}' has {} values but shape {}", path_.string(), name, count, shapeText(shape)));
  createGroup(parentOf(name));
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle datasetList = untimedCreationList(H5P_DATASET_CREATE);
  const bool chunked = compress && count && !dims.empty();
  std::vector<hsize_t> chunk = dims;
  const hsize_t rowValues = dims.empty() ? 1 : product(shape) / std::max<hsize_t>(dims[0], 1);
  if (chunked) {
    // Chunks of whole rows, about kChunkBytes each.
    chunk[0] =
        std::max<hsize_t>(1, std::min<hsize_t>(dims[0], kChunkBytes / sizeof(T) / std::max<hsize_t>(rowValues, 1)));
    H5Pset_chunk(datasetList, static_cast<int>(chunk.size()), chunk.data());
    H5Pset_shuffle(datasetList);
    H5Pset_deflate(datasetList, kDeflateLevel);
  }
  Handle dataset(H5Dcreate2(file_, name.c_str(), nativeType<T>(), space, H5P_DEFAULT, datasetList, H5P_DEFAULT),
                 H5Dclose);
  if (!dataset.valid()) throw Error(describeWriteFailure(path_, 0, fmt::format("dataset '{}' (creating it)", name)));
  if (chunked) {
    writeDeflatedChunks(
        dataset, deflateSlices(data, sizeof(T), count, std::size_t(chunk[0] * rowValues)),
        [&](std::size_t k) {
          std::vector<hsize_t> offset(dims.size(), 0);
          offset[0] = hsize_t(k) * chunk[0];
          return offset;
        },
        path_, name);
  } else if (count && H5Dwrite(dataset, nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    throw Error(describeWriteFailure(path_, 0, fmt::format("dataset '{}'", name)));
  }
}

std::vector<std::uint64_t> TableFile::shape(const std::string& name) const {
  if (!exists(name)) throw Error(fmt::format("{}: no dataset '{}'", path_.string(), name));
  Handle dataset(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) throw Error(fmt::format("{}: '{}' is not a dataset", path_.string(), name));
  Handle space(H5Dget_space(dataset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return {dims.begin(), dims.end()};
}

template <typename T>
void TableFile::readInto(const std::string& name, T* out, std::size_t count) const {
  const std::vector<std::uint64_t> dims = shape(name);
  if (product(dims) != count)
    throw Error(fmt::format("{}: dataset '{}' holds {} values, not {}", path_.string(), name, product(dims), count));
  Handle dataset(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
  Handle storedType(H5Dget_type(dataset), H5Tclose);
  if (H5Tequal(storedType, nativeType<T>()) <= 0)
    throw Error(fmt::format("{}: dataset '{}' is stored with another element type", path_.string(), name));
  if (count && H5Dread(dataset, nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
    throw Error(fmt::format("{}: cannot read dataset '{}'", path_.string(), name));
}

template <typename T>
std::vector<T> TableFile::read(const std::string& name, std::vector<std::uint64_t>* shapeOut) const {
  const std::vector<std::uint64_t> dims = shape(name);
  Handle dataset(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
  Handle storedType(H5Dget_type(dataset), H5Tclose);
  if (H5Tequal(storedType, nativeType<T>()) <= 0)
    throw Error(fmt::format("{}: dataset '{}' is stored with another element type", path_.string(), name));
  std::vector<T> data(product(dims));
  if (!data.empty() && H5Dread(dataset, nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw Error(fmt::format("{}: cannot read dataset '{}'", path_.string(), name));
  if (shapeOut) *shapeOut = dims;
  return data;
}

void TableFile::writeVirtualRows(const std::string& name, std::uint64_t rows, const TableFile& like,
                                 const std::vector<VirtualRows>& sources) {
  Handle model(H5Dopen2(like.file_, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!model.valid()) throw Error(fmt::format("{}: no dataset '{}'", like.path_.string(), name));
  Handle type(H5Dget_type(model), H5Tclose);
  std::vector<std::uint64_t> rowShape = like.shape(name);
  if (rowShape.empty()) throw Error(fmt::format("{}: dataset '{}' has no rows", like.path_.string(), name));
  createGroup(parentOf(name));
  std::vector<hsize_t> dims(rowShape.begin(), rowShape.end());
  dims[0] = rows;
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle datasetList = untimedCreationList(H5P_DATASET_CREATE);
  bool mapped = false;
  for (const VirtualRows& source : sources) {
    if (source.rows == 0) continue;
    if (source.row + source.rows > rows || source.sourceRow + source.rows > source.sourceRows)
      throw Error(fmt::format("{}: virtual dataset '{}': rows {}+{} of {} ({}) do not fit", path_.string(), name,
                              source.sourceRow, source.rows, source.file, source.dataset));
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = source.row;
    count[0] = source.rows;
    Handle target(H5Scopy(space), H5Sclose);
    H5Sselect_hyperslab(target, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    std::vector<hsize_t> sourceDims = dims;
    sourceDims[0] = source.sourceRows;
    Handle sourceSpace(H5Screate_simple(static_cast<int>(dims.size()), sourceDims.data(), nullptr), H5Sclose);
    start[0] = source.sourceRow;
    H5Sselect_hyperslab(sourceSpace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    if (H5Pset_virtual(datasetList, target, source.file.c_str(), source.dataset.c_str(), sourceSpace) < 0)
      throw Error(fmt::format("{}: virtual dataset '{}': cannot map rows of {} ({})", path_.string(), name, source.file,
                              source.dataset));
    mapped = true;
  }
  Handle dataset(
      H5Dcreate2(file_, name.c_str(), type, space, H5P_DEFAULT, mapped ? hid_t(datasetList) : H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!dataset.valid()) throw Error(describeWriteFailure(path_, 0, fmt::format("dataset '{}' (creating it)", name)));
}

void TableFile::copyFrom(const TableFile& source, const std::string& name) {
  createGroup(parentOf(name));
  if (H5Ocopy(source.file_, name.c_str(), file_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
    throw Error(describeWriteFailure(path_, 0, fmt::format("'{}' (copying it from {})", name, source.path_.string())));
}

std::vector<std::string> TableFile::datasetNames() const {
  std::vector<std::string> names;
  const auto visit = [](hid_t group, const char* name, const H5L_info_t*, void* data) -> herr_t {
    Handle object(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
    if (object.valid() && H5Iget_type(object) == H5I_DATASET)
      static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
  };
  if (H5Lvisit(file_, H5_INDEX_NAME, H5_ITER_INC, visit, &names) < 0)
    throw Error(fmt::format("{}: cannot list its datasets", path_.string()));
  return names;
}

std::vector<std::string> TableFile::missingVirtualSources() const {
  std::set<std::string> sources;
  for (const std::string& name : datasetNames()) {
    Handle dataset(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
    Handle list(H5Dget_create_plist(dataset), H5Pclose);
    if (!list.valid() || H5Pget_layout(list) != H5D_VIRTUAL) continue;
    std::size_t count = 0;
    H5Pget_virtual_count(list, &count);
    for (std::size_t m = 0; m < count; ++m) {
      const ssize_t length = H5Pget_virtual_filename(list, m, nullptr, 0);
      if (length <= 0) continue;
      std::string source(std::size_t(length) + 1, '\0');
      H5Pget_virtual_filename(list, m, source.data(), source.size());
      source.resize(std::size_t(length));
      sources.insert(source);
    }
  }
  std::vector<std::string> missing;
  for (const std::string& source : sources) {
    const std::filesystem::path named(source);
    if (source != "." && !std::filesystem::exists(named.is_absolute() ? named : path_.parent_path() / named))
      missing.push_back(source);
  }
  return missing;
}

void TableFile::writeStrings(const std::string& name, const std::vector<std::string>& values) {
  createGroup(parentOf(name));
  std::vector<const char*> pointers;
  for (const auto& v : values) pointers.push_back(v.c_str());
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  const hsize_t count = values.size();
  Handle space(H5Screate_simple(1, &count, nullptr), H5Sclose);
  Handle datasetList = untimedCreationList(H5P_DATASET_CREATE);
  Handle dataset(H5Dcreate2(file_, name.c_str(), type, space, H5P_DEFAULT, datasetList, H5P_DEFAULT), H5Dclose);
  if (!dataset.valid() || (count && H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()) < 0))
    throw Error(describeWriteFailure(path_, 0, fmt::format("string list '{}'", name)));
}

std::vector<std::string> TableFile::readStrings(const std::string& name) const {
  const std::vector<std::uint64_t> dims = shape(name);
  Handle dataset(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  std::vector<char*> pointers(dims.empty() ? 0 : dims[0]);
  if (!pointers.empty() && H5Dread(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()) < 0)
    throw Error(fmt::format("{}: '{}' is not a string list", path_.string(), name));
  std::vector<std::string> values(pointers.begin(), pointers.end());
  Handle space(H5Dget_space(dataset), H5Sclose);
  if (!pointers.empty()) H5Dvlen_reclaim(type, space, H5P_DEFAULT, pointers.data());
  return values;
}

template <typename T>
void TableFile::createAppendable(const std::string& name, const std::vector<std::uint64_t>& rowShape,
                                 std::uint64_t chunkRows) {
  createGroup(parentOf(name));
  std::vector<hsize_t> dims{0}, maxDims{H5S_UNLIMITED}, chunk{std::max<hsize_t>(chunkRows, 1)};
  for (auto d : rowShape) {
    dims.push_back(d);
    maxDims.push_back(d);
    chunk.push_back(d);
  }
  // A row of its own chunk (a frame) is cut along its first axis into chunks of about
  // kFrameChunkBytes, which append compresses side by side.
  if (chunk[0] == 1 && chunk.size() > 1) {
    const hsize_t rest = product(std::vector<std::uint64_t>(rowShape.begin() + 1, rowShape.end()));
    chunk[1] =
        std::max<hsize_t>(1, std::min<hsize_t>(rowShape[0], kFrameChunkBytes / sizeof(T) / std::max<hsize_t>(rest, 1)));
    rowLayouts_[name] = {sizeof(T), std::size_t(product(rowShape)), std::size_t(chunk[1] * rest)};
  }
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxDims.data()), H5Sclose);
  Handle datasetList = untimedCreationList(H5P_DATASET_CREATE);
  H5Pset_chunk(datasetList, static_cast<int>(chunk.size()), chunk.data());
  H5Pset_shuffle(datasetList);
  H5Pset_deflate(datasetList, 4);
  Handle dataset(H5Dcreate2(file_, name.c_str(), nativeType<T>(), space, H5P_DEFAULT, datasetList, H5P_DEFAULT),
                 H5Dclose);
  if (!dataset.valid()) throw Error(describeWriteFailure(path_, 0, fmt::format("dataset '{}' (creating it)", name)));
}

template <typename T>
void TableFile::append(const std::string& name, const T* data, std::uint64_t rows) {
  if (rows == 1 && rowLayouts_.count(name)) {  // a frame: its chunks along the first axis of a row
    appendCompressed(compressRow(name, data));
    return;
  }
  std::vector<std::uint64_t> dims = shape(name);
  Handle dataset(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
  std::vector<hsize_t> newDims(dims.begin(), dims.end()), start(dims.size(), 0), count(newDims);
  start[0] = dims[0];
  count[0] = rows;
  newDims[0] += rows;
  if (H5Dset_extent(dataset, newDims.data()) < 0)
    throw Error(describeWriteFailure(path_, 0, fmt::format("dataset '{}' (extending it)", name)));
  Handle fileSpace(H5Dget_space(dataset), H5Sclose);
  H5Sselect_hyperslab(fileSpace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  Handle memorySpace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
  if (H5Dwrite(dataset, nativeType<T>(), memorySpace, fileSpace, H5P_DEFAULT, data) < 0)
    throw Error(describeWriteFailure(path_, 0, fmt::format("dataset '{}' (appending)", name)));
}

template <typename T>
TableFile::CompressedRow TableFile::compressRow(const std::string& name, const T* data) const {
  const auto layout = rowLayouts_.find(name);
  if (layout == rowLayouts_.end() || layout->second.elementSize != sizeof(T))
    throw Error(fmt::format("{}: dataset '{}' is not an appendable dataset of one row per chunk of {}-byte values",
                            path_.string(), name, sizeof(T)));
  return {name, deflateSlices(data, sizeof(T), layout->second.rowValues, layout->second.chunkValues)};
}

void TableFile::appendCompressed(const CompressedRow& row) {
  std::vector<std::uint64_t> dims = shape(row.name);
  Handle dataset(H5Dopen2(file_, row.name.c_str(), H5P_DEFAULT), H5Dclose);
  std::vector<hsize_t> newDims(dims.begin(), dims.end());
  newDims[0] += 1;
  if (H5Dset_extent(dataset, newDims.data()) < 0)
    throw Error(describeWriteFailure(path_, 0, fmt::format("dataset '{}' (extending it)", row.name)));
  Handle creation(H5Dget_create_plist(dataset), H5Pclose);
  std::vector<hsize_t> chunk(dims.size());
  H5Pget_chunk(creation, int(chunk.size()), chunk.data());
  writeDeflatedChunks(
      dataset, row.chunks,
      [&](std::size_t k) {
        std::vector<hsize_t> offset(dims.size(), 0);
        offset[0] = dims[0];
        offset[1] = hsize_t(k) * chunk[1];
        return offset;
      },
      path_, row.name);
}

namespace {
void writeAttribute(hid_t file, const std::filesystem::path& path, const std::string& object, const std::string& name,
                    hid_t type, hid_t space, const void* data) {
  if (H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) > 0)
    H5Adelete_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT);
  Handle attribute(
      H5Acreate_by_name(file, object.c_str(), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose);
  if (!attribute.valid() || H5Awrite(attribute, type, data) < 0)
    throw Error(describeWriteFailure(path, 0, fmt::format("attribute '{}' of '{}'", name, object)));
}

Handle openAttribute(hid_t file, const std::filesystem::path& path, const std::string& object,
                     const std::string& name) {
  Handle attribute(H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) throw Error(fmt::format("{}: '{}' has no attribute '{}'", path.string(), object, name));
  return attribute;
}

template <typename T>
std::vector<T> readNumericAttribute(hid_t file, const std::filesystem::path& path, const std::string& object,
                                    const std::string& name) {
  Handle attribute = openAttribute(file, path, object, name);
  Handle space(H5Aget_space(attribute), H5Sclose);
  std::vector<T> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  if (H5Aread(attribute, nativeType<T>(), values.data()) < 0)
    throw Error(fmt::format("{}: attribute '{}' of '{}' is not numeric", path.string(), name, object));
  return values;
}
}  // namespace

void TableFile::setAttribute(const std::string& object, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, std::max<std::size_t>(value.size(), 1));
  H5Tset_cset(type, H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  writeAttribute(file_, path_, object, name, type, space, padded.data());
}

void TableFile::setAttribute(const std::string& object, const std::string& name, const std::vector<double>& value) {
  const hsize_t count = value.size();
  Handle space(H5Screate_simple(1, &count, nullptr), H5Sclose);
  writeAttribute(file_, path_, object, name, H5T_NATIVE_DOUBLE, space, value.data());
}

void TableFile::setAttribute(const std::string& object, const std::string& name,
                             const std::vector<std::int64_t>& value) {
  const hsize_t count = value.size();
  Handle space(H5Screate_simple(1, &count, nullptr), H5Sclose);
  writeAttribute(file_, path_, object, name, H5T_NATIVE_INT64, space, value.data());
}

void TableFile::setAttribute(const std::string& object, const std::string& name, double value) {
  setAttribute(object, name, std::vector<double>{value});
}
void TableFile::setAttribute(const std::string& object, const std::string& name, std::int64_t value) {
  setAttribute(object, name, std::vector<std::int64_t>{value});
}

bool TableFile::hasAttribute(const std::string& object, const std::string& name) const {
  return exists(object) && H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::string TableFile::stringAttribute(const std::string& object, const std::string& name) const {
  Handle attribute = openAttribute(file_, path_, object, name);
  Handle type(H5Aget_type(attribute), H5Tclose);
  if (H5Tget_class(type) != H5T_STRING)
    throw Error(fmt::format("{}: attribute '{}' of '{}' is not a string", path_.string(), name, object));
  std::string value(H5Tget_size(type), '\0');
  H5Aread(attribute, type, value.data());
  value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
  return value;
}

std::vector<double> TableFile::doubleAttribute(const std::string& object, const std::string& name) const {
  return readNumericAttribute<double>(file_, path_, object, name);
}
std::vector<std::int64_t> TableFile::intAttribute(const std::string& object, const std::string& name) const {
  return readNumericAttribute<std::int64_t>(file_, path_, object, name);
}

#define HEXFLESH_TABLE_TYPE(T)                                                                                        \
  template void TableFile::write<T>(const std::string&, const T*, std::size_t, const std::vector<std::uint64_t>&,     \
                                    bool);                                                                            \
  template std::vector<T> TableFile::read<T>(const std::string&, std::vector<std::uint64_t>*) const;                  \
  template void TableFile::readInto<T>(const std::string&, T*, std::size_t) const;                                    \
  template void TableFile::createAppendable<T>(const std::string&, const std::vector<std::uint64_t>&, std::uint64_t); \
  template void TableFile::append<T>(const std::string&, const T*, std::uint64_t);                                    \
  template TableFile::CompressedRow TableFile::compressRow<T>(const std::string&, const T*) const;
HEXFLESH_TABLE_TYPE(float)
HEXFLESH_TABLE_TYPE(double)
HEXFLESH_TABLE_TYPE(std::int8_t)
HEXFLESH_TABLE_TYPE(std::uint8_t)
HEXFLESH_TABLE_TYPE(std::int32_t)
HEXFLESH_TABLE_TYPE(std::uint32_t)
HEXFLESH_TABLE_TYPE(std::int64_t)
HEXFLESH_TABLE_TYPE(std::uint64_t)
#undef HEXFLESH_TABLE_TYPE

}  // namespace hexflesh
