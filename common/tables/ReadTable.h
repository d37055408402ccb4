#pragma once
// What every table home shares: the root attributes that name a table's format, and the checked
// opening and reading that all readers of the stage tables go through, so that a table is refused
// with the same words wherever it is read.
#include <fmt/core.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/grid/GridFrame.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {

/// A stage table's format: its root attributes `format` and `format_version`, and the stage that
/// writes it (named in the messages that tell the user what to run).
struct TableFormat {
  const char* name;      ///< e.g. "hexflesh-elements"
  std::int64_t version;  ///< the one version this program reads and writes
  const char* stage;     ///< e.g. "voxelise" (hexflesh-voxelise)
  const char* file;      ///< the file the stage writes, e.g. "elements.h5"
};

/// Writes `format`'s root attributes.
void writeTableFormat(TableFile& file, const TableFormat& format);

/// Throws Error naming the file unless its root attributes are those of `format`.
void requireTableFormat(const TableFile& file, const TableFormat& format);

/// Opens `folder`/format.file for reading, after checking that it exists, is of `format`, was made
/// for the whole grid (not one chunk) and from the inputs whose stage key is `key` (its provenance's
/// `input_hash`). Errors name the file and tell the user to run hexflesh-<stage> (again).
TableFile openCurrentTable(const std::filesystem::path& folder, const TableFormat& format, const std::string& key);

/// Throws Error naming `file` unless its `/grid` frame is `frame` exactly.
void requireSameFrame(const TableFile& file, const GridFrame& frame);

/// Dataset `name`, which must hold `rows` values in one column.
template <typename T>
std::vector<T> readColumn(const TableFile& file, const std::string& name, std::size_t rows) {
  std::vector<std::uint64_t> shape;
  std::vector<T> values = file.read<T>(name, &shape);
  if (shape.size() != 1 || values.size() != rows)
    throw Error(fmt::format("{}: '{}' should hold {} values", file.path().string(), name, rows));
  return values;
}

/// Dataset `name` as rows of K, which must be `rows` × K.
template <typename T, std::size_t K>
std::vector<std::array<T, K>> readRows(const TableFile& file, const std::string& name, std::size_t rows) {
  const std::vector<std::uint64_t> shape = file.shape(name);
  if (shape.size() != 2 || shape[0] != rows || shape[1] != K)
    throw Error(fmt::format("{}: '{}' should be {} x {}", file.path().string(), name, rows, K));
  static_assert(sizeof(std::array<T, K>) == K * sizeof(T), "rows of K values lie back to back");
  std::vector<std::array<T, K>> out(rows);
  file.readInto(name, out.empty() ? nullptr : out.front().data(), rows * K);
  return out;
}

/// Dataset `name` of grid indices, #rows × 3, as many rows as it has.
std::vector<std::array<std::int32_t, 3>> readIndexRows(const TableFile& file, const std::string& name);

/// Throws Error unless `actual` (the grid indices of a table's rows, from dataset `name` of `file`)
/// lists `expected` row by row: the table's `what`s (elements, nodes) are those of elements.h5.
void requireSameIndices(const TableFile& file, const std::string& name,
                        const std::vector<std::array<std::int32_t, 3>>& actual,
                        const std::vector<std::array<std::int32_t, 3>>& expected, const char* what);

}  // namespace hexflesh
