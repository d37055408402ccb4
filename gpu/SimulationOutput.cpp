#include "hexflesh/solver/SimulationOutput.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cstring>
#include <fstream>

#include "hexflesh/solver/AnimatedSurfaceGlb.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/PointCacheHeader.h"

namespace hexflesh::solver {
namespace {

void writeBytes(std::FILE* file, const void* data, std::size_t size, const std::filesystem::path& path) {
  if (std::fwrite(data, 1, size, file) != size)
    throw Error(fmt::format("{}: write failed (disk full?)", path.string()));
}

void writePointCacheHeader(std::FILE* file, std::int32_t points, std::int32_t samples,
                           const std::filesystem::path& path) {
  PointCacheHeader header;
  header.points = points;
  header.samples = samples;
  writeBytes(file, &header, sizeof(header), path);
}

/// A diverging cool-to-warm map (Moreland's, at three stops, linear RGB) of `value` over [0, top].
std::array<float, 3> stressColour(float value, float top) {
  static const std::array<float, 3> stops[] = {
      {0.230f, 0.299f, 0.754f}, {0.865f, 0.865f, 0.865f}, {0.706f, 0.016f, 0.150f}};
  const float t = top > 0 ? std::clamp(value / top, 0.0f, 1.0f) * 2.0f : 0.0f;
  const int lower = std::min(int(t), 1);
  const float f = t - float(lower);
  std::array<float, 3> colour;
  for (int c = 0; c < 3; ++c) colour[c] = stops[lower][c] + f * (stops[lower + 1][c] - stops[lower][c]);
  return colour;
}

/// Σ_c N_c(w) (X_c + u_c) over element `e`'s corners: the point of equation-6 weights `w` moved with the
/// element trilinearly (w_i on the first node's side of axis i, 1 − w_i on the other).
std::array<double, 3> deformedElementPoint(const SolverModel& model, std::int32_t e, const std::array<double, 3>& w,
                                           const std::vector<Vec4>& displacement) {
  const auto& nodes = model.elementNodes[e];
  std::array<double, 3> p{0, 0, 0};
  for (int c = 0; c < kCorners; ++c) {
    double N = 1.0;
    for (int axis = 0; axis < 3; ++axis) N *= cornerOffset(c, axis) ? 1.0 - w[axis] : w[axis];
    const auto X = model.nodePosition(nodes[c]);
    const Vec4& u = displacement[nodes[c]];
    p[0] += N * (X[0] + u.x);
    p[1] += N * (X[1] + u.y);
    p[2] += N * (X[2] + u.z);
  }
  return p;
}

/// An OBJ of `surface` at `positions`, under `comment`.
void writeSurfaceObj(const std::filesystem::path& path, const std::string& comment, const BoundSurface& surface,
                     const std::vector<std::array<double, 3>>& positions) {
  std::ofstream obj(path);
  obj << "# " << comment << "\n";
  for (const auto& p : positions) obj << fmt::format("v {:.7g} {:.7g} {:.7g}\n", p[0], p[1], p[2]);
  for (const auto& t : surface.triangles) obj << fmt::format("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
  if (!obj) throw Error(fmt::format("{}: write failed", path.string()));
}

}  // namespace

std::vector<std::array<double, 3>> deformBoundSurface(const SolverModel& model, const BoundSurface& surface,
                                                      const std::vector<Vec4>& displacement) {
  std::vector<std::array<double, 3>> positions(surface.element.size());
  // Each vertex on its own: the same positions for any thread count.
  tbb::parallel_for(std::size_t{0}, surface.element.size(), [&](std::size_t v) {
    const bool blended = !surface.blend.empty() && surface.blend.elements[v][0] >= 0;
    if (!blended) {
      positions[v] = deformedElementPoint(model, surface.element[v], surface.weights[v], displacement);
      return;
    }
    // Each blended element moves the rest position as equation 6 would with the vertex bound to it.
    const std::array<double, 3> rest = boundVertexRestPosition(model, surface, v);
    std::array<double, 3> p{0, 0, 0};
    for (int s = 0; s < 8; ++s) {
      const std::int32_t e = surface.blend.elements[v][s];
      if (e < 0) continue;
      const std::array<double, 3> first = model.nodePosition(model.elementNodes[e][0]);
      std::array<double, 3> w;
      for (int axis = 0; axis < 3; ++axis) w[axis] = 1.0 - (rest[axis] - first[axis]) / model.frame.voxelSize[axis];
      const std::array<double, 3> q = deformedElementPoint(model, e, w, displacement);
      for (int axis = 0; axis < 3; ++axis) p[axis] += surface.blend.weights[v][s] * q[axis];
    }
    positions[v] = p;
  });
  return positions;
}

SimulationOutput::SimulationOutput(const std::filesystem::path& workDirectory, const SolverModel& model,
                                   AtomicOutput& output, const std::map<std::string, std::string>& textMetadata,
                                   const std::map<std::string, double>& numberMetadata, const SurfaceExports& exports)
    : workDirectory_(workDirectory), model_(model), output_(output), exports_(exports) {
  std::filesystem::create_directories(workDirectory);
  tablePath_ = output_.add(workDirectory / "sim.h5");
  table_ = std::make_unique<TableFile>(tablePath_, TableFile::Mode::Create);
  TableFile& table = *table_;
  table.setAttribute("/", "format", std::string("hexflesh-sim"));
  table.setAttribute("/", "formatVersion", std::int64_t{1});
  for (const auto& [name, value] : textMetadata) table.setAttribute("/", name, value);
  for (const auto& [name, value] : numberMetadata) table.setAttribute("/", name, value);

  const std::size_t N = model.nodeCount(), E = model.elementCount();
  std::vector<double> positions;
  positions.reserve(N * 3);
  for (std::size_t n = 0; n < N; ++n) {
    const auto p = model.nodePosition(n);
    positions.insert(positions.end(), p.begin(), p.end());
  }
  table.write("mesh/nodes", positions, {N, 3}, true);
  std::vector<std::int32_t> hexahedra;
  hexahedra.reserve(E * 8);
  for (const auto& element : model.elementNodes) hexahedra.insert(hexahedra.end(), element.begin(), element.end());
  table.write("mesh/hexahedra", hexahedra, {E, 8}, true);
  table.createAppendable<double>("frames/time", {}, 1024);
  table.createAppendable<std::int64_t>("frames/step", {}, 1024);
  table.createAppendable<double>("frames/kineticEnergy", {}, 1024);
  table.createAppendable<double>("frames/strainEnergy", {}, 1024);
  table.createAppendable<double>("frames/hourglassEnergy", {}, 1024);
  table.createAppendable<double>("frames/maxDisplacement", {}, 1024);
  table.createAppendable<float>("frames/displacement", {N, 3}, 1);
  table.createAppendable<float>("frames/vonMises", {E}, 1);

  xdmfPath_ = output_.add(workDirectory / "sim.xdmf");
  const std::vector<Vec4> atRest(N, Vec4{});
  for (const BoundSurface& surface : model.boundSurfaces) {
    SurfaceStream stream;
    const auto surfaces = workDirectory / "surfaces";
    stream.folder = surfaces / surface.name;
    std::filesystem::create_directories(exports_.objFrames ? stream.folder : surfaces);
    const auto cachePath = output_.add(surfaces / (surface.name + ".pc2"));
    stream.pointCache = std::fopen(cachePath.c_str(), "wb");
    if (!stream.pointCache) throw Error(fmt::format("{}: cannot create", cachePath.string()));
    writePointCacheHeader(stream.pointCache, static_cast<std::int32_t>(surface.element.size()), 0, cachePath);
    const auto rest = deformBoundSurface(model, surface, atRest);
    writeSurfaceObj(output_.add(surfaces / (surface.name + ".obj")),
                    fmt::format("hexflesh-simulate: surface {} at rest, the vertices and triangles of {}.pc2",
                                surface.name, surface.name),
                    surface, rest);
    if (exports_.gltf)
      for (const auto& p : rest) stream.rest.push_back({float(p[0]), float(p[1]), float(p[2])});
    surfaces_.push_back(std::move(stream));
  }
}

SimulationOutput::~SimulationOutput() {
  for (auto& stream : surfaces_)
    if (stream.pointCache) std::fclose(stream.pointCache);
}

SimulationOutput::PreparedFrame SimulationOutput::prepareFrame(const Frame& frame) const {
  PreparedFrame prepared;
  prepared.step = frame.step;
  prepared.time = frame.time;
  prepared.kineticEnergy = frame.kineticEnergy;
  prepared.strainEnergy = frame.strainEnergy;
  prepared.hourglassEnergy = frame.hourglassEnergy;
  prepared.maxDisplacement = frame.maxDisplacement;
  if (exports_.gltfStressColours) prepared.vonMisesValues = frame.diagnostics.vonMises;
  prepared.surfacePositions.resize(model_.boundSurfaces.size());
  // Three pieces of work side by side, each parallel inside: no thread waits at the end of one.
  tbb::parallel_invoke(
      [&] {
        std::vector<float> displacement;
        displacement.reserve(frame.displacement.size() * 3);
        for (const Vec4& u : frame.displacement) {
          displacement.push_back(u.x);
          displacement.push_back(u.y);
          displacement.push_back(u.z);
        }
        prepared.displacement = table_->compressRow("frames/displacement", displacement.data());
      },
      [&] { prepared.vonMises = table_->compressRow("frames/vonMises", frame.diagnostics.vonMises.data()); },
      [&] {
        for (std::size_t s = 0; s < model_.boundSurfaces.size(); ++s)
          prepared.surfacePositions[s] = deformBoundSurface(model_, model_.boundSurfaces[s], frame.displacement);
      });
  return prepared;
}

void SimulationOutput::storeFrame(const PreparedFrame& frame) {
  TableFile& table = *table_;
  table.append("frames/time", &frame.time, 1);
  table.append("frames/step", &frame.step, 1);
  table.append("frames/kineticEnergy", &frame.kineticEnergy, 1);
  table.append("frames/strainEnergy", &frame.strainEnergy, 1);
  table.append("frames/hourglassEnergy", &frame.hourglassEnergy, 1);
  table.append("frames/maxDisplacement", &frame.maxDisplacement, 1);
  table.appendCompressed(frame.displacement);
  table.appendCompressed(frame.vonMises);
  if (exports_.gltfStressColours) lastVonMises_ = frame.vonMisesValues;

  for (std::size_t s = 0; s < model_.boundSurfaces.size(); ++s) {
    const BoundSurface& surface = model_.boundSurfaces[s];
    const auto& positions = frame.surfacePositions[s];
    if (exports_.objFrames)
      writeSurfaceObj(output_.add(surfaces_[s].folder / fmt::format("{}_{:05d}.obj", surface.name, frames_)),
                      fmt::format("hexflesh-simulate: surface {}, frame {}, step {}, time {} ms", surface.name, frames_,
                                  frame.step, frame.time),
                      surface, positions);
    std::vector<std::array<float, 3>> samples(positions.size());
    for (std::size_t v = 0; v < positions.size(); ++v)
      for (std::size_t a = 0; a < 3; ++a) samples[v][a] = static_cast<float>(positions[v][a]);
    writeBytes(surfaces_[s].pointCache, samples.data(), samples.size() * sizeof(samples[0]), surfaces_[s].folder);
    if (exports_.gltf) surfaces_[s].frames.push_back(std::move(samples));
  }
  frameTimes_.push_back(frame.time);
  ++frames_;
}

void SimulationOutput::writeGlbFiles() {
  for (std::size_t s = 0; s < surfaces_.size(); ++s) {
    const BoundSurface& bound = model_.boundSurfaces[s];
    AnimatedSurface surface;
    surface.name = bound.name;
    surface.rest = std::move(surfaces_[s].rest);
    surface.frames = std::move(surfaces_[s].frames);
    surface.frameTimes = frameTimes_;
    surface.secondsPerMs = exports_.gltfSecondsPerMs;
    surface.triangles = bound.triangles;
    if (exports_.gltfStressColours) {
      // One scale for the surface: the largest stress of its elements in the last frame.
      float top = 0;
      for (std::int32_t element : bound.element) top = std::max(top, lastVonMises_[element]);
      for (std::int32_t element : bound.element) surface.colours.push_back(stressColour(lastVonMises_[element], top));
    }
    writeAnimatedSurfaceGlb(output_.add(workDirectory_ / "surfaces" / (bound.name + ".glb")), surface);
  }
}

void SimulationOutput::finish() {
  if (finished_) return;
  finished_ = true;
  table_->close();
  for (std::size_t s = 0; s < surfaces_.size(); ++s) {
    std::FILE* file = surfaces_[s].pointCache;
    std::fseek(file, 0, SEEK_SET);
    writePointCacheHeader(file, static_cast<std::int32_t>(model_.boundSurfaces[s].element.size()),
                          static_cast<std::int32_t>(frames_), surfaces_[s].folder);
    if (std::fclose(file) != 0)
      throw Error(fmt::format("{}: closing the point cache failed", surfaces_[s].folder.string()));
    surfaces_[s].pointCache = nullptr;
  }
  if (exports_.gltf && frames_ > 0) writeGlbFiles();

  // sim.xdmf: a temporal collection of one grid per frame, all sharing the mesh, each reading its own
  // hyperslab of frames/displacement and frames/vonMises.
  const std::size_t N = model_.nodeCount(), E = model_.elementCount();
  std::ofstream xdmf(xdmfPath_);
  xdmf << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
       << "  <Grid Name=\"simulation\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::int64_t f = 0; f < frames_; ++f) {
    xdmf << fmt::format("   <Grid Name=\"frame{}\" GridType=\"Uniform\">\n", f)
         << fmt::format("    <Time Value=\"{:.9g}\"/>\n", frameTimes_[f])
         << fmt::format("    <Topology TopologyType=\"Hexahedron\" NumberOfElements=\"{}\">\n", E)
         << fmt::format(
                "     <DataItem Dimensions=\"{} 8\" NumberType=\"Int\" Precision=\"4\" "
                "Format=\"HDF\">sim.h5:/mesh/hexahedra</DataItem>\n",
                E)
         << "    </Topology>\n    <Geometry GeometryType=\"XYZ\">\n"
         << fmt::format(
                "     <DataItem Dimensions=\"{} 3\" NumberType=\"Float\" Precision=\"8\" "
                "Format=\"HDF\">sim.h5:/mesh/nodes</DataItem>\n",
                N)
         << "    </Geometry>\n"
         << "    <Attribute Name=\"displacement\" AttributeType=\"Vector\" Center=\"Node\">\n"
         << fmt::format("     <DataItem ItemType=\"HyperSlab\" Dimensions=\"{} 3\" Type=\"HyperSlab\">\n", N)
         << fmt::format("      <DataItem Dimensions=\"3 3\" Format=\"XML\">{} 0 0 1 1 1 1 {} 3</DataItem>\n", f, N)
         << fmt::format(
                "      <DataItem Dimensions=\"{} {} 3\" NumberType=\"Float\" Precision=\"4\" "
                "Format=\"HDF\">sim.h5:/frames/displacement</DataItem>\n",
                frames_, N)
         << "     </DataItem>\n    </Attribute>\n"
         << "    <Attribute Name=\"vonMises\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
         << fmt::format("     <DataItem ItemType=\"HyperSlab\" Dimensions=\"{}\" Type=\"HyperSlab\">\n", E)
         << fmt::format("      <DataItem Dimensions=\"3 2\" Format=\"XML\">{} 0 1 1 1 {}</DataItem>\n", f, E)
         << fmt::format(
                "      <DataItem Dimensions=\"{} {}\" NumberType=\"Float\" Precision=\"4\" "
                "Format=\"HDF\">sim.h5:/frames/vonMises</DataItem>\n",
                frames_, E)
         << "     </DataItem>\n    </Attribute>\n   </Grid>\n";
  }
  xdmf << "  </Grid>\n </Domain>\n</Xdmf>\n";
  if (!xdmf) throw Error(fmt::format("{}: write failed", xdmfPath_.string()));
}

}  // namespace hexflesh::solver
