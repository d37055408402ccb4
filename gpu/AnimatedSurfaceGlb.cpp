#include "hexflesh/solver/AnimatedSurfaceGlb.h"

#include <fmt/core.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh::solver {
namespace {

constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;  // bufferView targets (glTF 2.0, 3.6.2)

/// Builds the one binary buffer and the accessors into it.
class GlbBuilder {
 public:
  explicit GlbBuilder(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  /// An accessor over `values` (`components` floats per element, glTF type `type`), in a bufferView
  /// of its own; with `bounds`, its per-component min and max (which POSITION and animation inputs need).
  int addFloats(const std::vector<float>& values, int components, int type, int target, bool bounds) {
    const int view = addView(values.data(), values.size() * sizeof(float), target);
    tinygltf::Accessor accessor;
    accessor.bufferView = view;
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    accessor.count = values.size() / std::size_t(components);
    accessor.type = type;
    if (bounds) {
      accessor.minValues.assign(std::size_t(components), INFINITY);
      accessor.maxValues.assign(std::size_t(components), -INFINITY);
      for (std::size_t i = 0; i < values.size(); ++i) {
        const std::size_t c = i % std::size_t(components);
        accessor.minValues[c] = std::min<double>(accessor.minValues[c], values[i]);
        accessor.maxValues[c] = std::max<double>(accessor.maxValues[c], values[i]);
      }
    }
    model_.accessors.push_back(accessor);
    return int(model_.accessors.size()) - 1;
  }

  int addIndices(const std::vector<std::uint32_t>& indices) {
    const int view = addView(indices.data(), indices.size() * sizeof(std::uint32_t), kElementArrayBuffer);
    tinygltf::Accessor accessor;
    accessor.bufferView = view;
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    accessor.count = indices.size();
    accessor.type = TINYGLTF_TYPE_SCALAR;
    model_.accessors.push_back(accessor);
    return int(model_.accessors.size()) - 1;
  }

 private:
  int addView(const void* data, std::size_t bytes, int target) {
    std::vector<unsigned char>& buffer = model_.buffers[0].data;
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.size();  // every element is 4 bytes, so every view stays 4-byte aligned
    view.byteLength = bytes;
    view.target = target;
    buffer.resize(buffer.size() + bytes);
    std::memcpy(buffer.data() + view.byteOffset, data, bytes);
    model_.bufferViews.push_back(view);
    return int(model_.bufferViews.size()) - 1;
  }

  tinygltf::Model& model_;
};

std::vector<float> restNormals(const AnimatedSurface& surface) {
  std::vector<double> sum(surface.rest.size() * 3, 0.0);
  for (const auto& t : surface.triangles) {
    const auto& a = surface.rest[t[0]];
    const auto& b = surface.rest[t[1]];
    const auto& c = surface.rest[t[2]];
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    // The cross product's length is twice the area: the sum weights each face by its area.
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    for (int corner = 0; corner < 3; ++corner)
      for (int axis = 0; axis < 3; ++axis) sum[std::size_t(t[corner]) * 3 + axis] += n[axis];
  }
  std::vector<float> normals(sum.size());
  for (std::size_t v = 0; v < surface.rest.size(); ++v) {
    const double length =
        std::sqrt(sum[3 * v] * sum[3 * v] + sum[3 * v + 1] * sum[3 * v + 1] + sum[3 * v + 2] * sum[3 * v + 2]);
    // A vertex in no triangle (or only in degenerate ones) gets an arbitrary unit normal: glTF
    // requires unit normals.
    for (int axis = 0; axis < 3; ++axis)
      normals[3 * v + axis] = length > 0 ? float(sum[3 * v + axis] / length) : (axis == 2 ? 1.0f : 0.0f);
  }
  return normals;
}

void requireConsistent(const std::filesystem::path& path, const AnimatedSurface& surface) {
  const std::size_t n = surface.rest.size();
  if (n == 0 || surface.triangles.empty())
    throw Error(fmt::format("{}: surface {} has no vertices or no triangles", path.string(), surface.name));
  for (const auto& t : surface.triangles)
    for (std::int32_t v : t)
      if (v < 0 || std::size_t(v) >= n)
        throw Error(fmt::format("{}: surface {}: a triangle names vertex {} of {}", path.string(), surface.name, v, n));
  if (surface.frames.empty() || surface.frames.size() != surface.frameTimes.size())
    throw Error(fmt::format("{}: surface {}: {} frames and {} frame times", path.string(), surface.name,
                            surface.frames.size(), surface.frameTimes.size()));
  for (std::size_t f = 0; f < surface.frames.size(); ++f) {
    if (surface.frames[f].size() != n)
      throw Error(fmt::format("{}: surface {}: frame {} has {} vertices, the rest mesh {}", path.string(), surface.name,
                              f, surface.frames[f].size(), n));
    if (f > 0 && !(surface.frameTimes[f] > surface.frameTimes[f - 1]))
      throw Error(
          fmt::format("{}: surface {}: frame times are not increasing at frame {}", path.string(), surface.name, f));
  }
  if (!(surface.secondsPerMs > 0) || !std::isfinite(surface.secondsPerMs))
    throw Error(fmt::format("{}: surface {}: {} seconds of animation per ms is not a positive number", path.string(),
                            surface.name, surface.secondsPerMs));
  if (!surface.colours.empty() && surface.colours.size() != n)
    throw Error(fmt::format("{}: surface {}: {} colours for {} vertices", path.string(), surface.name,
                            surface.colours.size(), n));
}

std::vector<float> flatten(const std::vector<std::array<float, 3>>& points) {
  std::vector<float> values;
  values.reserve(points.size() * 3);
  for (const auto& p : points) values.insert(values.end(), p.begin(), p.end());
  return values;
}

}  // namespace

void writeAnimatedSurfaceGlb(const std::filesystem::path& path, const AnimatedSurface& surface) {
  requireConsistent(path, surface);
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "hexflesh-simulate";
  GlbBuilder builder(model);

  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] =
      builder.addFloats(flatten(surface.rest), 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, /*bounds=*/true);
  primitive.attributes["NORMAL"] = builder.addFloats(restNormals(surface), 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, false);
  if (!surface.colours.empty())
    primitive.attributes["COLOR_0"] =
        builder.addFloats(flatten(surface.colours), 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, false);
  std::vector<std::uint32_t> indices;
  indices.reserve(surface.triangles.size() * 3);
  for (const auto& t : surface.triangles)
    for (std::int32_t v : t) indices.push_back(std::uint32_t(v));
  primitive.indices = builder.addIndices(indices);

  const std::size_t frames = surface.frames.size();
  std::vector<tinygltf::Value> targetNames, timesMs;
  for (std::size_t f = 0; f < frames; ++f) {
    std::vector<float> delta;
    delta.reserve(surface.rest.size() * 3);
    for (std::size_t v = 0; v < surface.rest.size(); ++v)
      for (int axis = 0; axis < 3; ++axis) delta.push_back(surface.frames[f][v][axis] - surface.rest[v][axis]);
    primitive.targets.push_back(
        {{"POSITION", builder.addFloats(delta, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, /*bounds=*/true)}});
    targetNames.emplace_back(fmt::format("frame_{:05d}", f));
    timesMs.emplace_back(surface.frameTimes[f]);
  }

  tinygltf::Mesh mesh;
  mesh.name = surface.name;
  mesh.primitives.push_back(primitive);
  mesh.weights.assign(frames, 0.0);
  mesh.weights[0] = 1.0;
  mesh.extras = tinygltf::Value(tinygltf::Value::Object{{"targetNames", tinygltf::Value(targetNames)},
                                                        {"frameTimesMs", tinygltf::Value(timesMs)}});
  model.meshes.push_back(mesh);

  tinygltf::Node node;
  node.name = surface.name;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.name = surface.name;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  // One key per frame: at frame f's time the weight of target f is 1, every other 0.
  std::vector<float> seconds(frames), weights(frames * frames, 0.0f);
  for (std::size_t f = 0; f < frames; ++f) {
    seconds[f] = float(surface.frameTimes[f] * surface.secondsPerMs);
    weights[f * frames + f] = 1.0f;
  }
  tinygltf::AnimationSampler sampler;
  sampler.input = builder.addFloats(seconds, 1, TINYGLTF_TYPE_SCALAR, 0, /*bounds=*/true);
  sampler.output = builder.addFloats(weights, 1, TINYGLTF_TYPE_SCALAR, 0, false);
  sampler.interpolation = "STEP";
  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = 0;
  channel.target_path = "weights";
  tinygltf::Animation animation;
  animation.name = "simulation";
  animation.samplers.push_back(sampler);
  animation.channels.push_back(channel);
  model.animations.push_back(animation);

  std::ofstream out(path, std::ios::binary);
  tinygltf::TinyGLTF writer;
  if (!out || !writer.WriteGltfSceneToStream(&model, out, /*prettyPrint=*/false, /*writeBinary=*/true))
    throw Error(describeWriteFailure(path));
  closeWritten(out, path);
}

}  // namespace hexflesh::solver
