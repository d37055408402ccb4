#include "hexflesh/tables/BindingTable.h"

#include <fmt/core.h>

#include <limits>

#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/StageManifest.h"

namespace hexflesh {
namespace {

static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "positions are contiguous rows");

/// Reads a #rows × K table into rows of K (std::array or Eigen::Vector3d); `rows` 0 takes any count.
template <typename Row, typename T, int K = 3>
std::vector<Row> readRows(const TableFile& file, const std::string& name, std::size_t rows) {
  std::vector<std::uint64_t> shape;
  const std::vector<T> flat = file.read<T>(name, &shape);
  if (shape.size() != 2 || shape[1] != K || (rows && shape[0] != rows))
    throw Error(
        fmt::format("{}: '{}' should be {} x {}", file.path().string(), name, rows ? std::to_string(rows) : "V", K));
  std::vector<Row> out(shape[0]);
  for (std::size_t r = 0; r < out.size(); ++r)
    for (int c = 0; c < K; ++c) out[r][c] = flat[std::size_t(K) * r + std::size_t(c)];
  return out;
}

}  // namespace

void writeBinding(const std::filesystem::path& path, const Binding& binding, const Provenance& provenance) {
  TableFile file(path, TableFile::Mode::Create);
  writeTableFormat(file, kBindingFormat);
  writeProvenance(file, provenance);
  writeGridFrame(file, "grid", binding.frame);
  std::vector<std::string> names;
  for (const auto& surface : binding.surfaces) names.push_back(surface.mesh.name);
  file.createGroup("surfaces");
  file.writeStrings("surfaces/names", names);
  for (std::size_t b = 0; b < binding.surfaces.size(); ++b) {
    const BoundSurface& surface = binding.surfaces[b];
    const std::string group = "surfaces/" + std::to_string(b);
    const std::uint64_t v = surface.mesh.vertices.size(), t = surface.mesh.triangles.size();
    file.createGroup(group);
    file.write(group + "/positions", v ? surface.mesh.vertices.front().data() : nullptr, 3 * v, {v, 3});
    file.write(group + "/triangles", t ? surface.mesh.triangles.front().data() : nullptr, 3 * t, {t, 3});
    file.write(group + "/element", surface.element, {v});
    file.write(group + "/weights", v ? surface.weights.front().data() : nullptr, 3 * v, {v, 3});
    if (!surface.blend.empty()) {
      file.write(group + "/blend_elements", v ? surface.blend.elements.front().data() : nullptr, 8 * v, {v, 8});
      file.write(group + "/blend_weights", v ? surface.blend.weights.front().data() : nullptr, 8 * v, {v, 8});
    }
  }
  file.close();
}

Binding readBinding(const std::filesystem::path& path, Provenance* provenance) {
  const TableFile file(path, TableFile::Mode::Read);
  requireTableFormat(file, kBindingFormat);
  if (provenance) *provenance = readProvenance(file);
  Binding binding;
  binding.frame = readGridFrame(file, "grid");
  const std::vector<std::string> names = file.readStrings("surfaces/names");
  for (std::size_t b = 0; b < names.size(); ++b) {
    const std::string group = "surfaces/" + std::to_string(b);
    BoundSurface surface;
    surface.mesh.name = names[b];
    surface.mesh.file = path;
    surface.mesh.vertices = readRows<Eigen::Vector3d, double>(file, group + "/positions", 0);
    const std::size_t v = surface.mesh.vertices.size();
    surface.mesh.triangles = readRows<std::array<std::int32_t, 3>, std::int32_t>(file, group + "/triangles", 0);
    surface.element = file.read<std::int32_t>(group + "/element");
    surface.weights = readRows<std::array<double, 3>, double>(file, group + "/weights", v);
    if (surface.element.size() != v)
      throw Error(fmt::format("{}: '{}/element' has {} values for {} vertices", path.string(), group,
                              surface.element.size(), v));
    for (const auto& triangle : surface.mesh.triangles)
      for (const std::int32_t id : triangle)
        if (id < 0 || std::size_t(id) >= v)
          throw Error(fmt::format("{}: '{}/triangles' names vertex {} of {}", path.string(), group, id, v));
    for (const std::int32_t e : surface.element)
      if (e < 0) throw Error(fmt::format("{}: '{}/element' holds the negative element id {}", path.string(), group, e));
    if (file.exists(group + "/blend_elements") || file.exists(group + "/blend_weights")) {
      surface.blend.elements =
          readRows<std::array<std::int32_t, 8>, std::int32_t, 8>(file, group + "/blend_elements", v);
      surface.blend.weights = readRows<std::array<double, 8>, double, 8>(file, group + "/blend_weights", v);
      if (v == 0) surface.blend = {};
      const std::string problem =
          elementBlendProblem(surface.blend, v, std::size_t(std::numeric_limits<std::int32_t>::max()));
      if (!problem.empty()) throw Error(fmt::format("{}: '{}': {}", path.string(), group, problem));
    }
    binding.surfaces.push_back(std::move(surface));
  }
  return binding;
}

Binding readCurrentBinding(const std::filesystem::path& folder, const std::string& bindKey) {
  const std::filesystem::path file = folder / "binding.h5";
  if (!std::filesystem::exists(file))
    throw Error(fmt::format("{}: missing; run hexflesh-bind with the same --model and --work first", file.string()));
  requireRecordedOutput(file, "bind");
  Provenance provenance;
  Binding binding = readBinding(file, &provenance);
  if (provenance.inputHash != bindKey)
    throw Error(
        fmt::format("{}: made from other inputs than this model description (its input hash differs); run "
                    "hexflesh-bind again",
                    file.string()));
  return binding;
}

}  // namespace hexflesh
