#include "hexflesh/tables/FibresTable.h"

#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/TableFile.h"

namespace hexflesh {

void writeMuscleFibres(const std::filesystem::path& path, const VoxelModel& model,
                       const std::vector<FibreMuscle>& muscles, const std::vector<MuscleFibres>& fibres,
                       const Provenance& provenance) {
  TableFile file(path, TableFile::Mode::Create);
  writeTableFormat(file, kFibresFormat);
  writeProvenance(file, provenance);
  writeGridFrame(file, "grid", model.frame);
  std::vector<std::string> names;
  std::vector<std::int32_t> volumes;
  std::vector<double> stresses;
  for (const auto& muscle : muscles) {
    names.push_back(muscle.name);
    volumes.push_back(muscle.volume);
    stresses.push_back(muscle.maxActiveStress);
  }
  file.writeStrings("muscles/names", names);
  file.write("muscles/volume", volumes, {volumes.size()});
  file.write("muscles/max_active_stress", stresses, {stresses.size()});
  for (std::size_t m = 0; m < muscles.size(); ++m) {
    const MuscleFibres& muscle = fibres[m];
    const std::string group = "muscles/" + muscles[m].name;
    const std::uint64_t count = muscle.element.size();
    std::vector<std::int32_t> index;
    std::vector<double> direction;
    std::vector<std::uint8_t> source;
    for (std::size_t k = 0; k < count; ++k) {
      const auto& v = model.voxels.index[std::size_t(model.elements.voxel[std::size_t(muscle.element[k])])];
      index.insert(index.end(), v.begin(), v.end());
      direction.insert(direction.end(), muscle.direction[k].data(), muscle.direction[k].data() + 3);
      source.push_back(static_cast<std::uint8_t>(muscle.source[k]));
    }
    file.write(group + "/element", muscle.element, {count});
    file.write(group + "/element_index", index, {count, 3});
    file.write(group + "/weight", muscle.weight, {count});
    file.write(group + "/direction", direction, {count, 3});
    file.write(group + "/source", source, {count});
    file.write(group + "/samples", muscle.samples, {count});
    file.write(group + "/converged_samples", muscle.converged, {count});
  }
  file.close();
}

FibresTable readFibresTable(const TableFile& file) {
  requireTableFormat(file, kFibresFormat);
  const std::vector<std::string> names = file.readStrings("muscles/names");
  const auto volumes = readColumn<std::int32_t>(file, "muscles/volume", names.size());
  const auto stresses = readColumn<double>(file, "muscles/max_active_stress", names.size());
  FibresTable table;
  for (std::size_t m = 0; m < names.size(); ++m) {
    FibresTable::Muscle muscle;
    muscle.muscle = {names[m], volumes[m], stresses[m]};
    const std::string group = "muscles/" + names[m];
    MuscleFibres& fibres = muscle.fibres;
    fibres.element = file.read<std::int32_t>(group + "/element");
    const std::size_t k = fibres.element.size();
    muscle.elementIndex = readRows<std::int32_t, 3>(file, group + "/element_index", k);
    fibres.weight = readColumn<double>(file, group + "/weight", k);
    for (const auto& d : readRows<double, 3>(file, group + "/direction", k))
      fibres.direction.emplace_back(d[0], d[1], d[2]);
    const auto sources = readColumn<std::uint8_t>(file, group + "/source", k);
    fibres.samples = readColumn<std::int32_t>(file, group + "/samples", k);
    fibres.converged = readColumn<std::int32_t>(file, group + "/converged_samples", k);
    for (std::size_t r = 0; r < k; ++r) {
      if (fibres.element[r] < 0 || (r > 0 && fibres.element[r] <= fibres.element[r - 1]))
        throw Error(fmt::format("{}: '{}/element' row {} is {}: element ids must ascend from 0", file.path().string(),
                                group, r, fibres.element[r]));
      if (sources[r] > static_cast<std::uint8_t>(FibreSource::None))
        throw Error(fmt::format("{}: '{}/source' row {} is {}, not 0, 1 or 2", file.path().string(), group, r,
                                int(sources[r])));
      fibres.source.push_back(static_cast<FibreSource>(sources[r]));
    }
    table.muscles.push_back(std::move(muscle));
  }
  return table;
}

FibresTable readCurrentFibres(const std::filesystem::path& folder, const std::string& fibresKey,
                              const VoxelModel& elements) {
  const TableFile file = openCurrentTable(folder, kFibresFormat, fibresKey);
  requireSameFrame(file, elements.frame);
  FibresTable table = readFibresTable(file);
  const std::size_t count = elements.elements.voxel.size();
  for (const FibresTable::Muscle& muscle : table.muscles) {
    const std::string group = "muscles/" + muscle.muscle.name;
    for (std::size_t r = 0; r < muscle.fibres.element.size(); ++r) {
      const std::int32_t e = muscle.fibres.element[r];
      if (std::size_t(e) >= count)
        throw Error(fmt::format("{}: '{}/element' row {} is {}: element ids must ascend within 0..{}",
                                file.path().string(), group, r, e, count - 1));
      if (muscle.elementIndex[r] != elements.voxels.index[std::size_t(elements.elements.voxel[std::size_t(e)])])
        throw Error(fmt::format("{}: '{}/element_index' row {} is not the grid index of element {} in elements.h5",
                                file.path().string(), group, r, e));
    }
  }
  return table;
}

}  // namespace hexflesh
