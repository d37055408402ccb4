// hexflesh-assemble end to end on the skin block: model.h5 against the stage tables it was made from
// (read back through the solver's readModel), model.xdmf against model.h5, model.inp's materials and
// rigid nodes, the summary, threads, the stage cache and bad inputs. On a shell around a spherical
// skull: the sliding distances and the sampled field against the sphere, the options, model.inp's
// geometry against the grid, and a model without layers or boundary.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <fmt/core.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "Scratch.h"
#include "TestMeshes.h"
#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/SlidingFieldTable.h"
#include "hexflesh/solver/Solver.h"
#include "hexflesh/solver/SolverModel.h"
#include "hexflesh/solver/SyntheticModels.h"
#include "hexflesh/tables/BindingTable.h"
#include "hexflesh/tables/ElementsTable.h"
#include "solver/SolverTestSupport.h"

namespace hexflesh {
namespace {

using test::runCommand;
using test::stageCommand;

const std::string& kSkinBlock = test::kSkinBlockModel;
constexpr double kSkullTop = -0.2;  // the skull slab's top face (data/small/skin_block/generate.py)

std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Runs the stages `names` on `model` with outputs in `work`, each of which must succeed.
void runStages(const std::vector<std::string>& names, const std::filesystem::path& work, const std::string& model) {
  for (const auto& name : names) {
    const auto run = runCommand(stageCommand(name, work, "", model));
    ASSERT_EQ(run.exitCode, 0) << name << ": " << run.output;
  }
}

/// A fresh folder for the running test with the tables of `work`, without assemble's outputs, to
/// assemble (and break) without touching the shared ones.
std::filesystem::path copyOfTables(const std::filesystem::path& work) {
  const auto folder = test::scratchFolder();
  std::filesystem::copy(work, folder,
                        std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
  for (const char* output : {"model.h5", "model.xdmf", "model.inp", "assemble.manifest.json"})
    std::filesystem::remove(folder / output);
  return folder;
}

/// A per-process folder under the temporary directory: ctest runs each test in a process of its own,
/// in parallel, and each process makes its own tables.
std::filesystem::path processFolder(const std::string& suite) {
  const auto folder =
      std::filesystem::temp_directory_path() / "hexflesh-tests" / (suite + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

/// A node's rest position computed from the grid frame: origin + (i, j, k) ∘ voxel size.
std::array<double, 3> restPosition(const GridFrame& frame, const std::array<std::int32_t, 3>& ijk) {
  return {frame.origin[0] + ijk[0] * frame.voxelSize[0], frame.origin[1] + ijk[1] * frame.voxelSize[1],
          frame.origin[2] + ijk[2] * frame.voxelSize[2]};
}

/// The field's trilinear value at `p` (solver::testing::fieldValue), whose eight samples must all be
/// stored (none the background of a missing brick).
double interpolate(const solver::SlidingSurfaceField& field, const std::array<double, 3>& p) {
  std::array<std::int32_t, 3> cell{};
  for (int a = 0; a < 3; ++a) cell[a] = std::int32_t(std::floor((p[a] - field.origin[a]) / field.spacing[a]));
  for (int c = 0; c < 8; ++c) {
    const std::array<std::int32_t, 3> sample{cell[0] + (c & 1), cell[1] + ((c >> 1) & 1), cell[2] + ((c >> 2) & 1)};
    const auto brick = [&](int a) { return sample[a] - ((sample[a] % 8) + 8) % 8; };
    EXPECT_NE(std::find(field.brickOrigin.begin(), field.brickOrigin.end(),
                        std::array<std::int32_t, 3>{brick(0), brick(1), brick(2)}),
              field.brickOrigin.end())
        << "sample " << sample[0] << " " << sample[1] << " " << sample[2] << " around " << p[0] << " " << p[1] << " "
        << p[2] << " is in no brick";
  }
  return solver::testing::fieldValue(field, p);
}

/// The bounds (lowest, highest corner, mm) of `model`'s sliding nodes' rest positions, computed from the
/// grid frame (restPosition).
std::pair<std::array<double, 3>, std::array<double, 3>> slidingNodeBounds(const solver::SolverModel& model) {
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t n = 0; n < model.nodeCount(); ++n)
    if (model.nodeKind[n] == solver::NodeKindCode::Sliding) {
      const auto p = restPosition(model.frame, model.nodeIjk[n]);
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    }
  return {lo, hi};
}

/// The `distance` grid of a boundary stage's level set.
openvdb::FloatGrid::Ptr readLevelSet(const std::filesystem::path& path) {
  openvdb::initialize();
  openvdb::io::File file(path.string());
  file.open();
  auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("distance"));
  file.close();
  return grid;
}

/// `model` with the sliding field of model.h5's format version 2: the level set at `vdb` resampled
/// trilinearly by OpenVDB at half a voxel edge over the sliding nodes' bounds grown by 3 edges, every
/// sample stored; each sliding node keeping that field's value at its rest position.
solver::SolverModel withDenseSlidingField(solver::SolverModel model, const std::filesystem::path& vdb) {
  const openvdb::FloatGrid::Ptr grid = readLevelSet(vdb);
  const double edge = model.frame.voxelSize[0], spacing = edge / 2, margin = 3 * edge;
  const auto [lo, hi] = slidingNodeBounds(model);
  std::array<double, 3> origin{};
  std::array<std::int32_t, 3> counts{};
  for (int a = 0; a < 3; ++a) {
    origin[a] = lo[a] - margin;
    counts[a] = std::max(2, int(std::ceil((hi[a] + margin - origin[a]) / spacing - 1e-9)) + 1);
  }
  const openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(*grid);
  const std::string name = model.slidingSurfaces.at(0).name;
  model.slidingSurfaces = {solver::sampleDistanceField(
      name, origin, {spacing, spacing, spacing}, counts,
      [&](double x, double y, double z) { return double(sampler.wsSample(openvdb::Vec3d(x, y, z))); })};
  const solver::SlidingFieldTable table = solver::buildSlidingFieldTable(model.slidingSurfaces[0]);
  for (std::size_t n = 0; n < model.nodeCount(); ++n)
    if (model.nodeKind[n] == solver::NodeKindCode::Sliding)
      model.slidingDistance[n] = solver::restDistance(model.slidingSurfaces[0], table, model.nodePosition(n));
  return model;
}

/// Runs 1,000 steps of `scenario` on `sparse` and on `dense` (the same model but for its sliding field)
/// on the CPU and expects every sliding node within 1e-5 mm of where the other puts it, after sliding
/// at least `minSlide` mm along its surface somewhere.
void expectSameSlidingPositions(const solver::SolverModel& sparse, const solver::SolverModel& dense,
                                const solver::Scenario& scenario, double minSlide) {
  solver::Solver a(sparse, scenario, solver::BackendKind::Cpu), b(dense, scenario, solver::BackendKind::Cpu);
  a.advance(1000);
  b.advance(1000);
  const auto ua = a.displacements(), ub = b.displacements();
  double largest = 0, slide = 0;
  std::int64_t sliding = 0;
  for (std::size_t n = 0; n < sparse.nodeCount(); ++n) {
    if (sparse.nodeKind[n] != solver::NodeKindCode::Sliding) continue;
    ++sliding;
    double gap = 0, moved = 0;
    for (int axis = 0; axis < 3; ++axis) {
      gap += (double(ua[n][axis]) - ub[n][axis]) * (double(ua[n][axis]) - ub[n][axis]);
      moved += double(ua[n][axis]) * ua[n][axis];
    }
    largest = std::max(largest, std::sqrt(gap));
    slide = std::max(slide, std::sqrt(moved));
  }
  EXPECT_GT(sliding, 500);
  EXPECT_GT(slide, minSlide) << "the sliding nodes should have moved";
  EXPECT_LE(largest, 1e-5) << "sliding nodes apart after 1,000 steps; they moved up to " << slide << " mm";
  std::cout << "[          ] " << sliding << " sliding nodes, moved up to " << slide
            << " mm, sparse and dense apart by " << largest << " mm\n";
}

/// The skin block through every earlier stage once.
class AssembleSkinBlock : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    work_ = processFolder("AssembleSkinBlock");
    runStages({"voxelise", "layers", "fibres", "boundary", "bind"}, work_, kSkinBlock);
  }
  static std::filesystem::path copyOfTables() { return hexflesh::copyOfTables(work_); }
  static void TearDownTestSuite() { std::filesystem::remove_all(work_); }
  static std::filesystem::path work_;
};
std::filesystem::path AssembleSkinBlock::work_;

TEST_F(AssembleSkinBlock, ModelH5CarriesTheStageTablesExactly) {
  const auto work = copyOfTables();
  const auto run = runCommand(stageCommand("assemble", work));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const solver::SolverModel model = solver::readModel(work / "model.h5");
  const VoxelModel voxels = readVoxelModel(work / "elements.h5");
  ASSERT_EQ(model.elementCount(), 129600u);
  ASSERT_EQ(model.nodeCount(), 146410u);
  EXPECT_EQ(model.frame.voxels, voxels.frame.voxels);
  EXPECT_EQ(model.frame.samplesPerAxis, 4);
  EXPECT_EQ(model.nodeIjk, voxels.nodeIndex);
  EXPECT_EQ(model.elementNodes, voxels.elements.nodes);

  const TableFile materials(work / "materials.h5", TableFile::Mode::Read);
  EXPECT_EQ(model.mu, materials.read<double>("elements/shear_modulus"));
  EXPECT_EQ(model.kappa, materials.read<double>("elements/bulk_modulus"));
  EXPECT_EQ(model.density, materials.read<double>("elements/density"));

  // Every (element, muscle) pair of fibres.h5 with a direction, with its weight and direction rounded to
  // float32, as model.h5 stores them (docs/solver.md).
  const TableFile fibres(work / "fibres.h5", TableFile::Mode::Read);
  ASSERT_EQ(model.muscles.size(), 1u);
  EXPECT_EQ(model.muscles[0].name, "muscle");
  EXPECT_EQ(model.muscles[0].maxStress, 0.1);
  const auto element = fibres.read<std::int32_t>("muscles/muscle/element");
  const auto weight = fibres.read<double>("muscles/muscle/weight");
  const auto direction = fibres.read<double>("muscles/muscle/direction");
  const auto source = fibres.read<std::uint8_t>("muscles/muscle/source");
  std::size_t f = 0;
  for (std::size_t k = 0; k < element.size(); ++k) {
    if (source[k] == 2) continue;
    ASSERT_LT(f, model.fibres.size());
    EXPECT_EQ(model.fibres[f].element, element[k]);
    EXPECT_EQ(model.fibres[f].muscle, 0);
    EXPECT_EQ(model.fibres[f].weight, double(float(weight[k])));
    for (int a = 0; a < 3; ++a) EXPECT_EQ(model.fibres[f].direction[a], double(float(direction[3 * k + a])));
    ++f;
  }
  EXPECT_EQ(f, model.fibres.size());
  EXPECT_GT(f, 1000u);

  // Boundary: kinds, the rigid group of the edges, the sliding distances, and the skull's samples.
  const TableFile boundary(work / "boundary.h5", TableFile::Mode::Read);
  const auto kind = boundary.read<std::uint8_t>("nodes/kind");
  const auto distance = boundary.read<double>("nodes/signed_distance");
  ASSERT_EQ(model.rigidGroupNames, std::vector<std::string>{"edges"});
  ASSERT_EQ(model.slidingSurfaces.size(), 1u);
  EXPECT_EQ(model.slidingSurfaces[0].name, "skull");
  std::int64_t rigid = 0, sliding = 0;
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    ASSERT_EQ(std::uint8_t(model.nodeKind[n]), kind[n]) << "node " << n;
    EXPECT_EQ(model.rigidGroup[n], kind[n] == 1 ? 0 : -1);
    EXPECT_EQ(model.slidingSurface[n], kind[n] == 2 ? 0 : -1);
    // A sliding node keeps the field's value at its rest position (docs/assemble.md), which on this plane
    // is boundary.h5's exact distance to float precision (checked below).
    if (kind[n] == 2)
      EXPECT_NEAR(model.slidingDistance[n], interpolate(model.slidingSurfaces[0], model.nodePosition(n)), 1e-5);
    else
      EXPECT_EQ(model.slidingDistance[n], 0.0);
    rigid += kind[n] == 1;
    sliding += kind[n] == 2;
  }
  EXPECT_EQ(rigid, 121 * 4 * 10 - 4 * 10);  // the four side faces, 10 node layers
  EXPECT_GT(sliding, 100 * 100);            // the bottom face under the skull's top
  // The field's samples are boundary.h5's level-set voxels (centres at origin + (i + ½) h, h = 0.5 mm),
  // each the exact distance to the skull's top face z = −0.2, or the band's background where the level
  // set has no value; samples within 1.5 mm of the sliding nodes' bounds and of the plane all have one.
  const solver::SlidingSurfaceField& skull = model.slidingSurfaces[0];
  EXPECT_DOUBLE_EQ(skull.spacing[0], 0.5);
  for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(skull.origin[a], model.frame.origin[a] + 0.25);
  EXPECT_FLOAT_EQ(skull.background, float(std::sqrt(3.0) * 0.5 + 4 * 0.5));
  const auto [lo, hi] = slidingNodeBounds(model);
  std::int64_t exactSamples = 0;
  for (std::size_t b = 0; b < skull.brickOrigin.size(); ++b)
    for (int v = 0; v < 512; ++v) {
      const std::array<std::int32_t, 3> sample{skull.brickOrigin[b][0] + v / 64, skull.brickOrigin[b][1] + v / 8 % 8,
                                               skull.brickOrigin[b][2] + v % 8};
      std::array<double, 3> x{};
      bool nearNodes = true;
      for (int a = 0; a < 3; ++a) {
        x[a] = skull.origin[a] + sample[a] * skull.spacing[a];
        nearNodes = nearNodes && x[a] >= lo[a] - 1.5 && x[a] <= hi[a] + 1.5;
      }
      const float value = skull.values[b * 512 + std::size_t(v)];
      if (nearNodes && std::abs(x[2] - kSkullTop) < 1.5) {
        ASSERT_NEAR(value, x[2] - kSkullTop, 1e-5) << "sample " << sample[0] << " " << sample[1] << " " << sample[2];
        ++exactSamples;
      } else {  // farther: the distance to another face of the skull slab, or the background
        ASSERT_LE(std::abs(value), skull.background) << "sample " << sample[0] << " " << sample[1] << " " << sample[2];
      }
    }
  EXPECT_GT(exactSamples, 100 * 100 * 6);  // six planes of samples under the sliding nodes
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    if (kind[n] != 2) continue;
    EXPECT_NEAR(distance[n], model.nodePosition(n)[2] - kSkullTop, 1e-6);  // float mesh coordinates
  }

  // Bindings: binding.h5's surfaces exactly.
  const Binding binding = readBinding(work / "binding.h5");
  ASSERT_EQ(model.boundSurfaces.size(), binding.surfaces.size());
  ASSERT_EQ(model.boundSurfaces[0].name, "skin_top");
  EXPECT_EQ(model.boundSurfaces[0].element, binding.surfaces[0].element);
  EXPECT_EQ(model.boundSurfaces[0].weights, binding.surfaces[0].weights);
  EXPECT_EQ(model.boundSurfaces[0].triangles, binding.surfaces[0].mesh.triangles);

  // Provenance: the stage keys are the input hashes of the tables it read.
  const TableFile h5(work / "model.h5", TableFile::Mode::Read);
  EXPECT_EQ(h5.stringAttribute("/", "layers_input_hash"), materials.stringAttribute("/", "input_hash"));
  EXPECT_EQ(h5.stringAttribute("/", "fibres_input_hash"), fibres.stringAttribute("/", "input_hash"));
  const TableFile elementsFile(work / "elements.h5", TableFile::Mode::Read);
  EXPECT_EQ(h5.stringAttribute("/", "voxelise_input_hash"), elementsFile.stringAttribute("/", "input_hash"));
  EXPECT_EQ(h5.stringAttribute("/", "stage"), "assemble");
  EXPECT_EQ(model.inputHash, h5.stringAttribute("/", "input_hash"));
  const auto manifest = nlohmann::json::parse(readText(work / "assemble.manifest.json"));
  EXPECT_EQ(manifest["key"], model.inputHash);
  const auto weights = materials.read<double>("elements/material_weights");
  EXPECT_EQ(h5.read<float>("display/elements/material_weights"), std::vector<float>(weights.begin(), weights.end()));
}

TEST_F(AssembleSkinBlock, XdmfNamesOnlyDatasetsOfModelH5WithTheirShapes) {
  const auto work = copyOfTables();
  ASSERT_EQ(runCommand(stageCommand("assemble", work)).exitCode, 0);
  // An XML parser lists every data item: functions as "function expression dims", HDF ones as
  // "hdf path dims type precision", hyperslabs as "slab dims start stride count" followed by their HDF item.
  const std::string script =
      "import sys, xml.etree.ElementTree as E\n"
      "root = E.parse(sys.argv[1]).getroot()\n"
      "grid = root.find('Domain/Grid')\n"
      "print('topology', grid.find('Topology').get('TopologyType'), grid.find('Topology').get('NumberOfElements'))\n"
      "print('geometry', grid.find('Geometry').get('GeometryType'))\n"
      "for a in grid.iter('Attribute'): print('attribute', a.get('Center'), a.get('AttributeType'), "
      "a.get('Name').replace(' ', '_'))\n"
      "for d in grid.iter('DataItem'):\n"
      "  if d.get('ItemType') == 'Function':\n"
      "    print('function', d.get('Function').replace(' ', ''), d.get('Dimensions'))\n"
      "  elif d.get('ItemType') == 'HyperSlab':\n"
      "    v = d.find('DataItem').text.split()\n"
      "    print('slab', d.get('Dimensions').replace(' ', 'x'), *v)\n"
      "  elif d.get('Format') == 'HDF':\n"
      "    f, p = d.text.strip().split(':')\n"
      "    print('hdf', f, p, d.get('Dimensions').replace(' ', 'x'), d.get('NumberType'), d.get('Precision'))\n";
  test::writeText(work / "list.py", script);
  const auto listing = runCommand("python3 " + (work / "list.py").string() + " " + (work / "model.xdmf").string());
  ASSERT_EQ(listing.exitCode, 0) << "python3 with xml.etree is needed to parse model.xdmf: " << listing.output;

  const TableFile h5(work / "model.h5", TableFile::Mode::Read);
  const solver::SolverModel model = solver::readModel(work / "model.h5");
  const auto dims = [](const std::vector<std::uint64_t>& shape) {
    std::string out;
    for (const auto d : shape) out += (out.empty() ? "" : "x") + std::to_string(d);
    return out;
  };
  std::istringstream lines(listing.output);
  std::string word;
  int hdf = 0, slabs = 0, functions = 0, cellAttributes = 0, pointAttributes = 0;
  std::vector<std::uint64_t> slab;  // rows, column of the table it selects from
  std::map<std::string, int> names;
  while (lines >> word) {
    if (word == "topology") {
      std::string type, count;
      lines >> type >> count;
      EXPECT_EQ(type, "Hexahedron");
      EXPECT_EQ(count, "129600");
    } else if (word == "geometry") {
      std::string type;
      lines >> type;
      EXPECT_EQ(type, "X_Y_Z");
    } else if (word == "attribute") {
      std::string centre, type, name;
      lines >> centre >> type >> name;
      (centre == "Cell" ? cellAttributes : pointAttributes) += 1;
      EXPECT_EQ(++names[name], 1) << name << " named twice";
    } else if (word == "function") {
      // Node positions from the grid indices: axis a is origin_a + ijk_a · voxelSize_a.
      std::string expression, rows;
      lines >> expression >> rows;
      const int axis = functions++;
      ASSERT_LT(axis, 3);
      // Plain decimals that give back the model's doubles: an exponent need not parse in ParaView.
      ASSERT_EQ(expression.rfind("$0*", 0), 0u) << expression;
      const auto sign = expression.find_first_of("+-", 3);
      ASSERT_NE(sign, std::string::npos) << expression;
      EXPECT_EQ(expression.find_first_of("eE"), std::string::npos) << expression;
      EXPECT_EQ(std::stod(expression.substr(3, sign - 3)), model.frame.voxelSize[axis]) << expression;
      EXPECT_EQ(std::stod(expression.substr(sign)), model.frame.origin[axis]) << expression;
      EXPECT_EQ(rows, std::to_string(model.nodeCount()));
    } else if (word == "slab") {
      std::string shape;
      std::uint64_t v[6];
      lines >> shape >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5];
      EXPECT_EQ(shape, std::to_string(v[4]) + "x1");
      EXPECT_EQ(v[0], 0u);
      EXPECT_EQ(v[5], 1u);
      slab = {v[4], v[1]};
      ++slabs;
    } else if (word == "hdf") {
      std::string file, path, shape, type, precision;
      lines >> file >> path >> shape >> type >> precision;
      EXPECT_EQ(file, "model.h5");
      ASSERT_TRUE(h5.exists(path)) << path;
      EXPECT_EQ(shape, dims(h5.shape(path))) << path;
      // The stored type is the declared one (TableFile::read refuses any other), but for the grid
      // indices of the node positions: declared double, so that the functions compute in double.
      if (path == "/nodes/ijk") {
        EXPECT_EQ(type + precision, "Float8");
        EXPECT_NO_THROW(h5.read<std::int32_t>(path)) << path;
      } else if (type == "Float" && precision == "8")
        EXPECT_NO_THROW(h5.read<double>(path)) << path;
      else if (type == "Float" && precision == "4")
        EXPECT_NO_THROW(h5.read<float>(path)) << path;
      else if (type == "Int" && precision == "4")
        EXPECT_NO_THROW(h5.read<std::int32_t>(path)) << path;
      else if (type == "UChar" && precision == "1")
        EXPECT_NO_THROW(h5.read<std::uint8_t>(path)) << path;
      else
        ADD_FAILURE() << path << ": unexpected type " << type << " " << precision;
      if (!slab.empty()) {
        EXPECT_EQ(slab[0], h5.shape(path).at(0)) << path;
        EXPECT_LT(slab[1], h5.shape(path).at(1)) << path;
        slab.clear();
      }
      ++hdf;
    }
  }
  EXPECT_EQ(functions, 3);
  EXPECT_EQ(names.count("mu"), 1u);
  EXPECT_EQ(names.count("fibre_direction"), 1u);
  EXPECT_EQ(names.count("layer_weight:dermis"), 1u);
  EXPECT_EQ(names.count("dominant_muscle"), 1u);
  EXPECT_EQ(names.count("muscle_weight"), 1u);
  EXPECT_EQ(names.count("node_kind"), 1u);
  // Table 1's five materials and one layer are columns of the material weights, the three axes of the
  // geometry columns of /nodes/ijk.
  EXPECT_EQ(slabs, 5 + 1 + 3);
  EXPECT_EQ(pointAttributes, 5);
  EXPECT_EQ(hdf, 1 + 3 + cellAttributes + pointAttributes);
}

TEST_F(AssembleSkinBlock, SparseFieldMovesSlidingNodesAsTheDenseBoxOfVersionTwoDid) {
  const auto work = copyOfTables();
  ASSERT_EQ(runCommand(stageCommand("assemble", work)).exitCode, 0);
  const solver::SolverModel sparse = solver::readModel(work / "model.h5");
  solver::Scenario scenario;
  scenario.activations["muscle"] = {{0.0}, {{1.0, 0.0, 0.0}}};  // the bottom layer contracts along x
  scenario.gravity = {0.0, 0.0, -9.81e-3};
  expectSameSlidingPositions(sparse, withDenseSlidingField(sparse, work / "skull.sdf.vdb"), scenario, 0.002);
}

TEST_F(AssembleSkinBlock, ParaViewsXdmfReaderOpensTheModelWithEveryNodeAtItsGridPosition) {
  if (runCommand("command -v pvpython").exitCode != 0)
    GTEST_SKIP() << "pvpython is not installed (Debian's python3-paraview; scripts/install-deps.sh leaves it out "
                    "because it conflicts with libvtk9-dev, which hexflesh-report builds against)";
  const auto work = copyOfTables();
  ASSERT_EQ(runCommand(stageCommand("assemble", work)).exitCode, 0);
  // ParaView's XDMF Reader writes what it read: counts, array names, every point and cell 0's corners.
  const std::string script =
      "import sys\n"
      "from paraview.simple import XDMFReader\n"
      "from paraview import servermanager\n"
      "from vtkmodules.util.numpy_support import vtk_to_numpy\n"
      "reader = XDMFReader(FileNames=[sys.argv[1]])\n"
      "reader.UpdatePipeline()\n"
      "grid = servermanager.Fetch(reader)\n"
      "print('counts', grid.GetNumberOfCells(), grid.GetNumberOfPoints())\n"
      "cells, points = grid.GetCellData(), grid.GetPointData()\n"
      "print('cell', *[cells.GetArrayName(i) for i in range(cells.GetNumberOfArrays())])\n"
      "print('point', *[points.GetArrayName(i) for i in range(points.GetNumberOfArrays())])\n"
      "ids = grid.GetCell(0).GetPointIds()\n"
      "print('corners', *[ids.GetId(i) for i in range(ids.GetNumberOfIds())])\n"
      "vtk_to_numpy(grid.GetPoints().GetData()).astype('<f8').tofile(sys.argv[2])\n"
      "vtk_to_numpy(cells.GetArray('dominant_material')).astype('<i4').tofile(sys.argv[3])\n";
  test::writeText(work / "open.py", script);
  const auto run =
      runCommand(fmt::format("pvpython {} {} {} {}", (work / "open.py").string(), (work / "model.xdmf").string(),
                             (work / "points.f8").string(), (work / "dominant.i4").string()));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const solver::SolverModel model = solver::readModel(work / "model.h5");
  std::istringstream lines(run.output.substr(run.output.find("counts")));
  std::string word, line;
  std::size_t cells = 0, points = 0;
  lines >> word >> cells >> points;
  EXPECT_EQ(cells, model.elementCount());
  EXPECT_EQ(points, model.nodeCount());
  std::getline(lines, line);
  std::getline(lines, line);
  for (const char* name : {"mu", "kappa", "density", "dominant_material", "epidermis_type", "material_weight:dermis",
                           "layer_weight:dermis", "dominant_muscle", "muscle_weight", "fibre_direction"})
    EXPECT_NE((line + " ").find(std::string(" ") + name + " "), std::string::npos) << name << " not in" << line;
  std::getline(lines, line);
  EXPECT_NE(line.find("sliding_distance"), std::string::npos) << line;
  lines >> word;
  EXPECT_EQ(word, "corners");
  for (int c = 0; c < 8; ++c) {
    std::int64_t id = -1;
    lines >> id;
    EXPECT_EQ(id, model.elementNodes[0][c]) << "corner " << c;
  }
  std::ifstream pointFile(work / "points.f8", std::ios::binary);
  std::vector<double> xyz(3 * model.nodeCount());
  pointFile.read(reinterpret_cast<char*>(xyz.data()), std::streamsize(xyz.size() * sizeof(double)));
  ASSERT_TRUE(pointFile) << "ParaView wrote fewer points than the model has";
  double worst = 0;
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto expected = restPosition(model.frame, model.nodeIjk[n]);
    for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(xyz[3 * n + a] - expected[a]));
  }
  EXPECT_LE(worst, 1e-12) << "node positions ParaView computed from the grid indices";
  std::ifstream dominantFile(work / "dominant.i4", std::ios::binary);
  std::vector<std::int32_t> dominant(model.elementCount());
  dominantFile.read(reinterpret_cast<char*>(dominant.data()), std::streamsize(dominant.size() * sizeof(std::int32_t)));
  EXPECT_EQ(
      dominant,
      TableFile(work / "model.h5", TableFile::Mode::Read).read<std::int32_t>("display/elements/dominant_material"));
}

/// model.inp read back: element → material parameters, and the node sets.
struct Deck {
  std::map<std::string, std::vector<int>> sets;           // *ELSET and *NSET ids by name
  std::map<std::string, std::array<double, 3>> material;  // C10, D1, density
  std::map<std::string, std::string> section;             // element set → material
  std::vector<int> nodeIds, elementIds;                   // in file order
  std::vector<std::array<double, 3>> nodes;               // *NODE positions
  std::vector<std::array<int, 8>> elements;               // C3D8R corner node ids
  std::vector<std::string> boundary;
  std::string dload;
  bool step = false;  // a line *STEP
};

Deck readDeck(const std::filesystem::path& path) {
  std::ifstream in(path);
  Deck deck;
  std::string line, keyword, name;
  std::vector<int>* set = nullptr;
  bool hexahedra = false;
  while (std::getline(in, line)) {
    if (line.rfind("**", 0) == 0) continue;
    if (line[0] == '*') {
      keyword = line.substr(0, line.find(','));
      set = nullptr;
      hexahedra = line.find("TYPE=C3D8R") != std::string::npos;
      deck.step = deck.step || keyword == "*STEP";
      const auto at = [&](const std::string& key) {
        const std::size_t p = line.find(key + "=");
        return p == std::string::npos ? std::string()
                                      : line.substr(p + key.size() + 1, line.find(',', p) - p - key.size() - 1);
      };
      if (keyword == "*ELSET") set = &deck.sets[at("ELSET")];
      if (keyword == "*NSET") set = &deck.sets[at("NSET")];
      if (keyword == "*MATERIAL") name = at("NAME");
      if (keyword == "*SOLID SECTION") deck.section[at("ELSET")] = at("MATERIAL");
      continue;
    }
    std::istringstream fields(line);
    char comma;
    if (keyword == "*NODE") {
      auto& p = deck.nodes.emplace_back();
      fields >> deck.nodeIds.emplace_back() >> comma >> p[0] >> comma >> p[1] >> comma >> p[2];
    }
    if (keyword == "*ELEMENT" && hexahedra) {
      auto& corners = deck.elements.emplace_back();
      fields >> deck.elementIds.emplace_back();
      for (int& corner : corners) fields >> comma >> corner;
    }
    if (set) {
      std::istringstream ids(line);
      for (std::string id; std::getline(ids, id, ',');)
        if (id.find_first_not_of(' ') != std::string::npos) set->push_back(std::stoi(id));
    }
    if (keyword == "*HYPERELASTIC")
      std::sscanf(line.c_str(), "%lf, %lf", &deck.material[name][0], &deck.material[name][1]);
    if (keyword == "*DENSITY") deck.material[name][2] = std::stod(line);
    if (keyword == "*BOUNDARY") deck.boundary.push_back(line);
    if (keyword == "*DLOAD") deck.dload = line;
  }
  return deck;
}

/// Expects the deck's nodes and hexahedra to be those of elements.h5, computed from the grid frame and
/// the grid indices alone: node n is n + 1 at origin + (i, j, k) ∘ voxel size (printed with round-trip
/// digits), element e is e + 1 and its corners are its voxel's in VTK / C3D8 order (the bottom face
/// counter-clockwise seen from above, then the top face).
void expectDeckGeometryIsTheGrids(const Deck& deck, const VoxelModel& voxels) {
  ASSERT_EQ(deck.nodes.size(), voxels.nodeIndex.size());
  ASSERT_EQ(deck.elements.size(), voxels.elements.voxel.size());
  for (std::size_t n = 0; n < deck.nodes.size(); ++n) {
    ASSERT_EQ(deck.nodeIds[n], int(n) + 1);
    const auto p = restPosition(voxels.frame, voxels.nodeIndex[n]);
    for (int a = 0; a < 3; ++a) ASSERT_NEAR(deck.nodes[n][a], p[a], 1e-12) << "node " << n + 1;
  }
  const int corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (std::size_t e = 0; e < deck.elements.size(); ++e) {
    ASSERT_EQ(deck.elementIds[e], int(e) + 1);
    const auto& voxel = voxels.voxels.index[std::size_t(voxels.elements.voxel[e])];
    for (int c = 0; c < 8; ++c) {
      const int id = deck.elements[e][c];
      ASSERT_GE(id, 1);
      ASSERT_LE(std::size_t(id), deck.nodes.size());
      for (int a = 0; a < 3; ++a)
        ASSERT_EQ(voxels.nodeIndex[std::size_t(id - 1)][a], voxel[a] + corner[c][a])
            << "element " << e + 1 << " corner " << c;
    }
  }
}

TEST_F(AssembleSkinBlock, InpHasTheGridsHexahedraEveryElementsNeoHookeanParametersAndTheRigidNodes) {
  const auto work = copyOfTables();
  ASSERT_EQ(runCommand(stageCommand("assemble", work)).exitCode, 0);
  const solver::SolverModel model = solver::readModel(work / "model.h5");
  const Deck deck = readDeck(work / "model.inp");
  EXPECT_EQ(deck.nodes.size(), 146410u);
  EXPECT_EQ(deck.elements.size(), 129600u);
  expectDeckGeometryIsTheGrids(deck, readVoxelModel(work / "elements.h5"));
  std::vector<int> covered(model.elementCount(), 0);
  for (const auto& [set, material] : deck.section) {
    const auto& p = deck.material.at(material);
    for (const int id : deck.sets.at(set)) {
      const std::size_t e = std::size_t(id - 1);
      ++covered[e];
      // Shortest round-trip printing: the deck's numbers are the model's to the last bit.
      ASSERT_EQ(p[0], model.mu[e] / 2) << "element " << id;
      ASSERT_EQ(p[1], 2 / model.kappa[e]) << "element " << id;
      ASSERT_EQ(p[2], model.density[e]) << "element " << id;
    }
  }
  EXPECT_EQ(std::count(covered.begin(), covered.end(), 1), std::ptrdiff_t(model.elementCount()));
  std::vector<int> rigid;
  for (std::size_t n = 0; n < model.nodeCount(); ++n)
    if (model.nodeKind[n] == solver::NodeKindCode::Rigid) rigid.push_back(int(n) + 1);
  EXPECT_EQ(deck.sets.at("RIGID_edges"), rigid);
  EXPECT_EQ(deck.sets.at("SLIDING_skull").size(), 119u * 119u);
  EXPECT_EQ(deck.boundary, std::vector<std::string>{"RIGID_edges, 1, 3"});
  EXPECT_EQ(deck.dload, "EALL, GRAV, 0.00981, 0, 0, -1");
  // Dominant-material sets cover the elements once: the dermis, the hypodermis and the muscle (the
  // stratum corneum's 0.04 share dominates no element).
  std::size_t dominant = 0;
  std::vector<std::string> dominantSets;
  for (const auto& [name, ids] : deck.sets)
    if (name.rfind("M_", 0) == 0) {
      dominantSets.push_back(name);
      dominant += ids.size();
    }
  EXPECT_EQ(dominantSets, (std::vector<std::string>{"M_dermis", "M_hypodermis", "M_muscle"}));
  EXPECT_EQ(dominant, model.elementCount());
}

TEST_F(AssembleSkinBlock, SummaryHasTable2AndEveryStage) {
  const auto work = copyOfTables();
  const auto run = runCommand(stageCommand("assemble", work));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const auto summary = nlohmann::json::parse(readText(work / "summary.json"));
  EXPECT_EQ(summary["nodes"], 146410);
  EXPECT_EQ(summary["elements"], 129600);
  EXPECT_EQ(summary["samples_per_axis"], 4);
  std::vector<std::string> stages;
  for (const auto& row : summary["stages"]) {
    stages.push_back(row["stage"]);
    EXPECT_TRUE(row["report"].get<bool>()) << row;
    EXPECT_GT(row["seconds"].get<double>(), 0.0);
    EXPECT_GT(row["peak_rss_bytes"].get<double>(), 1e6);
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"voxelise", "layers", "fibres", "boundary", "bind", "assemble"}));
  const auto layers = nlohmann::json::parse(readText(work / "layers.report.json"));
  EXPECT_EQ(summary["stages"][1]["seconds"], layers["seconds"]["total"]);
  // The critical step of the stiffest blended element (docs/solver.md): L / c, L = 0.5/√3 mm for a cube
  // of 0.5 mm, c = sqrt((κ + 4μ/3)/ρ), the smallest over the elements (the block has no elastic anchors).
  const solver::SolverModel model = solver::readModel(work / "model.h5");
  ASSERT_TRUE(model.elasticAnchorStiffness.empty());
  double expected = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < model.elementCount(); ++e)
    expected = std::min(
        expected, (0.5 / std::sqrt(3.0)) / std::sqrt((model.kappa[e] + 4.0 * model.mu[e] / 3.0) / model.density[e]));
  EXPECT_NEAR(summary["critical_time_step_ms"].get<double>(), expected, 1e-9 * expected);
  const std::string table = readText(work / "summary.md");
  EXPECT_NE(table.find("| Nodes | 146,410 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| Element size (mm³) | 0.5³ |"), std::string::npos) << table;
  EXPECT_NE(table.find("| Voxel samples | 4³ |"), std::string::npos) << table;
  EXPECT_NE(run.output.find("| Elements | 129,600 |"), std::string::npos) << "printed at the end: " << run.output;
}

TEST_F(AssembleSkinBlock, OneAndTwoThreadsGiveTheSameModel) {
  const auto work = copyOfTables();
  ASSERT_EQ(runCommand(stageCommand("assemble", work, "--threads 1")).exitCode, 0);
  std::filesystem::rename(work / "model.h5", work / "one.h5");
  std::filesystem::rename(work / "model.inp", work / "one.inp");
  ASSERT_EQ(runCommand(stageCommand("assemble", work, "--threads 2 --force")).exitCode, 0);
  const auto diff = runCommand("h5diff " + (work / "one.h5").string() + " " + (work / "model.h5").string());
  EXPECT_EQ(diff.exitCode, 0) << diff.output;
  EXPECT_EQ(readText(work / "one.inp"), readText(work / "model.inp"));
  // Unchanged inputs: the stage cache skips the run.
  const auto again = runCommand(stageCommand("assemble", work));
  EXPECT_EQ(again.exitCode, 0);
  EXPECT_NE(again.output.find("up to date"), std::string::npos) << again.output;
}

/// Runs assemble on `work` and expects it to stop with exit status 1 (an Error caught by runMain, not a
/// crash) and a message holding every one of `words`, writing nothing.
void expectRefused(const std::filesystem::path& work, const std::vector<std::string>& words,
                   const std::string& model = kSkinBlock) {
  const auto run = runCommand(stageCommand("assemble", work, "", model));
  EXPECT_EQ(run.exitCode, 1) << run.output;
  for (const auto& word : words) EXPECT_NE(run.output.find(word), std::string::npos) << word << " in: " << run.output;
  for (const char* output : {"model.h5", "model.xdmf", "model.inp", "assemble.manifest.json", "summary.json"})
    EXPECT_FALSE(std::filesystem::exists(work / output)) << output;
  for (const auto& entry : std::filesystem::directory_iterator(work))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST_F(AssembleSkinBlock, RefusesMissingTablesNamingTheStageToRun) {
  const struct {
    const char* file;
    const char* stage;
  } cases[] = {{"elements.h5", "hexflesh-voxelise"},   {"materials.h5", "hexflesh-layers"},
               {"fibres.h5", "hexflesh-fibres"},       {"boundary.h5", "hexflesh-boundary"},
               {"skull.sdf.vdb", "hexflesh-boundary"}, {"binding.h5", "hexflesh-bind"}};
  for (const auto& c : cases) {
    const auto work = copyOfTables();
    std::filesystem::remove(work / c.file);
    SCOPED_TRACE(c.file);
    expectRefused(work, {c.file, "missing", c.stage});
  }
}

TEST_F(AssembleSkinBlock, RefusesTablesMadeFromOtherInputs) {
  // A thicker dermis changes the layers key: materials.h5 is stale, the other tables are current.
  const auto work = copyOfTables();
  test::copyExample("skin_block", work / "model");
  std::string yaml = readText(work / "model/model.yaml");
  const std::string from = "thickness: 1.8}";
  ASSERT_NE(yaml.find(from), std::string::npos);
  yaml.replace(yaml.find(from), from.size(), "thickness: 1.9}");
  test::writeText(work / "model/model.yaml", yaml);
  expectRefused(work, {"materials.h5", "other inputs", "hexflesh-layers again"}, (work / "model/model.yaml").string());

  // Another angle threshold of the skull: boundary.h5 is stale.
  yaml = readText(work / "model/model.yaml");
  yaml.replace(yaml.find(" thickness: 1.9}"), 16, " thickness: 1.8}");
  const std::string angle = "max_angle: 90";
  ASSERT_NE(yaml.find(angle), std::string::npos);
  yaml.replace(yaml.find(angle), angle.size(), "max_angle: 80");
  test::writeText(work / "model/model.yaml", yaml);
  expectRefused(work, {"boundary.h5", "other inputs", "hexflesh-boundary again"}, (work / "model/model.yaml").string());

  // Another fibres tolerance than the one fibres.h5 was made with.
  const auto run = runCommand(stageCommand("assemble", work, "--fibres-tolerance 1e-5"));
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.output.find("fibres.h5: made from other inputs"), std::string::npos) << run.output;

  // A binding of another surface list than visual_surfaces.
  const auto other = copyOfTables();
  Provenance provenance;
  Binding binding = readBinding(other / "binding.h5", &provenance);
  binding.surfaces.push_back(binding.surfaces.front());
  binding.surfaces.back().mesh.name = "skin_copy";
  writeBinding(other / "binding.h5", binding, provenance);
  expectRefused(other, {"binding.h5", "its bytes differ", "hexflesh-bind again"});
  test::recordOutputsAgain(other, "bind");
  expectRefused(other, {"binding.h5", "skin_copy", "visual_surfaces"});
}

/// Changes a stage table in place through the HDF5 API (TableFile only creates): the `double`
/// attribute `name` of `object`, which keeps its size.
void overwriteAttribute(const std::filesystem::path& path, const std::string& object, const std::string& name,
                        const std::vector<double>& values) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0) << path;
  // Opened through its object: HDF5 1.10 cannot write an attribute opened with H5Aopen_by_name.
  const hid_t owner = H5Oopen(file, object.c_str(), H5P_DEFAULT);
  const hid_t attribute = H5Aopen(owner, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(attribute, 0) << object << " " << name;
  EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_DOUBLE, values.data()), 0) << name;
  H5Aclose(attribute);
  H5Oclose(owner);
  ASSERT_GE(H5Fclose(file), 0) << path;
}

/// Swaps rows 0 and 1 of the int32 rows × 3 dataset `name` in place: a table of other rows, of the
/// right shape, whose every row still lies in the grid.
void swapFirstRows(const std::filesystem::path& path, const std::string& name) {
  std::vector<std::int32_t> rows = TableFile(path, TableFile::Mode::Read).read<std::int32_t>(name);
  ASSERT_GE(rows.size(), 6u) << name;
  std::swap_ranges(rows.begin(), rows.begin() + 3, rows.begin() + 3);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0) << path;
  const hid_t dataset = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(dataset, 0) << name;
  EXPECT_GE(H5Dwrite(dataset, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), 0) << name;
  H5Dclose(dataset);
  ASSERT_GE(H5Fclose(file), 0) << path;
}

TEST_F(AssembleSkinBlock, RefusesTablesOfAnotherGridFrame) {
  // Each table with its grid shifted by one voxel along x, recorded as its stage's own output so that
  // the checksum lets it through to the frame check.
  const struct {
    const char* file;
    const char* stage;
    const char* message;
  } cases[] = {{"materials.h5", "layers", "its grid frame differs from elements.h5's"},
               {"fibres.h5", "fibres", "its grid frame differs from elements.h5's"},
               {"boundary.h5", "boundary", "its grid frame differs from elements.h5's"},
               {"binding.h5", "bind", "its grid frame differs from elements.h5's; run hexflesh-bind again"}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const auto work = copyOfTables();
    const auto frame = readGridFrame(TableFile(work / c.file, TableFile::Mode::Read), "grid");
    overwriteAttribute(work / c.file, "grid", "origin",
                       {frame.origin[0] + frame.voxelSize[0], frame.origin[1], frame.origin[2]});
    test::recordOutputsAgain(work, c.stage);
    expectRefused(work, {(work / c.file).string() + ": " + c.message});
  }
}

TEST_F(AssembleSkinBlock, RefusesTablesOfOtherElementOrNodeRows) {
  // Rows 0 and 1 swapped: every row is a grid index of the model, but not in elements.h5's order.
  const struct {
    const char* file;
    const char* stage;
    const char* dataset;
    std::vector<std::string> words;
  } cases[] = {{"materials.h5",
                "layers",
                "elements/index",
                {"'elements/index' row 0 is", "but elements.h5 has element", "the tables are of different runs"}},
               {"fibres.h5",
                "fibres",
                "muscles/muscle/element_index",
                {"'muscles/muscle/element_index' row 0 is not the grid index of element"}},
               {"boundary.h5",
                "boundary",
                "nodes/index",
                {"'nodes/index' row 0 is", "but elements.h5 has node", "the tables are of different runs"}}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const auto work = copyOfTables();
    swapFirstRows(work / c.file, c.dataset);
    expectRefused(work, {c.file, "its bytes differ", std::string("hexflesh-") + c.stage + " again"});
    test::recordOutputsAgain(work, c.stage);
    std::vector<std::string> words = c.words;
    words.push_back((work / c.file).string());
    expectRefused(work, words);
  }
}

TEST(AssembleStage, RefusesAChunkWithoutItsTablesAndShowsHelp) {
  const auto work = test::scratchFolder();
  const auto run = runCommand(stageCommand("assemble", work, "--chunk 0/2"));
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.output.find("run hexflesh-voxelise"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(work / "chunk-0-of-2" / "model.part.h5"));
  const auto help = runCommand(test::executable("assemble", "hexflesh-assemble") + " --help");
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.output.find("model.inp"), std::string::npos);
  EXPECT_NE(help.output.find("--join"), std::string::npos);
}

/// A 2 mm shell of soft tissue (a level-0 volume between a skin sphere of radius 6 and a skull sphere of
/// radius 4) sliding on its skull, with a stiff level-1 volume below a plane that cuts the shell, so that
/// elements blend two materials. No layers, no muscles.
class AssembleCurvedSkull : public ::testing::Test {
 protected:
  static constexpr double kSkullRadius = 4, kSkinRadius = 6;
  static constexpr double kCoreTop = 0.3;  // above the centre: the plane z = centre + kCoreTop
  static inline const Eigen::Vector3d kCentre{1.1, 2.2, 3.3};
  // Built-in materials are Table 1's; these two are ours, with distinct E, ν and ρ.
  static constexpr double kSoftE = 0.03, kSoftNu = 0.45, kSoftDensity = 1.1e-3;
  static constexpr double kStiffE = 0.9, kStiffNu = 0.3, kStiffDensity = 2e-3;

  static void SetUpTestSuite() {
    work_ = processFolder("AssembleCurvedSkull");
    const SurfaceMesh skull = test::makeSphere(kCentre, kSkullRadius, 5, "skull");
    // The facets lie inside the sphere, the deepest by the sagitta: R minus the nearest facet plane.
    sagitta_ = 0;
    for (const auto& t : skull.triangles) {
      const Eigen::Vector3d& a = skull.vertices[t[0]];
      const Eigen::Vector3d normal = (skull.vertices[t[1]] - a).cross(skull.vertices[t[2]] - a).normalized();
      sagitta_ = std::max(sagitta_, kSkullRadius - std::abs(normal.dot(a - kCentre)));
    }
    test::writeObj(skull, (work_ / "skull.obj").string());
    test::writeObj(test::makeSphere(kCentre, kSkinRadius, 3, "skin"), (work_ / "skin.obj").string());
    test::writeObj(
        test::makeBox(kCentre - Eigen::Vector3d(10, 10, 10), kCentre + Eigen::Vector3d(10, 10, kCoreTop), "core"),
        (work_ / "core.obj").string());
    const std::string head = fmt::format(
        "units: {{length: mm, time: ms, mass: g}}\n"
        "surfaces: {{skin: skin.obj, skull: skull.obj, core: core.obj}}\n"
        "materials:\n"
        "  soft: {{youngs_modulus: {}, poisson_ratio: {}, density: {}}}\n"
        "  stiff: {{youngs_modulus: {}, poisson_ratio: {}, density: {}}}\n"
        "volumes:\n"
        "  - {{name: shell, level: 0, surfaces: [skin, skull], material: soft}}\n"
        "  - {{name: core, level: 1, surfaces: [core], material: stiff}}\n"
        "grid: {{voxel_size: 0.5, samples_per_axis: 2}}\n"
        "visual_surfaces: [skin]\n",
        kSoftE, kSoftNu, kSoftDensity, kStiffE, kStiffNu, kStiffDensity);
    test::writeText(work_ / "free.yaml", head);
    test::writeText(work_ / "model.yaml",
                    head + "boundary:\n  surfaces:\n    - {surface: skull, kind: sliding, placement: external}\n");
    runStages({"voxelise", "boundary", "bind"}, work_, model());
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(work_); }
  static std::filesystem::path copyOfTables() { return hexflesh::copyOfTables(work_); }
  /// The model with the sliding skull; free.yaml is the same without `boundary:`.
  static std::string model() { return (work_ / "model.yaml").string(); }
  static std::string freeModel() { return (work_ / "free.yaml").string(); }

  /// The signed distance of `p` to the skull sphere and its distance to the centre.
  static double sphereDistance(const std::array<double, 3>& p) { return radius(p) - kSkullRadius; }
  static double radius(const std::array<double, 3>& p) { return (Eigen::Vector3d(p[0], p[1], p[2]) - kCentre).norm(); }

  /// Checks the sparse field of the sliding surface of `model` against the level set of `work`'s
  /// skull.sdf.vdb, read here with OpenVDB: its bricks are exactly the level set's leaves that meet the
  /// sliding nodes' bounds grown by `margin` (mm), value for value, on its voxels (0.5 mm, centred at
  /// the grid origin + ½ voxel); and its samples near the skull are the distances to the sphere.
  static void expectKeptBricks(const solver::SolverModel& model, const std::filesystem::path& work, double margin) {
    ASSERT_EQ(model.slidingSurfaces.size(), 1u);
    const solver::SlidingSurfaceField& field = model.slidingSurfaces[0];
    EXPECT_EQ(field.name, "skull");
    const double h = 0.5;
    const auto [lo, hi] = slidingNodeBounds(model);
    for (int a = 0; a < 3; ++a) {
      EXPECT_DOUBLE_EQ(field.spacing[a], h);
      EXPECT_DOUBLE_EQ(field.origin[a], model.frame.origin[a] + h / 2);
    }
    const openvdb::FloatGrid::Ptr grid = readLevelSet(work / "skull.sdf.vdb");
    std::map<std::array<std::int32_t, 3>, const openvdb::FloatTree::LeafNodeType*> expected;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
      const openvdb::Coord o = leaf->origin();
      bool meets = true;
      for (int a = 0; a < 3; ++a)  // the leaf's voxel centres span [o, o + 7] · h from the field origin
        meets = meets && field.origin[a] + (o[a] + 7) * h >= lo[a] - margin - h &&
                field.origin[a] + o[a] * h <= hi[a] + margin + h;
      if (meets) expected[{o[0], o[1], o[2]}] = leaf.getLeaf();
    }
    ASSERT_EQ(field.brickOrigin.size(), expected.size());
    EXPECT_FLOAT_EQ(field.background, grid->background());
    std::size_t b = 0;
    std::int64_t near = 0;
    for (const auto& [origin, leaf] : expected) {  // std::map: ascending (x, y, z), the stored order
      ASSERT_EQ(field.brickOrigin[b], origin) << "brick " << b;
      for (openvdb::Index v = 0; v < 512; ++v) {
        ASSERT_EQ(field.values[b * 512 + v], leaf->getValue(v)) << "brick " << b << ", sample " << v;
        const openvdb::Coord sample = leaf->offsetToGlobalCoord(v);
        const std::array<double, 3> x{field.origin[0] + sample[0] * h, field.origin[1] + sample[1] * h,
                                      field.origin[2] + sample[2] * h};
        // Within 1.5 mm of the skull every voxel has its exact distance to the facets: within their
        // sagitta of the sphere's, plus the float mesh's 1e-5 mm.
        if (std::abs(sphereDistance(x)) > 1.5) continue;
        ++near;
        ASSERT_NEAR(leaf->getValue(v), sphereDistance(x), sagitta_ + 1e-5) << "sample " << sample;
      }
      ++b;
    }
    EXPECT_GT(near, 1000);
  }

  /// Expects every sliding node's distance to be the field's value at its rest position (`interpolate`);
  /// returns how many of them differ from `exact` (boundary.h5's distances) by more than 1e-3 mm, and the
  /// largest difference.
  static std::pair<std::int64_t, double> expectFieldDistances(const solver::SolverModel& model,
                                                              const std::vector<double>& exact) {
    const solver::SlidingSurfaceField& field = model.slidingSurfaces.at(0);
    std::pair<std::int64_t, double> differ{0, 0.0};
    std::int64_t off = 0;
    std::string first;
    for (std::size_t n = 0; n < model.nodeCount(); ++n) {
      if (model.nodeKind[n] != solver::NodeKindCode::Sliding) continue;
      // The stage interpolates in float: positions of 10 mm resolve 1e-6 mm, distances of 1 mm 1e-7 mm.
      const double value = interpolate(field, restPosition(model.frame, model.nodeIjk[n]));
      if (!(std::abs(model.slidingDistance[n] - value) <= 1e-5) && off++ == 0)
        first = fmt::format("node {} keeps {} mm, the field gives {} mm, boundary.h5 {} mm", n,
                            model.slidingDistance[n], value, exact[n]);
      const double difference = std::abs(model.slidingDistance[n] - exact[n]);
      differ.first += difference > 1e-3;
      differ.second = std::max(differ.second, difference);
    }
    EXPECT_EQ(off, 0) << "sliding nodes whose distance is not the field's at their rest position; the first: " << first;
    return differ;
  }

  static std::filesystem::path work_;
  static double sagitta_;
};
std::filesystem::path AssembleCurvedSkull::work_;
double AssembleCurvedSkull::sagitta_ = 0;

TEST_F(AssembleCurvedSkull, SlidingDistanceIsTheFieldsValueAtTheRestPositionNotTheExactDistance) {
  const auto work = copyOfTables();
  const auto run = runCommand(stageCommand("assemble", work, "", model()));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const solver::SolverModel model = solver::readModel(work / "model.h5");
  const TableFile boundary(work / "boundary.h5", TableFile::Mode::Read);
  const auto kind = boundary.read<std::uint8_t>("nodes/kind");
  const auto exact = boundary.read<double>("nodes/signed_distance");
  ASSERT_EQ(kind.size(), model.nodeCount());
  std::int64_t sliding = 0;
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    ASSERT_EQ(std::uint8_t(model.nodeKind[n]), kind[n]) << "node " << n;
    if (kind[n] != 2) continue;
    ++sliding;
    // boundary.h5's distance is the exact one to the skull's facets: within their sagitta of the sphere's.
    ASSERT_NEAR(exact[n], sphereDistance(restPosition(model.frame, model.nodeIjk[n])), sagitta_ + 1e-5) << n;
  }
  EXPECT_GT(sliding, 500);
  expectKeptBricks(model, work, 1.5);
  // On a curved skull the field's trilinear value misses the exact distance (convex: it reads high, by
  // up to about h²/4r): by far more than the float noise that separates it from the stored value.
  const auto [differ, largest] = expectFieldDistances(model, exact);
  EXPECT_GT(differ, sliding / 2);
  EXPECT_GT(largest, 5e-3);
}

TEST_F(AssembleCurvedSkull, SlidingMarginSetsTheKeptBricks) {
  for (const double margin : {1.0, 4.0}) {
    SCOPED_TRACE(margin);
    const auto work = copyOfTables();
    const auto run = runCommand(stageCommand("assemble", work, fmt::format("--sliding-margin {}", margin), model()));
    ASSERT_EQ(run.exitCode, 0) << run.output;
    const solver::SolverModel model = solver::readModel(work / "model.h5");
    // In smallest voxel edges of 0.5 mm.
    expectKeptBricks(model, work, margin * 0.5);
    expectFieldDistances(model,
                         TableFile(work / "boundary.h5", TableFile::Mode::Read).read<double>("nodes/signed_distance"));
    const auto parameters =
        nlohmann::json::parse(TableFile(work / "model.h5", TableFile::Mode::Read).stringAttribute("/", "parameters"));
    EXPECT_EQ(parameters["sliding_margin_voxels"], margin);
  }
}

TEST_F(AssembleCurvedSkull, SparseFieldMovesSlidingNodesAsTheDenseBoxOfVersionTwoDid) {
  const auto work = copyOfTables();
  ASSERT_EQ(runCommand(stageCommand("assemble", work, "", model())).exitCode, 0);
  const solver::SolverModel sparse = solver::readModel(work / "model.h5");
  solver::Scenario scenario;
  scenario.gravity = {0.05, 0.03, -0.02};  // slides the shell round its skull
  scenario.damping = 0.5;
  expectSameSlidingPositions(sparse, withDenseSlidingField(sparse, work / "skull.sdf.vdb"), scenario, 0.02);
}

TEST_F(AssembleCurvedSkull, GravityIsTheDecksLoadAndZeroGravityLeavesNone) {
  const auto work = copyOfTables();
  ASSERT_EQ(runCommand(stageCommand("assemble", work, "--gravity 0.003 -0.004 0.012", model())).exitCode, 0);
  // |g| = 0.013 mm/ms², direction (3, −4, 12) / 13.
  Deck deck = readDeck(work / "model.inp");
  double magnitude = 0;
  std::array<double, 3> direction;
  ASSERT_EQ(std::sscanf(deck.dload.c_str(), "EALL, GRAV, %lf, %lf, %lf, %lf", &magnitude, &direction[0], &direction[1],
                        &direction[2]),
            4)
      << deck.dload;
  EXPECT_NEAR(magnitude, 0.013, 1e-15);
  EXPECT_NEAR(direction[0], 3.0 / 13, 1e-15);
  EXPECT_NEAR(direction[1], -4.0 / 13, 1e-15);
  EXPECT_NEAR(direction[2], 12.0 / 13, 1e-15);
  const auto parameters =
      nlohmann::json::parse(TableFile(work / "model.h5", TableFile::Mode::Read).stringAttribute("/", "parameters"));
  EXPECT_EQ(parameters["gravity_mm_per_ms2"], (std::vector<double>{0.003, -0.004, 0.012}));

  ASSERT_EQ(runCommand(stageCommand("assemble", work, "--gravity 0 0 0", model())).exitCode, 0);
  deck = readDeck(work / "model.inp");
  EXPECT_TRUE(deck.step);
  EXPECT_EQ(deck.dload, "");
}

TEST_F(AssembleCurvedSkull, InpNodesAreAtTheirGridCornersAndElementsJoinTheirVoxelsCorners) {
  const auto work = copyOfTables();
  ASSERT_EQ(runCommand(stageCommand("assemble", work, "", model())).exitCode, 0);
  expectDeckGeometryIsTheGrids(readDeck(work / "model.inp"), readVoxelModel(work / "elements.h5"));
}

TEST_F(AssembleCurvedSkull, WithoutLayersMaterialsBlendByVolumeWeightsAndWithoutBoundaryEveryNodeIsFree) {
  // boundary.h5 and skull.sdf.vdb stay in the folder: without a `boundary:` section they are not read.
  const auto work = copyOfTables();
  const auto run = runCommand(stageCommand("assemble", work, "", freeModel()));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const solver::SolverModel model = solver::readModel(work / "model.h5");
  const VoxelModel voxels = readVoxelModel(work / "elements.h5");
  ASSERT_EQ(voxels.volumeNames, (std::vector<std::string>{"shell", "core"}));
  ASSERT_EQ(model.elementCount(), voxels.elements.voxel.size());

  // μ = E / 2(1 + ν), κ = E / 3(1 − 2ν), blended linearly by the volume weights of elements.h5.
  const double soft[3] = {kSoftE / (2 * (1 + kSoftNu)), kSoftE / (3 * (1 - 2 * kSoftNu)), kSoftDensity};
  const double stiff[3] = {kStiffE / (2 * (1 + kStiffNu)), kStiffE / (3 * (1 - 2 * kStiffNu)), kStiffDensity};
  const TableFile h5(work / "model.h5", TableFile::Mode::Read);
  const auto names = h5.readStrings("display/materials/names");
  const auto weights = h5.read<float>("display/elements/material_weights");  // float32: for display
  const std::size_t m = names.size();
  const std::size_t softColumn = std::size_t(std::find(names.begin(), names.end(), "soft") - names.begin());
  const std::size_t stiffColumn = std::size_t(std::find(names.begin(), names.end(), "stiff") - names.begin());
  ASSERT_LT(softColumn, m);
  ASSERT_LT(stiffColumn, m);
  ASSERT_EQ(weights.size(), model.elementCount() * m);
  std::int64_t blended = 0;
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    const double* w = &voxels.voxels.volumeWeights[std::size_t(voxels.elements.voxel[e]) * 2];
    blended += w[0] > 0 && w[1] > 0;
    const double expected[3] = {w[0] * soft[0] + w[1] * stiff[0], w[0] * soft[1] + w[1] * stiff[1],
                                w[0] * soft[2] + w[1] * stiff[2]};
    ASSERT_NEAR(model.mu[e], expected[0], 1e-14 * expected[0]) << "element " << e;
    ASSERT_NEAR(model.kappa[e], expected[1], 1e-14 * expected[1]) << "element " << e;
    ASSERT_NEAR(model.density[e], expected[2], 1e-14 * expected[2]) << "element " << e;
    for (std::size_t c = 0; c < m; ++c)
      ASSERT_EQ(weights[e * m + c], float(c == softColumn    ? w[0]
                                          : c == stiffColumn ? w[1]
                                                             : 0.0))
          << e << " " << names[c];
  }
  // The plane z = centre + 0.3 and the spheres cut elements: many blend both materials.
  EXPECT_GT(blended, 100);

  // No `boundary:` section: every node free, no rigid group or sliding surface, nothing fixed in the deck.
  EXPECT_EQ(h5.stringAttribute("/", "boundary_input_hash"), "");
  EXPECT_EQ(h5.stringAttribute("/", "layers_input_hash"), "");
  ASSERT_EQ(model.nodeKind.size(), model.nodeCount());
  for (std::size_t n = 0; n < model.nodeCount(); ++n) ASSERT_EQ(model.nodeKind[n], solver::NodeKindCode::Free) << n;
  EXPECT_TRUE(model.rigidGroupNames.empty());
  EXPECT_TRUE(model.slidingSurfaces.empty());
  const auto restriction = h5.read<std::int32_t>("display/nodes/restriction");
  EXPECT_EQ(std::count(restriction.begin(), restriction.end(), -1), std::ptrdiff_t(model.nodeCount()));
  const Deck deck = readDeck(work / "model.inp");
  EXPECT_TRUE(deck.boundary.empty());
  for (const auto& [name, ids] : deck.sets)
    EXPECT_TRUE(name.rfind("RIGID_", 0) != 0 && name.rfind("SLIDING_", 0) != 0) << name;
}

}  // namespace
}  // namespace hexflesh
