// hexflesh-simulate's glTF files (gpu/AnimatedSurfaceGlb.h), read back with tinygltf: the point cache's
// topology, every frame's positions as the rest plus its morph target (float32 rounding only), an
// animation whose key times are the frames' times and which shows one frame at a time, unit normals
// (those of the flat top for the skin block), and stress colours; the Khronos validator, where
// installed, finds no error. Without --gltf no .glb is written.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "Scratch.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/AnimatedSurfaceGlb.h"
#include "hexflesh/solver/Simulation.h"
#include "hexflesh/solver/SyntheticModels.h"
#include "hexflesh/util/Error.h"

namespace hexflesh::solver {
namespace {

namespace fs = std::filesystem;

/// Floats of an accessor that is tightly packed in its bufferView (as the writer lays them out).
std::vector<float> floatsOf(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& accessor = model.accessors.at(std::size_t(index));
  EXPECT_EQ(accessor.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const tinygltf::BufferView& view = model.bufferViews.at(std::size_t(accessor.bufferView));
  const std::size_t count =
      accessor.count * std::size_t(tinygltf::GetNumComponentsInType(std::uint32_t(accessor.type)));
  std::vector<float> values(count);
  std::memcpy(values.data(), model.buffers[0].data.data() + view.byteOffset + accessor.byteOffset, count * 4);
  return values;
}

/// The point cache's frames: frames × points × 3 floats after its 32-byte header.
std::vector<float> pointCacheFrames(const fs::path& path, std::int32_t* points, std::int32_t* frames) {
  std::ifstream in(path, std::ios::binary);
  char header[32];
  in.read(header, 32);
  std::memcpy(points, header + 16, 4);
  std::memcpy(frames, header + 28, 4);
  std::vector<float> values(std::size_t(*points) * std::size_t(*frames) * 3);
  in.read(reinterpret_cast<char*>(values.data()), std::streamsize(values.size() * 4));
  return values;
}

class GltfExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = fs::temp_directory_path() / "hexflesh-tests" / ("GltfExport." + std::to_string(::getpid()));
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    model_ = makeSkinBlockModel({8, 6, 4}, 0.5);
    writeModel(folder_ / "model.h5", model_);
    std::ofstream(folder_ / "scenario.json")
        << R"({"duration": 0.3, "frameInterval": 0.05, "damping": 1, "gravity": [0, 0, -0.05], "activations": {"muscle": [[0, 0], [0.1, 1]]}})";
    SimulateOptions options;
    options.model = folder_ / "model.h5";
    options.work = folder_ / "sim";
    options.scenario = folder_ / "scenario.json";
    options.backend = BackendKind::Cpu;
    options.exports.gltf = true;
    options.exports.gltfStressColours = true;
    options.exports.gltfSecondsPerMs = 0.25;
    runSimulation(options);
  }
  static void TearDownTestSuite() { fs::remove_all(folder_); }
  static fs::path glb() { return folder_ / "sim" / "surfaces" / "skin.glb"; }

  static tinygltf::Model readBack() {
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string error, warning;
    EXPECT_TRUE(loader.LoadBinaryFromFile(&model, &error, &warning, glb().string())) << error;
    EXPECT_EQ(error, "");
    return model;
  }

  inline static fs::path folder_;
  inline static SolverModel model_;
};

TEST_F(GltfExport, HoldsThePointCachesTopologyAndEveryFrameAsTheRestPlusItsTarget) {
  const tinygltf::Model gltf = readBack();
  ASSERT_EQ(gltf.meshes.size(), 1u);
  ASSERT_EQ(gltf.meshes[0].primitives.size(), 1u);
  const tinygltf::Primitive& primitive = gltf.meshes[0].primitives[0];
  const BoundSurface& skin = model_.boundSurfaces[0];

  // The same triangles as the model's bound surface (and so as the OBJ frames).
  const tinygltf::Accessor& indices = gltf.accessors.at(std::size_t(primitive.indices));
  ASSERT_EQ(indices.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  ASSERT_EQ(indices.count, skin.triangles.size() * 3);
  const tinygltf::BufferView& view = gltf.bufferViews.at(std::size_t(indices.bufferView));
  std::vector<std::uint32_t> read(indices.count);
  std::memcpy(read.data(), gltf.buffers[0].data.data() + view.byteOffset, read.size() * 4);
  for (std::size_t t = 0; t < skin.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(read[3 * t + c], std::uint32_t(skin.triangles[t][c])) << "triangle " << t;

  std::int32_t points = 0, frames = 0;
  const std::vector<float> cache = pointCacheFrames(folder_ / "sim" / "surfaces" / "skin.pc2", &points, &frames);
  ASSERT_GE(frames, 5);
  const std::vector<float> rest = floatsOf(gltf, primitive.attributes.at("POSITION"));
  ASSERT_EQ(rest.size(), std::size_t(points) * 3);
  ASSERT_EQ(primitive.targets.size(), std::size_t(frames));
  // Frame 0 is the undeformed surface: the rest mesh itself, bit for bit.
  for (std::size_t i = 0; i < rest.size(); ++i) ASSERT_EQ(rest[i], cache[i]) << "value " << i;
  double largestMotion = 0;
  for (std::size_t f = 0; f < std::size_t(frames); ++f) {
    const std::vector<float> delta = floatsOf(gltf, primitive.targets[f].at("POSITION"));
    ASSERT_EQ(delta.size(), rest.size());
    for (std::size_t i = 0; i < rest.size(); ++i) {
      const float expected = cache[f * rest.size() + i];
      // The one rounding of (frame − rest) to float32, then the importer's addition: two half ulps.
      const float ulp = std::nextafter(std::max(std::fabs(expected), std::fabs(rest[i])), INFINITY) -
                        std::max(std::fabs(expected), std::fabs(rest[i]));
      ASSERT_NEAR(rest[i] + delta[i], expected, 2 * ulp) << "frame " << f << ", value " << i;
      largestMotion = std::max(largestMotion, double(std::fabs(delta[i])));
    }
  }
  EXPECT_GT(largestMotion, 1e-4) << "the contraction moved no vertex: the frames say nothing";

  // The flat top's normals, counter-clockwise from outside: +z.
  const std::vector<float> normals = floatsOf(gltf, primitive.attributes.at("NORMAL"));
  for (std::size_t v = 0; v < std::size_t(points); ++v) {
    EXPECT_NEAR(normals[3 * v], 0.0f, 1e-6f);
    EXPECT_NEAR(normals[3 * v + 1], 0.0f, 1e-6f);
    EXPECT_NEAR(normals[3 * v + 2], 1.0f, 1e-6f);
  }
}

TEST_F(GltfExport, ItsAnimationShowsOneFrameAtATimeAtTheFramesTimes) {
  const tinygltf::Model gltf = readBack();
  ASSERT_EQ(gltf.animations.size(), 1u);
  const tinygltf::Animation& animation = gltf.animations[0];
  ASSERT_EQ(animation.channels.size(), 1u);
  EXPECT_EQ(animation.channels[0].target_path, "weights");
  EXPECT_EQ(animation.channels[0].target_node, 0);
  const tinygltf::AnimationSampler& sampler = animation.samplers.at(std::size_t(animation.channels[0].sampler));
  EXPECT_EQ(sampler.interpolation, "STEP");
  const std::vector<float> keys = floatsOf(gltf, sampler.input);
  const std::vector<float> weights = floatsOf(gltf, sampler.output);

  const TableFile sim(folder_ / "sim" / "sim.h5", TableFile::Mode::Read);
  const std::vector<double> times = sim.read<double>("frames/time");
  ASSERT_EQ(keys.size(), times.size());
  for (std::size_t f = 0; f < times.size(); ++f) EXPECT_EQ(keys[f], float(times[f] * 0.25)) << "frame " << f;
  ASSERT_EQ(weights.size(), times.size() * times.size());
  for (std::size_t key = 0; key < times.size(); ++key)
    for (std::size_t target = 0; target < times.size(); ++target)
      EXPECT_EQ(weights[key * times.size() + target], key == target ? 1.0f : 0.0f) << key << ", " << target;
  const tinygltf::Value& extras = gltf.meshes[0].extras;
  ASSERT_TRUE(extras.Has("frameTimesMs"));
  EXPECT_EQ(extras.Get("frameTimesMs").ArrayLen(), times.size());
  EXPECT_EQ(extras.Get("targetNames").Get(1).Get<std::string>(), "frame_00001");
}

TEST_F(GltfExport, ColoursRunFromCoolToWarmWithTheLastFramesStress) {
  const tinygltf::Model gltf = readBack();
  const tinygltf::Primitive& primitive = gltf.meshes[0].primitives[0];
  ASSERT_TRUE(primitive.attributes.count("COLOR_0"));
  const std::vector<float> colours = floatsOf(gltf, primitive.attributes.at("COLOR_0"));
  const TableFile sim(folder_ / "sim" / "sim.h5", TableFile::Mode::Read);
  std::vector<std::uint64_t> shape;
  const std::vector<float> vonMises = sim.read<float>("frames/vonMises", &shape);
  const BoundSurface& skin = model_.boundSurfaces[0];
  const std::size_t last = (shape[0] - 1) * shape[1];
  float top = 0;
  for (std::int32_t element : skin.element) top = std::max(top, vonMises[last + std::size_t(element)]);
  ASSERT_GT(top, 0.0f);
  for (std::size_t v = 0; v < skin.element.size(); ++v) {
    const float share = vonMises[last + std::size_t(skin.element[v])] / top;
    // The red channel grows with the stress from the cool end (0.230) and the blue channel falls to the
    // warm end (0.150); the most stressed element's vertices are at the warm end itself.
    for (int c = 0; c < 3; ++c) {
      EXPECT_GE(colours[3 * v + c], 0.0f);
      EXPECT_LE(colours[3 * v + c], 1.0f);
    }
    if (share == 1.0f) {
      EXPECT_FLOAT_EQ(colours[3 * v], 0.706f);
      EXPECT_FLOAT_EQ(colours[3 * v + 2], 0.150f);
    }
    if (share == 0.0f) {
      EXPECT_FLOAT_EQ(colours[3 * v + 2], 0.754f);
    }
  }
}

TEST_F(GltfExport, TheKhronosValidatorFindsNoError) {
  const fs::path validator = fs::path(HEXFLESH_SOURCE_DIR) / ".node" / "node_modules" / "gltf-validator";
  if (!fs::exists(validator) || test::runCommand("command -v node").exitCode != 0)
    GTEST_SKIP() << "the Khronos glTF-Validator is not installed (" << validator
                 << ", and node; scripts/install-deps.sh installs them)";
  const auto run = test::runCommand("node " + std::string(HEXFLESH_SOURCE_DIR) + "/tests/solver/validate_gltf.js " +
                                    validator.string() + " " + glb().string());
  EXPECT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(run.output.find("\"errors\":0,\"warnings\":0"), std::string::npos) << run.output;
}

TEST(AnimatedSurfaceGlb, AnInconsistentSurfaceIsRefusedNamingTheFile) {
  AnimatedSurface surface;
  surface.name = "patch";
  surface.rest = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  surface.triangles = {{0, 1, 2}};
  surface.frames = {surface.rest, surface.rest};
  surface.frameTimes = {0.0, 0.0};
  const fs::path path = fs::temp_directory_path() / "hexflesh-tests" / "patch.glb";
  fs::create_directories(path.parent_path());
  EXPECT_NE(test::errorMessageOf([&] {
              writeAnimatedSurfaceGlb(path, surface);
            }).find("patch.glb: surface patch: frame times are not increasing at frame 1"),
            std::string::npos);
  surface.frameTimes = {0.0, 1.0};
  surface.triangles = {{0, 1, 3}};
  EXPECT_NE(
      test::errorMessageOf([&] { writeAnimatedSurfaceGlb(path, surface); }).find("a triangle names vertex 3 of 3"),
      std::string::npos);
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace hexflesh::solver
