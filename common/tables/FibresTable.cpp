#include "hexflesh/tables/FibresTable.h"

#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/TableFile.h"

namespace hexflesh {

void writeMuscleFibres(const std::filesystem::path& path, const VoxelModel& model,
                       const std::vector<FibreMuscle>& muscles, const std::vector<MuscleFibres>& fibres,
                       const Provenance& provenance) {
  TableFile file(path, TableFile::Mode::Create);
  file.setAttribute("/", "format", std::string("hexflesh-fibres"));
  file.setAttribute("/", "format_version", std::int64_t{1});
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

}  // namespace hexflesh
