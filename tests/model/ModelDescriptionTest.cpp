#include "hexflesh/model/ModelDescription.h"

#include <gtest/gtest.h>

#include <functional>

#include "Scratch.h"
#include "TestMeshes.h"
#include "hexflesh/sampling/PlaceGrid.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

using test::scratchFolder;
using test::writeText;

const char* kValidModel = R"(units: {length: mm, time: ms, mass: g}
surfaces:
  skin: skin.obj
  muscle: muscle.obj
materials:
  dermis: {youngs_modulus: 0.1}
  fat: {youngs_modulus: 0.02, poisson_ratio: 0.45, density: 0.9e-3}
volumes:
  - {name: skin, level: 0, surfaces: [skin], material: hypodermis}
  - name: muscle
    level: 1
    surfaces: [muscle]
    material: muscle
    muscle: {max_active_stress: 0.1}
grid:
  voxel_size: [0.5, 0.5, 1.0]
)";

/// A folder with the two meshes and `model` as model.yaml; returns the model's path.
std::filesystem::path modelFolder(const std::string& model) {
  const auto folder = scratchFolder();
  test::writeObj(test::makeBox({0, 0, 0}, {4, 4, 4}), folder / "skin.obj");
  test::writeObj(test::makeBox({1, 1, 1}, {2, 2, 2}), folder / "muscle.obj");
  writeText(folder / "model.yaml", model);
  return folder / "model.yaml";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

/// The message of the Error that loading `model` throws.
std::string loadError(const std::string& model) {
  try {
    loadModelDescription(modelFolder(model));
  } catch (const Error& error) {
    return error.what();
  }
  ADD_FAILURE() << "loading did not fail";
  return "";
}

TEST(ModelDescription, ReadsTheValidModelWithDefaultsAndOverrides) {
  const ModelDescription model = loadModelDescription(modelFolder(kValidModel));
  ASSERT_EQ(model.volumes.size(), 2u);
  EXPECT_EQ(model.volumes[1].level, 1);
  EXPECT_DOUBLE_EQ(model.volumes[1].muscle->maxActiveStress, 0.1);
  EXPECT_EQ(model.grid.voxelSize, (std::array<double, 3>{0.5, 0.5, 1.0}));
  EXPECT_EQ(model.grid.samplesPerAxis, 4);
  EXPECT_DOUBLE_EQ(model.grid.minInsideFraction, 0.5);
  // Table 1 defaults, the override of one field, and a new material.
  EXPECT_DOUBLE_EQ(model.material("stratum_corneum").youngsModulus, 48.0);
  EXPECT_DOUBLE_EQ(model.material("dermis").youngsModulus, 0.1);
  EXPECT_DOUBLE_EQ(model.material("dermis").poissonRatio, 0.49);
  EXPECT_DOUBLE_EQ(model.material("fat").density, 0.9e-3);
  // μ = E / 2(1 + ν), κ = E / 3(1 − 2ν)
  EXPECT_NEAR(model.material("muscle").shearModulus(), 0.5 / 2.98, 1e-15);
  EXPECT_NEAR(model.material("muscle").bulkModulus(), 0.5 / 0.06, 1e-12);
  EXPECT_EQ(model.surface("skin").file, model.file.parent_path() / "skin.obj");
}

TEST(ModelDescription, InsideTestsDefaultToAutoAndReadAsGiven) {
  const ModelDescription model = loadModelDescription(
      modelFolder(replaced(replaced(kValidModel, "material: hypodermis}", "material: hypodermis, inside: winding}"),
                           "    material: muscle", "    material: muscle\n    inside: parity")));
  EXPECT_EQ(model.volumes[0].inside, InsideTest::Winding);
  EXPECT_EQ(model.volumes[1].inside, InsideTest::Parity);
  EXPECT_EQ(loadModelDescription(modelFolder(kValidModel)).volumes[0].inside, InsideTest::Auto);
  EXPECT_STREQ(insideTestName(InsideTest::Winding), "winding");
}

TEST(ModelDescription, BindingDefaultsToElementAndReadsAsGiven) {
  EXPECT_EQ(loadModelDescription(modelFolder(kValidModel)).binding, BindingMode::Element);
  EXPECT_EQ(loadModelDescription(modelFolder(std::string(kValidModel) + "binding: element\n")).binding,
            BindingMode::Element);
  EXPECT_EQ(loadModelDescription(modelFolder(std::string(kValidModel) + "binding: blended\n")).binding,
            BindingMode::Blended);
}

TEST(ModelDescription, ErrorsNameFileLineAndKey) {
  struct Case {
    std::string from, to, expected;
  };
  const Case cases[] = {
      {"  voxel_size: [0.5, 0.5, 1.0]", "  voxel_size: [0.5, 0.5, 1.0]\n  colour: red",
       "model.yaml:17:3: grid.colour: unknown key"},
      {"  muscle: muscle.obj", "  muscle: missing.obj", "model.yaml:4:11: surfaces.muscle: file not found"},
      {"[0.5, 0.5, 1.0]", "[0.5, -0.5, 1.0]", "grid.voxel_size[1]: must be positive"},
      {"  voxel_size: [0.5, 0.5, 1.0]", "  voxel_size: 0", "grid.voxel_size: must be positive"},
      {"name: muscle", "name: skin", "volumes[1].name: duplicate volume name 'skin'"},
      {"    level: 1", "    level: 2",
       "model.yaml:11:12: volumes[1].level: volume 'muscle' is on level 2 but no volume is on level 1"},
      {"surfaces: [muscle]", "surfaces: [tendon]", "volumes[1].surfaces[0]: no surface named 'tendon'"},
      {"material: muscle", "material: bone", "volumes[1].material: no material named 'bone'"},
      {"length: mm", "length: cm", "units.length: hexflesh works in mm, ms and g; got 'cm'"},
      {"units: {length: mm, time: ms, mass: g}\n", "", "model.yaml:1:1: units: missing"},
      {"{max_active_stress: 0.1}", "{}", "volumes[1].muscle.max_active_stress: missing"},
      {"    level: 1", "    level: one", "volumes[1].level: expected an integer"},
      {"  - {name: skin,", "  - {nam: skin,", "volumes[0].nam: unknown key"},
      {"  voxel_size: [0.5, 0.5, 1.0]", "  voxel_size: 0.5\n  samples_per_axis: 0",
       "grid.samples_per_axis: must lie in [1, 64]"},
      {"  voxel_size: [0.5, 0.5, 1.0]", "  voxel_size: 0.5\n  min_inside_fraction: 1.5",
       "grid.min_inside_fraction: must lie in [0, 1)"},
      {"poisson_ratio: 0.45", "poisson_ratio: 0.5", "materials.fat.poisson_ratio: must lie in (-1, 0.5)"},
      {"volumes:", "volumes:\n  - {name: bone, level: 0, surfaces: [skin, skin], material: tendon}",
       "surface 'skin' listed twice"},
      {"  muscle: muscle.obj", "  muscle: muscle.obj\n  skin: muscle.obj",
       "model.yaml:5:3: surfaces.skin: given twice"},
      {"  fat: {", "  dermis: {youngs_modulus: 0.2}\n  fat: {", "materials.dermis: given twice"},
      {"    level: 1\n", "    level: 1\n    level: 2\n", "volumes[1].level: given twice"},
      // Found by fuzzing: a list as a key, and a path the system cannot look up, used to abort.
      {"  - {name: skin,", "  - {[name]: skin,", "volumes[0]: expected a name as key, not a list or a mapping"},
      {"  muscle: muscle.obj", "  muscle: " + std::string(5000, 'm') + ".obj", "surfaces.muscle: file not found"},
      {"    material: muscle", "    material: muscle\n    inside: maybe",
       "volumes[1].inside: 'maybe' is not one of auto, parity, winding"},
      {"{max_active_stress: 0.1}", "{max_active_stress: 0.1, fibres: spline}",
       "volumes[1].muscle.fibres: must be nurbs or harmonic, not 'spline'"},
      {"{max_active_stress: 0.1}", "{max_active_stress: 0.1, fibres: harmonic, origin: 'box:0,0,0,1,1,1'}",
       "volumes[1].muscle.insertion: a harmonic fibre field needs an origin and an insertion region"},
      {"{max_active_stress: 0.1}", "{max_active_stress: 0.1, origin: 'box:0,0,0,1,1,1'}",
       "volumes[1].muscle.origin: only a muscle with `fibres: harmonic` takes attachment regions"},
      {"units: {length: mm, time: ms, mass: g}\n", "units: {length: mm, time: ms, mass: g}\nbinding: smooth\n",
       "model.yaml:2:10: binding: 'smooth' is not one of element, blended"},
  };
  for (const Case& c : cases) {
    const std::string message = loadError(replaced(kValidModel, c.from, c.to));
    EXPECT_NE(message.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in: " << message;
  }
}

const char* kBoundarySection = R"(boundary:
  surfaces:
    - {surface: muscle, kind: sliding, placement: external, max_angle: 60}
    - {surface: skin, kind: rigid, placement: internal}
  rigid_regions:
    - {name: edges, outside_box: {min: [0.5, 0.5, -1], max: [3.5, 3.5, 5]}}
    - {name: jaw, box: {min: [0, 0, 0], max: [1, 1, 1]}}
    - {name: core, surface: muscle}
  elastic_anchors:
    - {name: scalp, box: {min: [0, 0, 3.5], max: [4, 4, 5]}, stiffness: 0.0047}
    - {name: neck, outside_box: {min: [-1, -1, 0.5], max: [5, 5, 9]}, stiffness: 2}
visual_surfaces: [skin, muscle]
)";

TEST(ModelDescription, ReadsBoundaryAndVisualSurfaces) {
  const ModelDescription model = loadModelDescription(modelFolder(std::string(kValidModel) + kBoundarySection));
  ASSERT_TRUE(model.boundary);
  ASSERT_EQ(model.boundary->restrictions.size(), 2u);
  EXPECT_EQ(model.boundary->restrictions[0].surface, "muscle");
  EXPECT_EQ(model.boundary->restrictions[0].kind, RestrictionKind::Sliding);
  EXPECT_EQ(model.boundary->restrictions[0].placement, RestrictionPlacement::External);
  EXPECT_DOUBLE_EQ(model.boundary->restrictions[0].maxAngleDegrees, 60);
  EXPECT_EQ(model.boundary->restrictions[1].kind, RestrictionKind::Rigid);
  EXPECT_EQ(model.boundary->restrictions[1].placement, RestrictionPlacement::Internal);
  ASSERT_EQ(model.boundary->rigidRegions.size(), 3u);
  EXPECT_EQ(model.boundary->rigidRegions[0].shape, RigidRegionSpec::Shape::OutsideBox);
  EXPECT_EQ(model.boundary->rigidRegions[0].boxMax, (std::array<double, 3>{3.5, 3.5, 5}));
  EXPECT_EQ(model.boundary->rigidRegions[1].shape, RigidRegionSpec::Shape::InsideBox);
  EXPECT_EQ(model.boundary->rigidRegions[2].shape, RigidRegionSpec::Shape::InsideSurface);
  EXPECT_EQ(model.boundary->rigidRegions[2].surface, "muscle");
  ASSERT_EQ(model.boundary->elasticAnchors.size(), 2u);
  EXPECT_EQ(model.boundary->elasticAnchors[0].region.name, "scalp");
  EXPECT_EQ(model.boundary->elasticAnchors[0].region.shape, RigidRegionSpec::Shape::InsideBox);
  EXPECT_EQ(model.boundary->elasticAnchors[0].region.boxMin, (std::array<double, 3>{0, 0, 3.5}));
  EXPECT_DOUBLE_EQ(model.boundary->elasticAnchors[0].stiffness, 0.0047);
  EXPECT_EQ(model.boundary->elasticAnchors[1].region.shape, RigidRegionSpec::Shape::OutsideBox);
  EXPECT_DOUBLE_EQ(model.boundary->elasticAnchors[1].stiffness, 2);
  EXPECT_EQ(model.visualSurfaces, (std::vector<std::string>{"skin", "muscle"}));
}

TEST(ModelDescription, VisualSurfacesDefaultToTheLevelZeroSurfaces) {
  const ModelDescription model = loadModelDescription(modelFolder(kValidModel));
  EXPECT_FALSE(model.boundary);
  EXPECT_EQ(model.visualSurfaces, (std::vector<std::string>{"skin"}));
}

TEST(ModelDescription, HarmonicMusclesKeepTheirRegionsWithMeshPathsFromTheModelFolder) {
  const ModelDescription model = loadModelDescription(modelFolder(replaced(
      kValidModel, "{max_active_stress: 0.1}",
      "{max_active_stress: 0.1, fibres: harmonic, origin: 'box:0,0,0,1,1,1', insertion: 'mesh:muscle.obj,0.25'}")));
  const MuscleSpec& muscle = *model.volumes[1].muscle;
  EXPECT_EQ(muscle.fibres, MuscleSpec::FibreField::Harmonic);
  EXPECT_EQ(muscle.origin, "box:0,0,0,1,1,1");
  EXPECT_EQ(muscle.insertion, "mesh:" + (model.file.parent_path() / "muscle.obj").string() + ",0.25");
  EXPECT_TRUE(muscle.nurbs.empty());
}

TEST(ModelDescription, BoundaryErrorsNameTheKey) {
  struct Case {
    std::string from, to, expected;
  };
  const Case cases[] = {
      {"surface: muscle, kind: sliding", "surface: skull, kind: sliding",
       "boundary.surfaces[0].surface: no surface named 'skull'"},
      {"kind: sliding", "kind: glued", "boundary.surfaces[0].kind: unknown kind 'glued'"},
      {"placement: internal", "placement: inside", "boundary.surfaces[1].placement: unknown placement 'inside'"},
      {"max_angle: 60", "max_angle: 180", "boundary.surfaces[0].max_angle: must lie in (0, 180) degrees, got 180"},
      {"max_angle: 60", "max_angle: 0", "must lie in (0, 180) degrees, got 0"},
      {"placement: internal}", "placement: internal, max_angle: 30}", "only external surfaces have an angle threshold"},
      {"surface: skin, kind: rigid", "surface: muscle, kind: rigid",
       "boundary.surfaces[1].surface: surface 'muscle' restricts twice"},
      {"name: jaw", "name: edges", "boundary.rigid_regions[1].name: duplicate rigid region name 'edges'"},
      {"max: [1, 1, 1]", "max: [1, 0, 1]", "boundary.rigid_regions[1].box: min[1] = 0 must be below max[1] = 0"},
      {"{name: core, surface: muscle}", "{name: core}",
       "boundary.rigid_regions[2]: give exactly one of box, outside_box, surface"},
      {"stiffness: 2}", "stiffness: 0}", "boundary.elastic_anchors[1].stiffness: must be a positive traction"},
      {"stiffness: 2}", "stiffness: -1}", "boundary.elastic_anchors[1].stiffness: must be a positive traction"},
      {"stiffness: 2}", "}", "boundary.elastic_anchors[1].stiffness: missing"},
      {"name: neck", "name: scalp", "boundary.elastic_anchors[1].name: duplicate elastic anchor name 'scalp'"},
      {"{name: scalp, box: {min: [0, 0, 3.5], max: [4, 4, 5]}", "{name: scalp, surface: muscle",
       "boundary.elastic_anchors[0].surface: an elastic anchor takes a box or outside_box, not a surface"},
      {"{name: scalp, box: {min: [0, 0, 3.5], max: [4, 4, 5]},", "{name: scalp,",
       "boundary.elastic_anchors[0]: give box or outside_box"},
      {"stiffness: 0.0047}", "stiffness: 0.0047, inside: winding}", "boundary.elastic_anchors[0].inside: unknown key"},
      {"visual_surfaces: [skin, muscle]", "visual_surfaces: [face]", "visual_surfaces[0]: no surface named 'face'"},
      {"visual_surfaces: [skin, muscle]", "visual_surfaces: []", "visual_surfaces: expected a non-empty list"},
  };
  for (const Case& c : cases) {
    const std::string message = loadError(replaced(std::string(kValidModel) + kBoundarySection, c.from, c.to));
    EXPECT_NE(message.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in: " << message;
  }
}

TEST(ModelDescription, ANewMaterialWithoutYoungsModulusOrPoissonRatioIsRefusedWhereABuiltInOneNeedsNeither) {
  // `fat` is no Table 1 material: each field left out is an error at fat's entry (line 7, column 8).
  for (const char* fields : {"{poisson_ratio: 0.45, density: 0.9e-3}", "{youngs_modulus: 0.02, density: 0.9e-3}",
                             "{density: 0.9e-3}", "{}"}) {
    const std::string message =
        loadError(replaced(kValidModel, "{youngs_modulus: 0.02, poisson_ratio: 0.45, density: 0.9e-3}", fields));
    EXPECT_NE(message.find("model.yaml:7:8: materials.fat: a new material needs youngs_modulus and poisson_ratio"),
              std::string::npos)
        << fields << ": " << message;
  }
  // A built-in name keeps the Table 1 values of the fields it leaves out.
  const ModelDescription model = loadModelDescription(
      modelFolder(replaced(kValidModel, "materials:\n", "materials:\n  tendon: {poisson_ratio: 0.3}\n")));
  EXPECT_DOUBLE_EQ(model.material("tendon").youngsModulus, 24.0);
  EXPECT_DOUBLE_EQ(model.material("tendon").poissonRatio, 0.3);
  EXPECT_DOUBLE_EQ(model.material("dermis").poissonRatio, 0.49);
}

const char* kLayersSection = R"(layers:
  volume: skin
  outer_surface: skin
  epidermis: {material: stratum_corneum, thickness: 0.02}
  layers:
    - {name: dermis, material: dermis, start_depth: 0.02, thickness: 1.8}
    - {name: fat, material: fat, start_depth: 1.82, thickness: 1.0}
)";

/// kValidModel with every optional grid key, the layers and the boundary.
std::string fullModel() {
  return replaced(kValidModel, "  voxel_size: [0.5, 0.5, 1.0]\n",
                  "  voxel_size: [0.5, 0.5, 1.0]\n  samples_per_axis: 4\n  min_inside_fraction: 0.5\n") +
         kLayersSection + kBoundarySection;
}

TEST(ModelDescription, EveryRangeCheckAcceptsItsBoundaryValueAndRefusesJustBeyondNamingTheField) {
  // docs/model-format.md: > 0, ≥ 0, (−1, 0.5), [1, 64], [0, 1) and (0, 180). Each limit that the range
  // includes is accepted and read as given; each value just beyond a limit is refused, naming the key.
  struct Case {
    std::string from;                   // the field as fullModel() gives it
    std::string key;                    // the key its errors name
    std::vector<std::string> accepted;  // values at or just inside the limits
    std::function<double(const ModelDescription&)> read;
    std::vector<std::pair<std::string, std::string>> refused;  // a value and what the error says of it
  };
  const Case cases[] = {
      {"thickness: 0.02}",
       "layers.epidermis.thickness",
       {"1e-9"},
       [](const ModelDescription& m) { return m.layers->epidermis->thickness; },
       {{"0", "must be positive, got 0"}, {"-0.02", "must be positive, got -0.02"}}},
      {"start_depth: 0.02",
       "layers.layers[0].start_depth",
       {"0", "1e-9"},
       [](const ModelDescription& m) { return m.layers->layers[0].startDepth; },
       {{"-1e-9", "must be 0 or more, got -1e-09"}, {"-0.5", "must be 0 or more, got -0.5"}}},
      {"thickness: 1.8}",
       "layers.layers[0].thickness",
       {"1e-9"},
       [](const ModelDescription& m) { return m.layers->layers[0].thickness; },
       {{"0", "must be positive, got 0"}, {"-1.8", "must be positive, got -1.8"}}},
      {"youngs_modulus: 0.02",
       "materials.fat.youngs_modulus",
       {"1e-9"},
       [](const ModelDescription& m) { return m.material("fat").youngsModulus; },
       {{"0", "must be positive, got 0"}}},
      {"poisson_ratio: 0.45",
       "materials.fat.poisson_ratio",
       {"0.4999999", "-0.9999999"},
       [](const ModelDescription& m) { return m.material("fat").poissonRatio; },
       {{"0.5", "must lie in (-1, 0.5)"}, {"-1", "must lie in (-1, 0.5)"}}},
      {"density: 0.9e-3",
       "materials.fat.density",
       {"1e-12"},
       [](const ModelDescription& m) { return m.material("fat").density; },
       {{"0", "must be positive, got 0"}}},
      {"samples_per_axis: 4",
       "grid.samples_per_axis",
       {"1", "64"},
       [](const ModelDescription& m) { return double(m.grid.samplesPerAxis); },
       {{"0", "must lie in [1, 64]"}, {"65", "must lie in [1, 64]"}}},
      {"min_inside_fraction: 0.5",
       "grid.min_inside_fraction",
       {"0", "0.9999999"},
       [](const ModelDescription& m) { return m.grid.minInsideFraction; },
       {{"-1e-9", "must lie in [0, 1)"}, {"1", "must lie in [0, 1)"}}},
      {"max_active_stress: 0.1",
       "volumes[1].muscle.max_active_stress",
       {"1e-9"},
       [](const ModelDescription& m) { return m.volumes[1].muscle->maxActiveStress; },
       {{"0", "must be positive, got 0"}}},
      {"max_angle: 60",
       "boundary.surfaces[0].max_angle",
       {"1e-6", "179.999999"},
       [](const ModelDescription& m) { return m.boundary->restrictions[0].maxAngleDegrees; },
       {{"0", "must lie in (0, 180) degrees, got 0"}, {"180", "must lie in (0, 180) degrees, got 180"}}},
      {"stiffness: 2}",
       "boundary.elastic_anchors[1].stiffness",
       {"1e-9"},
       [](const ModelDescription& m) { return m.boundary->elasticAnchors[1].stiffness; },
       {{"0", "must be a positive traction per displacement, MPa/mm, got 0"}}},
  };
  const std::string model = fullModel();
  for (const Case& c : cases) {
    const std::string name = c.from.substr(0, c.from.find(':') + 2);
    const std::string tail = c.from.back() == '}' ? "}" : "";
    for (const std::string& value : c.accepted) {
      try {
        EXPECT_EQ(c.read(loadModelDescription(modelFolder(replaced(model, c.from, name + value + tail)))),
                  std::stod(value))
            << c.key << " = " << value;
      } catch (const Error& error) {
        ADD_FAILURE() << c.key << " = " << value << " was refused: " << error.what();
      }
    }
    for (const auto& [value, problem] : c.refused) {
      const std::string message = loadError(replaced(model, c.from, name + value + tail));
      EXPECT_NE(message.find(c.key + ": " + problem), std::string::npos) << c.key << " = " << value << ": " << message;
    }
  }
}

/// `count` lines `prefix` + index + `suffix`.
std::string numbered(int count, const std::string& prefix, const std::string& suffix) {
  std::string lines;
  for (int i = 0; i < count; ++i) lines += prefix + std::to_string(i) + suffix + "\n";
  return lines;
}

/// kValidModel with 17 more surfaces s0 … s16 and a boundary of `sliding` sliding surfaces on s0 …, one
/// rigid surface (skin), `regions` rigid regions and `anchors` elastic anchors.
std::string boundaryWith(int sliding, int regions, int anchors) {
  return replaced(kValidModel, "  muscle: muscle.obj\n",
                  "  muscle: muscle.obj\n" + numbered(17, "  s", ": muscle.obj")) +
         "boundary:\n  surfaces:\n" + numbered(sliding, "    - {surface: s", ", kind: sliding, placement: external}") +
         "    - {surface: skin, kind: rigid, placement: external}\n" + "  rigid_regions:\n" +
         numbered(regions, "    - {name: r", ", box: {min: [0, 0, 0], max: [1, 1, 1]}}") + "  elastic_anchors:\n" +
         numbered(anchors, "    - {name: a", ", box: {min: [0, 0, 0], max: [1, 1, 1]}, stiffness: 1}");
}

TEST(ModelDescription, LimitsOf64Layers16SlidingSurfaces31RigidRegionsAnd16AnchorsAcceptTheLimitAndRefuseOneMore) {
  const auto withLayers = [](int count) {
    return std::string(kValidModel) + "layers:\n  volume: skin\n  outer_surface: skin\n  layers:\n" +
           numbered(count, "    - {name: l", ", material: dermis, start_depth: 0, thickness: 1}");
  };
  EXPECT_EQ(loadModelDescription(modelFolder(withLayers(64))).layers->layers.size(), 64u);
  EXPECT_NE(loadError(withLayers(65)).find("model.yaml:21:5: layers.layers: at most 64 layers"), std::string::npos);

  // One limit at a time, the others at 1; the rigid surface does not count among the 16 sliding ones.
  struct Case {
    int sliding, regions, anchors;
    std::string expected;  // empty: accepted
  };
  const Case cases[] = {
      {16, 1, 1, ""}, {17, 1, 1, "boundary.surfaces: at most 16 sliding surfaces"},
      {1, 31, 1, ""}, {1, 32, 1, "boundary.rigid_regions: at most 31 rigid regions"},
      {1, 1, 16, ""}, {1, 1, 17, "boundary.elastic_anchors: at most 16 elastic anchors"},
  };
  for (const Case& c : cases) {
    const std::string model = boundaryWith(c.sliding, c.regions, c.anchors);
    if (!c.expected.empty()) {
      const std::string message = loadError(model);
      EXPECT_NE(message.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in: " << message;
      continue;
    }
    try {
      const BoundarySpec boundary = *loadModelDescription(modelFolder(model)).boundary;
      EXPECT_EQ(boundary.restrictions.size(), std::size_t(c.sliding + 1));
      EXPECT_EQ(boundary.rigidRegions.size(), std::size_t(c.regions));
      EXPECT_EQ(boundary.elasticAnchors.size(), std::size_t(c.anchors));
    } catch (const Error& error) {
      ADD_FAILURE() << c.sliding << " sliding surfaces, " << c.regions << " rigid regions and " << c.anchors
                    << " anchors were refused: " << error.what();
    }
  }
}

TEST(ModelDescription, GridOriginMayLieBelowTheLevelZeroBoundsOrOnThemButNotAbove) {
  // The skin box spans [0, 4]³; voxels 0.5 × 0.5 × 1 mm.
  const Eigen::Vector3d low(0, 0, 0), high(4, 4, 4);
  const auto gridWithOrigin = [](const std::string& origin) {
    return loadModelDescription(modelFolder(replaced(kValidModel, "  voxel_size: [0.5, 0.5, 1.0]\n",
                                                     "  voxel_size: [0.5, 0.5, 1.0]\n  origin: " + origin + "\n")))
        .grid;
  };
  const GridFrame byDefault = placeGrid(low, high, loadModelDescription(modelFolder(kValidModel)).grid);
  EXPECT_EQ(byDefault.origin, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(byDefault.voxels, (std::array<std::int32_t, 3>{8, 8, 4}));
  // Below on x and z, on the bounds on y: ceil((4 + 1) / 0.5) = 10, 8, ceil(4.25 / 1) = 5 voxels.
  const GridSpec below = gridWithOrigin("[-1, 0, -0.25]");
  EXPECT_EQ(*below.origin, (std::array<double, 3>{-1, 0, -0.25}));
  const GridFrame frame = placeGrid(low, high, below);
  EXPECT_EQ(frame.origin, (std::array<double, 3>{-1, 0, -0.25}));
  EXPECT_EQ(frame.voxels, (std::array<std::int32_t, 3>{10, 8, 5}));
  for (int axis = 0; axis < 3; ++axis) {
    std::array<std::string, 3> origin{"0", "0", "0"};
    origin[std::size_t(axis)] = "1e-9";
    const GridSpec above = gridWithOrigin("[" + origin[0] + ", " + origin[1] + ", " + origin[2] + "]");
    try {
      placeGrid(low, high, above);
      ADD_FAILURE() << "an origin above the bounds on axis " << axis << " was accepted";
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find("grid.origin[" + std::to_string(axis) + "] = 1e-09 lies above"),
                std::string::npos)
          << error.what();
    }
  }
  EXPECT_NE(loadError(replaced(kValidModel, "  voxel_size: [0.5, 0.5, 1.0]\n",
                               "  voxel_size: [0.5, 0.5, 1.0]\n  origin: [0, 0]\n"))
                .find("grid.origin: expected a list of 3 numbers"),
            std::string::npos);
}

TEST(ModelDescription, MalformedYamlNamesTheLine) {
  const std::string message = loadError(replaced(kValidModel, "surfaces:\n  skin", "surfaces:\n skin: [\n  skin"));
  EXPECT_NE(message.find("model.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("not valid YAML"), std::string::npos) << message;
}

}  // namespace
}  // namespace hexflesh
