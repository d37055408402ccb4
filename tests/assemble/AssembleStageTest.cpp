// hexflesh-assemble end to end on the skin block: model.h5 against the stage tables it was made from
// (read back through the solver's readModel), model.xdmf against model.h5, model.inp's materials and
// rigid nodes, the summary, threads, the stage cache and bad inputs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "Scratch.h"
#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/SolverModel.h"
#include "hexflesh/tables/BindingTable.h"
#include "hexflesh/tables/ElementsTable.h"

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

/// The skin block through every earlier stage once.
class AssembleSkinBlock : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test in a process of its own, in parallel: each process makes its own tables.
    work_ =
        std::filesystem::temp_directory_path() / "hexflesh-tests" / ("AssembleSkinBlock-" + std::to_string(getpid()));
    std::filesystem::remove_all(work_);
    std::filesystem::create_directories(work_);
    for (const char* name : {"voxelise", "layers", "fibres", "boundary", "bind"}) {
      const auto run = runCommand(stageCommand(name, work_));
      ASSERT_EQ(run.exitCode, 0) << name << ": " << run.output;
    }
  }
  /// A copy of the stage tables, to assemble (and break) without touching the shared ones.
  static std::filesystem::path copyOfTables() {
    const auto folder = test::scratchFolder();
    std::filesystem::copy(work_, folder,
                          std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
    for (const char* output : {"model.h5", "model.xdmf", "model.inp", "assemble.manifest.json"})
      std::filesystem::remove(folder / output);
    return folder;
  }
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

  // Every (element, muscle) pair of fibres.h5 with a direction, with its weight and direction.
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
    EXPECT_EQ(model.fibres[f].weight, weight[k]);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(model.fibres[f].direction[a], direction[3 * k + a]);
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
    EXPECT_EQ(model.slidingDistance[n], distance[n]);
    rigid += kind[n] == 1;
    sliding += kind[n] == 2;
  }
  EXPECT_EQ(rigid, 121 * 4 * 10 - 4 * 10);  // the four side faces, 10 node layers
  EXPECT_GT(sliding, 100 * 100);            // the bottom face under the skull's top
  // The skull's top face z = −0.2 is a plane over the whole sampled box, whose distance trilinear
  // interpolation reproduces (to float precision); the box covers the sliding nodes and 3 voxels more.
  const solver::SlidingSurfaceGrid& skull = model.slidingSurfaces[0];
  EXPECT_DOUBLE_EQ(skull.spacing[0], 0.25);
  EXPECT_LE(skull.origin[2], -1.5 + 1e-12);
  EXPECT_GE(skull.origin[2] + (skull.counts[2] - 1) * skull.spacing[2], 1.5 - 1e-12);
  for (std::size_t n = 0; n < model.nodeCount(); ++n)
    if (kind[n] == 2) {
      const auto p = model.nodePosition(n);
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(p[a], skull.origin[a] + 3 * 0.5 - 1e-9);
        EXPECT_LE(p[a], skull.origin[a] + (skull.counts[a] - 1) * skull.spacing[a] - 3 * 0.5 + 1e-9);
      }
      EXPECT_NEAR(distance[n], p[2] - kSkullTop, 1e-6);  // the mesh's coordinates are read as floats
    }
  for (std::int32_t i = 0; i < skull.counts[0]; i += 37)
    for (std::int32_t j = 0; j < skull.counts[1]; j += 41)
      for (std::int32_t k = 0; k < skull.counts[2]; ++k) {
        const double z = skull.origin[2] + k * skull.spacing[2];
        ASSERT_NEAR(skull.values[(std::size_t(i) * skull.counts[1] + j) * skull.counts[2] + k], z - kSkullTop, 1e-5);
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
  EXPECT_EQ(h5.read<double>("display/elements/material_weights"), materials.read<double>("elements/material_weights"));
}

TEST_F(AssembleSkinBlock, XdmfNamesOnlyDatasetsOfModelH5WithTheirShapes) {
  const auto work = copyOfTables();
  ASSERT_EQ(runCommand(stageCommand("assemble", work)).exitCode, 0);
  // An XML parser lists every data item: HDF ones as "hdf path dims type precision", hyperslabs as
  // "slab dims start stride count" followed by their HDF item.
  const std::string script =
      "import sys, xml.etree.ElementTree as E\n"
      "root = E.parse(sys.argv[1]).getroot()\n"
      "grid = root.find('Domain/Grid')\n"
      "print('topology', grid.find('Topology').get('TopologyType'), grid.find('Topology').get('NumberOfElements'))\n"
      "for a in grid.iter('Attribute'): print('attribute', a.get('Center'), a.get('AttributeType'), "
      "a.get('Name').replace(' ', '_'))\n"
      "for d in grid.iter('DataItem'):\n"
      "  if d.get('ItemType') == 'HyperSlab':\n"
      "    v = d.find('DataItem').text.split()\n"
      "    print('slab', d.get('Dimensions').replace(' ', 'x'), *v)\n"
      "  elif d.get('Format') == 'HDF':\n"
      "    f, p = d.text.strip().split(':')\n"
      "    print('hdf', f, p, d.get('Dimensions').replace(' ', 'x'), d.get('NumberType'), d.get('Precision'))\n";
  test::writeText(work / "list.py", script);
  const auto listing = runCommand("python3 " + (work / "list.py").string() + " " + (work / "model.xdmf").string());
  ASSERT_EQ(listing.exitCode, 0) << "python3 with xml.etree is needed to parse model.xdmf: " << listing.output;

  const TableFile h5(work / "model.h5", TableFile::Mode::Read);
  const auto dims = [](const std::vector<std::uint64_t>& shape) {
    std::string out;
    for (const auto d : shape) out += (out.empty() ? "" : "x") + std::to_string(d);
    return out;
  };
  std::istringstream lines(listing.output);
  std::string word;
  int hdf = 0, slabs = 0, cellAttributes = 0, pointAttributes = 0;
  std::vector<std::uint64_t> slab;  // start column, columns of the table it selects from
  std::map<std::string, int> names;
  while (lines >> word) {
    if (word == "topology") {
      std::string type, count;
      lines >> type >> count;
      EXPECT_EQ(type, "Hexahedron");
      EXPECT_EQ(count, "129600");
    } else if (word == "attribute") {
      std::string centre, type, name;
      lines >> centre >> type >> name;
      (centre == "Cell" ? cellAttributes : pointAttributes) += 1;
      EXPECT_EQ(++names[name], 1) << name << " named twice";
    } else if (word == "slab") {
      std::string shape;
      std::uint64_t v[6];
      lines >> shape >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5];
      EXPECT_EQ(shape, "129600x1");
      EXPECT_EQ(v[0], 0u);
      EXPECT_EQ(v[4], 129600u);
      EXPECT_EQ(v[5], 1u);
      slab = {v[1]};
      ++slabs;
    } else if (word == "hdf") {
      std::string file, path, shape, type, precision;
      lines >> file >> path >> shape >> type >> precision;
      EXPECT_EQ(file, "model.h5");
      ASSERT_TRUE(h5.exists(path)) << path;
      EXPECT_EQ(shape, dims(h5.shape(path))) << path;
      // The stored type is the declared one: TableFile::read refuses any other.
      if (type == "Float" && precision == "8")
        EXPECT_NO_THROW(h5.read<double>(path)) << path;
      else if (type == "Int" && precision == "4")
        EXPECT_NO_THROW(h5.read<std::int32_t>(path)) << path;
      else if (type == "UChar" && precision == "1")
        EXPECT_NO_THROW(h5.read<std::uint8_t>(path)) << path;
      else
        ADD_FAILURE() << path << ": unexpected type " << type << " " << precision;
      if (!slab.empty()) {
        EXPECT_LT(slab[0], h5.shape(path).at(1)) << path;
        slab.clear();
      }
      ++hdf;
    }
  }
  EXPECT_EQ(names.count("mu"), 1u);
  EXPECT_EQ(names.count("fibre_direction"), 1u);
  EXPECT_EQ(names.count("layer_weight:dermis"), 1u);
  EXPECT_EQ(names.count("muscle_weight:muscle"), 1u);
  EXPECT_EQ(names.count("node_kind"), 1u);
  // Table 1's five materials, one layer and one muscle are columns of the weight tables.
  EXPECT_EQ(slabs, 5 + 1 + 1);
  EXPECT_EQ(pointAttributes, 5);
  EXPECT_EQ(hdf, 2 + cellAttributes + pointAttributes);
}

/// model.inp read back: element → material parameters, and the node sets.
struct Deck {
  std::map<std::string, std::vector<int>> sets;           // *ELSET and *NSET ids by name
  std::map<std::string, std::array<double, 3>> material;  // C10, D1, density
  std::map<std::string, std::string> section;             // element set → material
  int nodes = 0, elements = 0;
  std::vector<std::string> boundary;
  std::string dload;
};

Deck readDeck(const std::filesystem::path& path) {
  std::ifstream in(path);
  Deck deck;
  std::string line, keyword, name;
  std::vector<int>* set = nullptr;
  int dataLine = 0;
  while (std::getline(in, line)) {
    if (line.rfind("**", 0) == 0) continue;
    if (line[0] == '*') {
      keyword = line.substr(0, line.find(','));
      set = nullptr;
      dataLine = 0;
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
    ++dataLine;
    if (keyword == "*NODE") ++deck.nodes;
    if (keyword == "*ELEMENT") ++deck.elements;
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

TEST_F(AssembleSkinBlock, InpHasEveryElementsNeoHookeanParametersAndTheRigidNodes) {
  const auto work = copyOfTables();
  ASSERT_EQ(runCommand(stageCommand("assemble", work)).exitCode, 0);
  const solver::SolverModel model = solver::readModel(work / "model.h5");
  const Deck deck = readDeck(work / "model.inp");
  EXPECT_EQ(deck.nodes, 146410);
  EXPECT_EQ(deck.elements, 129600);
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
    expected = std::min(expected, (0.5 / std::sqrt(3.0)) /
                                      std::sqrt((model.kappa[e] + 4.0 * model.mu[e] / 3.0) / model.density[e]));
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

/// Runs assemble on `work` and expects a failure whose message holds every one of `words`, and no output.
void expectRefused(const std::filesystem::path& work, const std::vector<std::string>& words,
                   const std::string& model = kSkinBlock) {
  const auto run = runCommand(stageCommand("assemble", work, "", model));
  EXPECT_NE(run.exitCode, 0) << run.output;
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
  EXPECT_NE(run.exitCode, 0);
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

TEST_F(AssembleSkinBlock, RefusesABoundaryTableOfOtherNodes) {
  const auto work = copyOfTables();
  // Swap two node rows: the node order is no longer elements.h5's.
  const std::filesystem::path rewritten = work / "boundary-new.h5";
  {
    const TableFile in(work / "boundary.h5", TableFile::Mode::Read);
    auto index = in.read<std::int32_t>("nodes/index");
    std::swap_ranges(index.begin(), index.begin() + 3, index.begin() + 3);
    const auto n = in.shape("nodes/index").at(0);
    TableFile out(rewritten, TableFile::Mode::Create);
    for (const char* attribute : {"format", "stage", "program_version", "input_hash", "chunk"})
      out.setAttribute("/", attribute, in.stringAttribute("/", attribute));
    out.setAttribute("/", "format_version", in.intAttribute("/", "format_version").at(0));
    writeGridFrame(out, "grid", readGridFrame(in, "grid"));
    for (const char* names : {"restrictions/names", "rigid_regions/names", "elastic_anchors/names"})
      out.writeStrings(names, in.readStrings(names));
    for (const char* column : {"restrictions/kind", "restrictions/placement", "nodes/owned", "nodes/kind"})
      out.write(column, in.read<std::uint8_t>(column), in.shape(column));
    for (const char* column : {"nodes/restriction", "nodes/rigid_region", "nodes/anchor"})
      out.write(column, in.read<std::int32_t>(column), in.shape(column));
    for (const char* column : {"nodes/signed_distance", "nodes/anchor_stiffness"})
      out.write(column, in.read<double>(column), {n});
    out.write("nodes/index", index, {n, 3});
    out.close();
  }
  std::filesystem::rename(rewritten, work / "boundary.h5");
  expectRefused(work, {"boundary.h5", "its bytes differ", "hexflesh-boundary again"});
  test::recordOutputsAgain(work, "boundary");
  expectRefused(work, {"boundary.h5", "nodes/index", "row 0"});
}

TEST(AssembleStage, RefusesAChunkAndShowsHelp) {
  const auto work = test::scratchFolder();
  const auto run = runCommand(stageCommand("assemble", work, "--chunk 0/2"));
  EXPECT_NE(run.exitCode, 0);
  EXPECT_NE(run.output.find("--chunk"), std::string::npos) << run.output;
  const auto help = runCommand(test::executable("assemble", "hexflesh-assemble") + " --help");
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.output.find("model.inp"), std::string::npos);
}

}  // namespace
}  // namespace hexflesh
