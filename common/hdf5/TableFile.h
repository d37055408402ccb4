#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace hexflesh {

/// An HDF5 file of tables: n-dimensional datasets of one numeric type, string lists and attributes.
///
/// Files are written so that the same data gives the same bytes: object modification times are not
/// recorded (H5Pset_obj_track_times off), which makes `cmp` and `h5diff` agree on equal tables.
/// Every failure throws Error naming the file and the dataset or attribute.
class TableFile {
 public:
  enum class Mode { Read, Create };
  /// Opens `path` for reading, or creates (truncates) it.
  TableFile(const std::filesystem::path& path, Mode mode);
  ~TableFile();
  TableFile(TableFile&& other) noexcept;
  TableFile& operator=(TableFile&&) = delete;
  TableFile(const TableFile&) = delete;

  const std::filesystem::path& path() const { return path_; }

  /// Creates the group and any missing parents, e.g. "elements" or "muscles/frontalis".
  void createGroup(const std::string& group);
  bool exists(const std::string& object) const;

  /// Writes `data` (row-major) as a dataset of `shape`; shape's product must equal data.size().
  /// `compress` stores it chunked and deflated, for large tables that are read whole.
  template <typename T>
  void write(const std::string& name, const std::vector<T>& data, const std::vector<std::uint64_t>& shape,
             bool compress = false) {
    write(name, data.data(), data.size(), shape, compress);
  }
  /// The same from `count` contiguous values, e.g. the rows of a std::vector<std::array<T, N>>.
  template <typename T>
  void write(const std::string& name, const T* data, std::size_t count, const std::vector<std::uint64_t>& shape,
             bool compress = false);
  /// Reads a whole dataset; the stored type must be T. `shape`, if given, receives its dimensions.
  template <typename T>
  std::vector<T> read(const std::string& name, std::vector<std::uint64_t>* shape = nullptr) const;
  std::vector<std::uint64_t> shape(const std::string& name) const;
  /// Reads a whole dataset of `count` values (the stored type must be T) into `out`, which holds as
  /// many: for readers that keep the values in a buffer of their own shape (rows of K).
  template <typename T>
  void readInto(const std::string& name, T* out, std::size_t count) const;

  void writeStrings(const std::string& name, const std::vector<std::string>& values);
  std::vector<std::string> readStrings(const std::string& name) const;

  /// A dataset that grows along its first axis: `rowShape` is the shape of one row. Rows are stored
  /// in chunks of `chunkRows`, deflated.
  template <typename T>
  void createAppendable(const std::string& name, const std::vector<std::uint64_t>& rowShape, std::uint64_t chunkRows);
  /// Appends `rows` rows (row-major, rows × product(rowShape) values).
  template <typename T>
  void append(const std::string& name, const T* data, std::uint64_t rows);

  /// One row of an appendable dataset of one row per chunk along its first axis (chunkRows 1: a
  /// frame), compressed: made by compressRow, stored by appendCompressed.
  struct CompressedRow {
    std::string name;
    std::vector<std::vector<unsigned char>> chunks;  ///< the row's chunks in order, as the filters store them
  };
  /// Compresses one row of `name` (product(rowShape) values), its chunks side by side. It reads only
  /// the layout createAppendable recorded, not the file, so it may run on one thread while another
  /// appends: a frame is compressed while the one before it is stored. The same bytes as append.
  template <typename T>
  CompressedRow compressRow(const std::string& name, const T* data) const;
  /// Appends a row compressRow made, in the order of the calls.
  void appendCompressed(const CompressedRow& row);

  /// Rows [sourceRow, sourceRow + rows) of dataset `dataset` in the file `file` (a path relative to the
  /// folder of the file that maps them, or absolute), which holds `sourceRows` rows, placed at rows
  /// [row, row + rows) of a virtual dataset.
  struct VirtualRows {
    std::string file, dataset;
    std::uint64_t sourceRows = 0, sourceRow = 0, row = 0, rows = 0;
  };
  /// Creates `name` as an HDF5 virtual dataset of `rows` rows, each typed and shaped like a row of the
  /// dataset `name` of `like`, whose rows the library reads from `sources` when it is read (rows no source
  /// maps read 0). Nothing is copied: writing costs the mapping alone.
  void writeVirtualRows(const std::string& name, std::uint64_t rows, const TableFile& like,
                        const std::vector<VirtualRows>& sources);
  /// Copies the object `name` of `source` (a dataset, or a group with everything in it, attributes
  /// included) to the same name here.
  void copyFrom(const TableFile& source, const std::string& name);
  /// The names of every dataset of the file ("elements/mu"), in HDF5's name order.
  std::vector<std::string> datasetNames() const;
  /// The source files of the file's virtual datasets that do not exist (as they are named, relative
  /// to this file's folder), each once: HDF5 reads the rows of a missing source as zeros.
  std::vector<std::string> missingVirtualSources() const;

  /// Attributes on an object ("/" for the file). Setting an existing attribute replaces it.
  void setAttribute(const std::string& object, const std::string& name, const std::string& value);
  void setAttribute(const std::string& object, const std::string& name, const std::vector<double>& value);
  void setAttribute(const std::string& object, const std::string& name, const std::vector<std::int64_t>& value);
  void setAttribute(const std::string& object, const std::string& name, double value);
  void setAttribute(const std::string& object, const std::string& name, std::int64_t value);
  bool hasAttribute(const std::string& object, const std::string& name) const;
  std::string stringAttribute(const std::string& object, const std::string& name) const;
  std::vector<double> doubleAttribute(const std::string& object, const std::string& name) const;
  std::vector<std::int64_t> intAttribute(const std::string& object, const std::string& name) const;

  /// Flushes and closes; afterwards the object may only be destroyed. Called by the destructor too,
  /// but call it explicitly where a failure to close must be reported.
  void close();

 private:
  /// How createAppendable cut a one-row-per-chunk dataset's rows into chunks.
  struct RowLayout {
    std::size_t elementSize = 0, rowValues = 0, chunkValues = 0;  ///< chunkValues: values per chunk of a row
  };
  std::filesystem::path path_;
  std::int64_t file_ = -1;  // hid_t
  std::map<std::string, RowLayout> rowLayouts_;
};

}  // namespace hexflesh
