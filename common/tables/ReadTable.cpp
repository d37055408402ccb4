#include "hexflesh/tables/ReadTable.h"

#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/util/StageManifest.h"

namespace hexflesh {

void writeTableFormat(TableFile& file, const TableFormat& format) {
  file.setAttribute("/", "format", std::string(format.name));
  file.setAttribute("/", "format_version", format.version);
}

void requireTableFormat(const TableFile& file, const TableFormat& format) {
  if (!file.hasAttribute("/", "format") || file.stringAttribute("/", "format") != format.name)
    throw Error(fmt::format("{}: not the {} that hexflesh-{} writes (root attribute 'format' is not '{}')",
                            file.path().string(), format.file, format.stage, format.name));
  if (!file.hasAttribute("/", "format_version") || file.intAttribute("/", "format_version").at(0) != format.version)
    throw Error(fmt::format(
        "{}: format version {} is not {}: another version of hexflesh wrote it; run hexflesh-{} "
        "again (--force)",
        file.path().string(),
        file.hasAttribute("/", "format_version") ? std::to_string(file.intAttribute("/", "format_version").at(0))
                                                 : std::string("(none)"),
        format.version, format.stage));
}

TableFile openCurrentTable(const std::filesystem::path& folder, const TableFormat& format, const std::string& key) {
  const std::filesystem::path path = folder / format.file;
  if (!std::filesystem::exists(path))
    throw Error(fmt::format("{}: missing; run hexflesh-{} with the same --model and --work first", path.string(),
                            format.stage));
  requireRecordedOutput(path, format.stage);
  TableFile file(path, TableFile::Mode::Read);
  requireTableFormat(file, format);
  const Provenance provenance = readProvenance(file);
  // A chunk's table holds its chunk's key, which only a reader of that chunk (assemble --chunk) asks for.
  if (!provenance.chunk.empty() && provenance.inputHash != key)
    throw Error(
        fmt::format("{}: made for chunk {} only; whole-model stages read whole-model tables (merge the "
                    "chunks first)",
                    path.string(), provenance.chunk));
  if (provenance.inputHash != key)
    throw Error(
        fmt::format("{}: made from other inputs than this model description (its input hash differs); run "
                    "hexflesh-{} again",
                    path.string(), format.stage));
  return file;
}

void requireSameFrame(const TableFile& file, const GridFrame& frame) {
  const GridFrame own = readGridFrame(file, "grid");
  if (own.origin != frame.origin || own.voxelSize != frame.voxelSize || own.voxels != frame.voxels ||
      own.samplesPerAxis != frame.samplesPerAxis)
    throw Error(fmt::format("{}: its grid frame differs from elements.h5's", file.path().string()));
}

std::vector<std::array<std::int32_t, 3>> readIndexRows(const TableFile& file, const std::string& name) {
  const std::vector<std::uint64_t> shape = file.shape(name);
  if (shape.size() != 2 || shape[1] != 3)
    throw Error(fmt::format("{}: '{}' should be rows x 3", file.path().string(), name));
  return readRows<std::int32_t, 3>(file, name, shape[0]);
}

void requireSameIndices(const TableFile& file, const std::string& name,
                        const std::vector<std::array<std::int32_t, 3>>& actual,
                        const std::vector<std::array<std::int32_t, 3>>& expected, const char* what) {
  if (actual.size() != expected.size())
    throw Error(fmt::format("{}: '{}' has {} rows but elements.h5 has {} {}s; the tables are of different runs",
                            file.path().string(), name, actual.size(), expected.size(), what));
  for (std::size_t r = 0; r < actual.size(); ++r)
    if (actual[r] != expected[r])
      throw Error(
          fmt::format("{}: '{}' row {} is ({}, {}, {}) but elements.h5 has {} ({}, {}, {}) there; the tables "
                      "are of different runs",
                      file.path().string(), name, r, actual[r][0], actual[r][1], actual[r][2], what, expected[r][0],
                      expected[r][1], expected[r][2]));
}

}  // namespace hexflesh
