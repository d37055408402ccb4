// The examples made from real meshes. The forehead (data/small/forehead, from BodyParts3D): its prepared
// tissue is a closed, outward-facing mesh lying within the soft-tissue thickness in front of the frontal
// bone (distances by Embree, independent of the OpenVDB grids that made it), preparation gives the same
// bytes twice, and at 2 mm voxels the stages give the element count the tissue's volume predicts, fibres
// in every muscle, sliding nodes on the bone, rigid nodes only at the temples' cut faces and anchored ones
// only at the scalp's; at 1 mm, under the frontalis contraction, the multi-layer skin forms horizontal
// furrows at the wavelength of its outer layer and the single-layer skin none (the paper's Figures
// 11-12), both verdicts at every point of a grid round the measure's settings, and the skin moves up
// below and down above a line where volunteers have it. The armadillo: at 2.5 mm its elements fill the
// volume its body's mesh encloses (divergence theorem), rigid feet.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "Scratch.h"
#include "hexflesh/boundary/SurfaceProximity.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/mesh/MeshComponents.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/model/ModelDescription.h"

#include <map>
#include <nlohmann/json.hpp>

namespace hexflesh {
namespace {

namespace fs = std::filesystem;
using test::runCommand;
using test::scratchFolder;
using test::stageCommand;

const fs::path kRealData = HEXFLESH_REAL_DATA;
const std::string kPrepare = std::string(HEXFLESH_BINARY_DIR) + "/tools/prepare-example/hexflesh-prepare-example";
const std::vector<std::string> kMuscles = {"frontalis_left",         "frontalis_right",        "procerus_left",
                                           "procerus_right",         "corrugator_left",        "corrugator_right",
                                           "orbicularis_oculi_left", "orbicularis_oculi_right"};

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

/// Copies a shipped example and sets the voxel size of its model description `file`; returns the copy.
fs::path coarseCopy(const std::string& example, const fs::path& folder, const std::string& voxel,
                    const std::string& file = "model.yaml") {
  test::copyExample(example, folder);
  const fs::path model = folder / file;
  std::string text = readBytes(model);
  const auto at = text.find("voxel_size: ");
  EXPECT_NE(at, std::string::npos);
  text.replace(at, text.find('\n', at) - at, "voxel_size: " + voxel);
  test::writeText(model, text);
  return model;
}

struct Grid {
  Eigen::Vector3d origin, voxel;
};

Grid readGrid(const TableFile& file) {
  const auto origin = file.doubleAttribute("/grid", "origin"), voxel = file.doubleAttribute("/grid", "voxel_size");
  return {Eigen::Vector3d(origin[0], origin[1], origin[2]), Eigen::Vector3d(voxel[0], voxel[1], voxel[2])};
}

double meshVolume(const fs::path& path) { return enclosedVolume(loadSurfaceMesh(path, path.stem().string())); }

TEST(ForeheadPrepare, TissueIsClosedOutwardWithinTheThicknessAndPreparationIsDeterministic) {
  HEXFLESH_SKIP_WITHOUT_REAL_DATA("bodyparts3d_head/FMA52734.stl");
  const fs::path folder = scratchFolder();
  const double thickness = 6.0, voxel = 0.5;  // a coarser distance grid than the shipped 0.25 mm, for time
  const std::string command = kPrepare + " forehead --source " + (kRealData / "bodyparts3d_head").string() +
                              " --thickness 6 --voxel 0.5 --output ";
  for (const char* run : {"a", "b"}) {
    const auto result = runCommand(command + (folder / run).string());
    ASSERT_EQ(result.exitCode, 0) << result.output;
  }
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(folder / "a")) files.push_back(entry.path().filename().string());
  EXPECT_EQ(files.size(), 4u + kMuscles.size() + 2u);  // 4 surfaces, the muscles' meshes, 2 models
  for (const auto& file : files) EXPECT_EQ(readBytes(folder / "a" / file), readBytes(folder / "b" / file)) << file;

  const SurfaceMesh bone = loadSurfaceMesh(kRealData / "bodyparts3d_head/FMA52734.stl", "bone");
  const SurfaceProximity boneProximity(bone);
  const SurfaceMesh tissue = loadSurfaceMesh(folder / "a/tissue.ply", "tissue");
  const MeshTopology topology = analyseTopology(tissue);
  EXPECT_TRUE(topology.closed()) << topology.boundaryEdges << " " << topology.nonManifoldEdges;
  EXPECT_EQ(topology.inconsistentEdges, 0);
  const double volume = SurfaceProximity(tissue).signedVolume();
  EXPECT_GT(volume, 0.0);
  // Marching cubes places vertices on the trilinear interpolant of voxel-centre distances, and adaptive
  // meshing (0.5) moves the vertices of merged cells within them: within a voxel of the true level sets
  // (measured: 0.25 mm at 0.5 mm voxels).
  const double tolerance = voxel;
  for (const auto& v : tissue.vertices) {
    SurfacePoint closest;
    ASSERT_TRUE(boneProximity.closestPoint(v, 2.0 * thickness, closest)) << v.transpose();
    ASSERT_GE(closest.signedDistance, -tolerance) << v.transpose();
    ASSERT_LE(closest.signedDistance, thickness + tolerance) << v.transpose();
  }
  // The outer skin is the offset part: its vertices lie at the thickness, except those on the rim
  // where it meets the cut faces.
  const SurfaceMesh skin = loadSurfaceMesh(folder / "a/skin_outer.ply", "skin");
  EXPECT_FALSE(analyseTopology(skin).closed());
  std::int64_t atThickness = 0;
  for (const auto& v : skin.vertices) {
    SurfacePoint closest;
    ASSERT_TRUE(boneProximity.closestPoint(v, 2.0 * thickness, closest));
    atThickness += std::abs(closest.signedDistance - thickness) <= tolerance;
  }
  EXPECT_GT(double(atThickness), 0.97 * double(skin.vertices.size()));
  // A constant-thickness layer: its volume is its mid-surface's area times the thickness, so between
  // the outer skin's area times T and that area times T shrunk by the curvature (the bone is convex).
  double skinArea = 0.0;
  for (const auto& t : skin.triangles)
    skinArea +=
        0.5 * (skin.vertices[t[1]] - skin.vertices[t[0]]).cross(skin.vertices[t[2]] - skin.vertices[t[0]]).norm();
  EXPECT_LT(volume, skinArea * thickness);
  EXPECT_GT(volume, 0.85 * skinArea * thickness);
  for (const auto& muscle : kMuscles) {
    const SurfaceMesh mesh = loadSurfaceMesh(folder / "a" / (muscle + ".ply"), muscle);
    EXPECT_TRUE(analyseTopology(mesh).closed()) << muscle;
    EXPECT_GT(SurfaceProximity(mesh).signedVolume(), 0.0) << muscle;
  }
}

TEST(ForeheadExample, CoarseGridHasTheTissueVolumeFibresInEveryMuscleAndItsBoundary) {
  const fs::path work = scratchFolder();
  const fs::path model = coarseCopy("forehead", work / "model", "2");
  for (const char* stage : {"voxelise", "layers", "fibres", "boundary"}) {
    const auto result = runCommand(stageCommand(stage, work, "", model.string()));
    ASSERT_EQ(result.exitCode, 0) << stage << ": " << result.output;
  }
  const double voxelVolume = 8.0;
  // A voxel is an element when more than half its samples lie inside: for a layer several voxels
  // thick the elements' volume matches the enclosed volume up to the voxels cut by the surface, whose
  // excess and deficit cancel on average.
  const double expected = meshVolume(work / "model/tissue.ply") / voxelVolume;
  const TableFile elements(work / "elements.h5", TableFile::Mode::Read);
  const double count = double(elements.shape("elements/voxel")[0]);
  EXPECT_NEAR(count, expected, 0.04 * expected) << "elements " << count << ", volume / voxel " << expected;

  const TableFile fibres(work / "fibres.h5", TableFile::Mode::Read);
  EXPECT_EQ(fibres.readStrings("muscles/names"), kMuscles);
  for (const auto& muscle : kMuscles) {
    const auto weight = fibres.read<double>("muscles/" + muscle + "/weight");
    const auto direction = fibres.read<double>("muscles/" + muscle + "/direction");
    const auto source = fibres.read<std::uint8_t>("muscles/" + muscle + "/source");
    int withFibres = 0;
    Eigen::Vector3d meanAbs = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < weight.size(); ++k) {
      const Eigen::Vector3d d(direction[3 * k], direction[3 * k + 1], direction[3 * k + 2]);
      if (source[k] == 2) continue;
      ASSERT_NEAR(d.norm(), 1.0, 1e-9) << muscle;
      if (weight[k] > 0.0) ++withFibres;
      meanAbs += weight[k] * d.cwiseAbs();
    }
    EXPECT_GT(withFibres, 0) << muscle;
    meanAbs /= meanAbs.sum();
    // Frontalis and procerus fibres run up the forehead; the corrugator's from the root of the nose
    // out towards the brow, mostly sideways, and so do the orbicularis oculi's over the brows, the
    // upper arcs of their rings, the only parts in the tissue.
    if (muscle.rfind("corrugator", 0) == 0 || muscle.rfind("orbicularis", 0) == 0)
      EXPECT_GT(meanAbs.x(), 0.5) << muscle << " " << meanAbs.transpose();
    else
      EXPECT_GT(meanAbs.z(), 0.6) << muscle << " " << meanAbs.transpose();
  }

  // Rigid: the temples, the side cut faces below the galea. Anchored: the scalp's faces, the rest of the
  // cut faces (the top, the back and the sides above the galea).
  const ModelDescription description = loadModelDescription(model);
  const auto& temples = description.boundary->rigidRegions;
  ASSERT_EQ(temples.size(), 2u);
  const auto& scalp = description.boundary->elasticAnchors.at(0).region;
  const SurfaceMesh bone = loadSurfaceMesh(work / "model/frontal_bone.ply", "bone");
  const SurfaceProximity boneProximity(bone);
  const TableFile boundary(work / "boundary.h5", TableFile::Mode::Read);
  const Grid grid = readGrid(boundary);
  const auto index = boundary.read<std::int32_t>("nodes/index");
  const auto kind = boundary.read<std::uint8_t>("nodes/kind");
  const auto region = boundary.read<std::int32_t>("nodes/rigid_region");
  const auto anchor = boundary.read<std::int32_t>("nodes/anchor");
  const auto spring = boundary.read<double>("nodes/anchor_stiffness");
  const auto beyond = [](const Eigen::Vector3d& p, const std::array<double, 3>& low,
                         const std::array<double, 3>& high) {
    double distance = -1e300;
    for (int a = 0; a < 3; ++a) distance = std::max({distance, low[a] - p[a], p[a] - high[a]});
    return distance;
  };
  std::int64_t sliding = 0, held = 0, anchored = 0;
  for (std::size_t n = 0; n < kind.size(); ++n) {
    const Eigen::Vector3d p =
        grid.origin + Eigen::Vector3d(index[3 * n], index[3 * n + 1], index[3 * n + 2]).cwiseProduct(grid.voxel);
    if (kind[n] == 1) {
      // In a temple's box, beyond the scalp's sides but by less than a voxel: on a side cut face.
      const auto& temple = temples.at(std::size_t(region[n]));
      ASSERT_LE(beyond(p, temple.boxMin, temple.boxMax), 0.0) << p.transpose();
      const double side = std::max(scalp.boxMin[0] - p.x(), p.x() - scalp.boxMax[0]);
      ASSERT_GT(side, 0.0) << p.transpose();
      ASSERT_LE(side, grid.voxel.maxCoeff()) << p.transpose();
      ++held;
    } else if (kind[n] == 2) {
      // External sliding: an outermost node whose box (± a voxel) meets the bone.
      SurfacePoint closest;
      ASSERT_TRUE(boneProximity.closestPoint(p, std::sqrt(3.0) * grid.voxel.maxCoeff(), closest)) << p.transpose();
      ++sliding;
    }
    if (anchor[n] >= 0) {
      // Beyond the scalp's box by at most its millimetre's margin and a voxel: on a cut face.
      const double out = beyond(p, scalp.boxMin, scalp.boxMax);
      ASSERT_GT(out, 0.0) << p.transpose();
      ASSERT_LE(out, 1.0 + grid.voxel.maxCoeff()) << p.transpose();
      ASSERT_GT(spring[n], 0.0);
      ++anchored;
    }
  }
  EXPECT_GT(sliding, 0);
  EXPECT_GT(held, 0);
  EXPECT_GT(anchored, 0);
}

/// The settings of the forehead's measure (scripts/forehead.sh; docs/wrinkles.md, "The forehead").
struct WrinkleSettings {
  double window = 25, minWavelength = 4, minDepth = 1;
};

/// The furrows above the brows (docs/wrinkles.md, "The forehead"), as a box in rest coordinates.
const std::string kFurrowRegion = "-40.5,-250,1554,39.3,-100,1606.8";

/// hexflesh-wrinkles on the skin at rest and its point cache's last frame (24) in `frames` (sim/surfaces),
/// within `region`, as JSON.
nlohmann::json measureWrinkles(const fs::path& frames, const std::string& region, const WrinkleSettings& settings,
                               const fs::path& output) {
  std::ostringstream command;
  command << test::executable("wrinkles", "hexflesh-wrinkles") << " --rest " << (frames / "skin_outer.obj")
          << " --deformed " << (frames / "skin_outer.pc2") << " --frame 24 --outward 0,-1,0 --up 0,0,1 --window "
          << settings.window << " --min-wavelength " << settings.minWavelength << " --min-depth " << settings.minDepth
          << " --region=" << region << " --output " << output;
  const auto measured = runCommand(command.str());
  EXPECT_EQ(measured.exitCode, 0) << measured.output;
  std::ifstream in(output);
  return nlohmann::json::parse(in);
}

/// hexflesh-wrinkles' measurement of the forehead's skin after frontalis.json at 1 mm: the furrows above
/// the brows, the vertical motion from the brows to the frontalis's top, and the frames it measured.
struct ForeheadRun {
  nlohmann::json furrows, motion;
  fs::path frames;
};

/// `extra` is appended to the model description (a top-level key such as `binding: blended`).
ForeheadRun foreheadAtOneMillimetre(const std::string& file, const std::string& extra = "") {
  const fs::path work = scratchFolder();
  const std::string model = coarseCopy("forehead", work / "model", "1", file).string();
  if (!extra.empty()) test::writeText(model, readBytes(model) + extra + "\n");
  const bool layered = file == "model.yaml";
  for (const char* stage : {"voxelise", "layers", "fibres", "boundary", "bind", "assemble"}) {
    if (!layered && std::string(stage) == "layers") continue;
    const auto result = runCommand(stageCommand(stage, work, "", model));
    EXPECT_EQ(result.exitCode, 0) << stage << ": " << result.output;
  }
  const auto simulated = runCommand(test::executable("simulate", "hexflesh-simulate") + " --model " +
                                    (work / "model.h5").string() + " --work " + (work / "sim").string() +
                                    " --scenario " + (work / "model/frontalis.json").string() + " --backend cpu");
  EXPECT_EQ(simulated.exitCode, 0) << simulated.output;
  const fs::path frames = work / "sim/surfaces";
  // The motion from the brows' middle (the eyebrow landmark FMA71098 spans z 1544.5–1553.5) to the
  // frontalis's top, z = 1607.5.
  return {measureWrinkles(frames, kFurrowRegion, {}, work / "wrinkles.json"),
          measureWrinkles(frames, "-40.5,-250,1549,39.3,-100,1607.5", {}, work / "motion.json"), frames};
}

/// The forehead's settings were chosen after seeing its verdicts: the verdict must hold at every point of
/// a grid round them (each setting × 0.8, 1 and 1.25), not only on an edge of the settings where it turns.
void expectTheVerdictRoundTheSettings(const fs::path& frames, const std::string& verdict) {
  const WrinkleSettings chosen;
  for (double window : {0.8, 1.0, 1.25})
    for (double wavelength : {0.8, 1.0, 1.25})
      for (double depth : {0.8, 1.0, 1.25}) {
        const WrinkleSettings settings{window * chosen.window, wavelength * chosen.minWavelength,
                                       depth * chosen.minDepth};
        const nlohmann::json run = measureWrinkles(frames, kFurrowRegion, settings, frames / "grid.json");
        EXPECT_EQ(run["verdict"], verdict)
            << "--window " << settings.window << " --min-wavelength " << settings.minWavelength << " --min-depth "
            << settings.minDepth << ": " << run["verdict_line"];
      }
}

/// The terraces hexflesh-wrinkles reports in `run` (docs/wrinkles.md, "Terraces"): `kind` rest or motion.
double largestTerrace(const nlohmann::json& run, const std::string& kind) {
  return std::max(run["vertical"]["terraces"][kind]["max"].get<double>(),
                  run["horizontal"]["terraces"][kind]["max"].get<double>());
}

TEST(ForeheadExample, AtOneMillimetreTheLayeredSkinFurrowsAndRisesBelowTheVolunteersLineOfConvergence) {
  const ForeheadRun layered = foreheadAtOneMillimetre("model.yaml");
  EXPECT_EQ(layered.furrows["verdict"], "horizontal_furrows") << layered.furrows["verdict_line"];
  // A stiff film on a soft substrate wrinkles at λ = 2πh (E_f / 3E_s)^(1/3): at 1 mm the outer layer of
  // elements blends 0.02 mm of stratum corneum (48 MPa) into dermis (0.0814 MPa), over dermis.
  const double film = 0.02 * 48 + 0.98 * 0.0814, substrate = 0.0814;
  const double wavelength = 2 * M_PI * 1.0 * std::cbrt(film / (3 * substrate));
  ASSERT_TRUE(layered.furrows["vertical"]["mean_spacing"].is_number());
  EXPECT_NEAR(layered.furrows["vertical"]["mean_spacing"].get<double>(), wavelength, 0.25 * wavelength);
  // Volunteers' forehead skin moves up below a horizontal line and down above it under frontalis
  // contraction, in all 27 of Cotofana et al. (Plast Reconstr Surg 2020;145:1155), the line at
  // 60.9 ± 10.2% (men) of the height from the brow: the galea's elastic anchor lets the upper forehead
  // come down, and the line must lie within two standard deviations of theirs.
  const nlohmann::json& motion = layered.motion["vertical_motion"];
  EXPECT_GE(motion["profiles_with_convergence"].get<int>(), 7) << motion;
  ASSERT_TRUE(motion["median_convergence_fraction"].is_number()) << motion;
  EXPECT_NEAR(motion["median_convergence_fraction"].get<double>(), 0.609, 2 * 0.102) << motion;
  expectTheVerdictRoundTheSettings(layered.frames, "horizontal_furrows");
  // The single-layer model's run takes the scratch folder over, so the layered one is measured first.
  const ForeheadRun single = foreheadAtOneMillimetre("model-single-layer.yaml");
  EXPECT_EQ(single.furrows["verdict"], "no_furrows") << single.furrows["verdict_line"];
  expectTheVerdictRoundTheSettings(single.frames, "no_furrows");
}

// The blended binding (docs/stages/bind.md) on the same model: the same furrows, and no more relief at
// the voxel scale under motion than equation 6 gives (docs/wrinkles.md, "Terraces": 0.787 mm with eq. 6,
// 0.785 mm blended, measured 2026-12-21). A test of its own, so that ctest runs it beside the one above.
TEST(ForeheadExample, AtOneMillimetreTheBlendedBindingGivesTheSameFurrowsAndNoMoreRelief) {
  const ForeheadRun blended = foreheadAtOneMillimetre("model.yaml", "binding: blended");
  EXPECT_EQ(blended.furrows["verdict"], "horizontal_furrows") << blended.furrows["verdict_line"];
  EXPECT_LT(largestTerrace(blended.furrows, "rest"), 0.05);
  EXPECT_LE(largestTerrace(blended.furrows, "motion"), 1.05 * 0.787);
}

// The shipped skin is faired (data/small/forehead/README.md, step 3): at rest, its relief shorter than
// 4 mm, measured with the forehead's settings, stays below 0.05 mm (0.084 and 0.095 mm unfaired).
TEST(ForeheadExample, TheShippedSkinsRestTerracesAreBelowATwentiethOfAMillimetre) {
  const fs::path work = scratchFolder();
  const std::string skin = std::string(HEXFLESH_SOURCE_DIR) + "/data/small/forehead/skin_outer.ply";
  const auto measured =
      runCommand(test::executable("wrinkles", "hexflesh-wrinkles") + " --rest " + skin + " --deformed " + skin +
                 " --outward 0,-1,0 --up 0,0,1 --window 25 --min-wavelength 4 --min-depth 1"
                 " --region=-40.5,-250,1554,39.3,-100,1606.8 --output " +
                 (work / "rest.json").string());
  ASSERT_EQ(measured.exitCode, 0) << measured.output;
  std::ifstream in(work / "rest.json");
  const nlohmann::json rest = nlohmann::json::parse(in);
  EXPECT_LT(largestTerrace(rest, "rest"), 0.05) << rest["vertical"]["terraces"] << rest["horizontal"]["terraces"];
  EXPECT_GT(largestTerrace(rest, "rest"), 0.0);
  EXPECT_EQ(largestTerrace(rest, "motion"), 0.0);
}

// The preparation scaled the body to the paper's 15,107 elements at 2.5 mm (Table 2), so the count
// itself proves nothing; the elements' volume must be the volume the body's mesh encloses.
TEST(ArmadilloExample, TheElementsFillTheVolumeTheBodyEnclosesAndTheFeetAreRigid) {
  const fs::path work = scratchFolder();
  const fs::path model = coarseCopy("armadillo", work / "model", "2.5");
  for (const char* stage : {"voxelise", "layers", "boundary"}) {
    const auto result = runCommand(stageCommand(stage, work, "", model.string()));
    ASSERT_EQ(result.exitCode, 0) << stage << ": " << result.output;
  }
  const SurfaceMesh body = loadSurfaceMesh(work / "model/body.ply", "body");
  const double volume = enclosedVolume(body), area = surfaceArea(body);
  const TableFile elements(work / "elements.h5", TableFile::Mode::Read);
  const double h = 2.5, n = 10;  // model.yaml's voxel_size and samples_per_axis
  ASSERT_EQ(elements.intAttribute("grid", "samples_per_axis").at(0), std::int64_t(n));
  // A surface of area A cuts about 1.5 A / s² cells of a lattice of spacing s (1.5: the mean of
  // |n_x| + |n_y| + |n_z| over directions). Only those err, each by at most half its volume and by
  // zero on average where the surface is flat at that scale, so the errors add up like a random walk:
  // within 3 standard deviations, 3 √(1.5 A / s²) s³ / √12.
  const auto randomWalk = [&](double s) { return 3 * std::sqrt(1.5 * area / (s * s)) * s * s * s / std::sqrt(12.0); };
  // The samples: each stands for a cube of (h / n)³, in or out by its centre.
  const auto inside = elements.read<std::uint32_t>("voxels/inside_samples");
  double sampled = 0;
  for (std::uint32_t samples : inside) sampled += samples / (n * n * n) * h * h * h;
  EXPECT_NEAR(sampled, volume, randomWalk(h / n));
  // The elements: a voxel more than half inside counts whole, one less than half inside not at all.
  const double count = double(elements.shape("elements/voxel")[0]);
  EXPECT_NEAR(count * h * h * h, volume, randomWalk(h)) << count << " elements";
  // The core is a stiffer volume inside: some elements are mostly core.
  const auto weights = elements.read<double>("voxels/volume_weights");
  int core = 0;
  for (std::size_t k = 1; k < weights.size(); k += 2) core += weights[k] > 0.5;
  EXPECT_GT(core, 1000);

  const TableFile boundary(work / "boundary.h5", TableFile::Mode::Read);
  const Grid grid = readGrid(boundary);
  const auto index = boundary.read<std::int32_t>("nodes/index");
  const auto kind = boundary.read<std::uint8_t>("nodes/kind");
  std::int64_t held = 0;
  for (std::size_t n = 0; n < kind.size(); ++n) {
    if (kind[n] != 1) continue;
    ASSERT_LE(grid.origin.y() + index[3 * n + 1] * grid.voxel.y(), 4.0);
    ++held;
  }
  EXPECT_GT(held, 20);
}

TEST(BustExample, TheOpenScanGoesByWindingNumbersToAModelThatSimulates) {
  const fs::path work = scratchFolder();
  const fs::path model = coarseCopy("bust", work / "model", "10");
  for (const char* stage : {"voxelise", "boundary", "bind", "assemble"}) {
    const auto result = runCommand(stageCommand(stage, work, "", model.string()));
    ASSERT_EQ(result.exitCode, 0) << stage << ": " << result.output;
  }
  std::ifstream reportFile(work / "voxelise.report.json");
  const auto report = nlohmann::json::parse(reportFile);
  EXPECT_EQ(report["meshes"]["volumes"][0]["inside"], "winding");
  EXPECT_EQ(report["meshes"]["surfaces"][0]["holes"], 1);
  // The reference: the volume the scan encloses once its hole is capped, by the divergence theorem
  // about the centroid of the hole's rim (the cap, nearly flat through it, adds almost nothing).
  const SurfaceMesh bust = loadSurfaceMesh(work / "model/bust.obj", "bust");
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : bust.triangles)
    for (int e = 0; e < 3; ++e) ++uses[std::minmax(t[e], t[(e + 1) % 3])];
  Eigen::Vector3d rim = Eigen::Vector3d::Zero();
  int rimVertices = 0;
  for (const auto& [edge, count] : uses)
    if (count == 1) rim += bust.vertices[std::size_t(edge.first)], ++rimVertices;
  rim /= rimVertices;
  double volume = 0;
  for (const auto& t : bust.triangles)
    volume += (bust.vertices[t[0]] - rim).dot((bust.vertices[t[1]] - rim).cross(bust.vertices[t[2]] - rim)) / 6.0;
  const TableFile elements(work / "elements.h5", TableFile::Mode::Read);
  const double count = double(elements.shape("elements/voxel")[0]);
  EXPECT_NEAR(count, volume / 1000.0, 0.03 * count);
  // The base is held and the rest sags under gravity without blowing up.
  const auto simulate =
      runCommand(test::executable("simulate", "hexflesh-simulate") + " --model " + (work / "model.h5").string() +
                 " --work " + (work / "sim").string() + " --scenario " + (work / "model/gravity.json").string() +
                 " --steps 40 --frame-every 1e9");
  ASSERT_EQ(simulate.exitCode, 0) << simulate.output;
  EXPECT_NE(simulate.output.find("max displacement"), std::string::npos) << simulate.output;
}

}  // namespace
}  // namespace hexflesh
