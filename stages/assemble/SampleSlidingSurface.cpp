#include "hexflesh/assemble/SampleSlidingSurface.h"

#include <fmt/core.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/StageManifest.h"
#include "hexflesh/vdb/VoxelGridFile.h"

namespace hexflesh {

solver::SlidingSurfaceGrid sampleSlidingSurface(const std::filesystem::path& path, const std::string& boundaryKey,
                                                const std::string& name,
                                                const std::vector<std::array<double, 3>>& points, double spacing,
                                                double margin) {
  if (points.empty() || !(spacing > 0) || !(margin >= 0))
    throw Error(fmt::format("{}: nothing to sample (no sliding nodes, or a bad spacing or margin)", path.string()));
  if (!std::filesystem::exists(path))
    throw Error(
        fmt::format("{}: missing; run hexflesh-boundary with the same --model and --work first", path.string()));
  requireRecordedOutput(path, "boundary");
  initialiseOpenVdb();
  openvdb::FloatGrid::Ptr grid;
  try {
    openvdb::io::File file(path.string());
    file.open();
    if (!file.hasGrid("distance"))
      throw Error(fmt::format("{}: has no grid 'distance' (the boundary stage's level set)", path.string()));
    grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("distance"));
    file.close();
  } catch (const openvdb::Exception& error) {
    throw Error(fmt::format("{}: cannot read: {}", path.string(), error.what()));
  }
  if (!grid) throw Error(fmt::format("{}: grid 'distance' is not a float grid", path.string()));
  const auto hash = grid->getMetadata<openvdb::StringMetadata>("input_hash");
  if (!hash || hash->value() != boundaryKey)
    throw Error(
        fmt::format("{}: made from other inputs than this model description (its input hash differs); run "
                    "hexflesh-boundary again",
                    path.string()));

  std::array<double, 3> lo = points.front(), hi = points.front();
  for (const auto& p : points)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  solver::SlidingSurfaceGrid out;
  out.name = name;
  for (int a = 0; a < 3; ++a) {
    out.origin[a] = lo[a] - margin;
    out.spacing[a] = spacing;
    out.counts[a] = std::max(2, int(std::ceil((hi[a] + margin - out.origin[a]) / spacing - 1e-9)) + 1);
  }
  const std::size_t ny = std::size_t(out.counts[1]), nz = std::size_t(out.counts[2]);
  out.values.resize(std::size_t(out.counts[0]) * ny * nz);
  tbb::parallel_for(std::int32_t{0}, out.counts[0], [&](std::int32_t i) {
    const openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler> sampler(
        grid->getConstAccessor(), grid->transform());
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t k = 0; k < nz; ++k)
        out.values[(std::size_t(i) * ny + j) * nz + k] = sampler.wsSample(openvdb::Vec3d(
            out.origin[0] + i * spacing, out.origin[1] + double(j) * spacing, out.origin[2] + double(k) * spacing));
  });
  return out;
}

}  // namespace hexflesh
