// model.inp in CalculiX: a 2 mm cube of 4 x 4 x 4 elements made by the real stages, stretched by 20%
// along x; the reaction force against the analytic uniaxial-stress solution of the compressible
// neo-Hookean solid W = μ/2 (Ī₁ − 3) + κ/2 (J − 1)² (CalculiX's NEO HOOKE with C10 = μ/2, D1 = 2/κ).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "Scratch.h"
#include "TestMeshes.h"

namespace hexflesh {
namespace {

using test::runCommand;

constexpr double kSide = 2.0, kStretch = 1.2, kYoungs = 1.0, kPoisson = 0.3;

std::string stage(const std::string& name, const std::filesystem::path& model, const std::filesystem::path& work) {
  return test::executable(name, "hexflesh-" + name) + " --model " + model.string() + " --work " + work.string();
}

/// Nominal (first Piola) stress of the uniaxial-stress state F = diag(λ, t, t), the lateral stretch t
/// solved from σ_yy = 0 by bisection; Cauchy σ = μ/J (b̄ − Ī₁/3 I) + κ (J − 1) I, b̄ = J^(−2/3) F Fᵀ.
double uniaxialNominalStress(double lambda, double mu, double kappa, double* lateral) {
  const auto cauchy = [&](double t, int axis) {
    const double j = lambda * t * t, scale = std::pow(j, -2.0 / 3.0);
    const double bx = scale * lambda * lambda, bt = scale * t * t, i1 = bx + 2 * bt;
    return mu / j * ((axis == 0 ? bx : bt) - i1 / 3) + kappa * (j - 1);
  };
  double lo = 0.5, hi = 1.0;  // σ_yy < 0 at t = 0.5, > 0 at t = 1 for a stretch
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (cauchy(mid, 1) > 0 ? hi : lo) = mid;
  }
  const double t = 0.5 * (lo + hi);
  *lateral = t;
  return cauchy(t, 0) * t * t;  // force per reference area: σ_xx × current area / reference area
}

TEST(CalculixStretch, ReactionForceIsTheAnalyticNeoHookeanWithinOnePercent) {
  const auto which = runCommand("command -v ccx");
  ASSERT_EQ(which.exitCode, 0) << "CalculiX (ccx) is not installed: run scripts/install-deps.sh as root (it installs "
                                  "the Debian package calculix-ccx)";
  const auto work = test::scratchFolder();
  test::writeObj(test::makeBox({0, 0, 0}, {kSide, kSide, kSide}, "block"), (work / "block.obj").string());
  test::writeText(work / "model.yaml", R"(units: {length: mm, time: ms, mass: g}
surfaces: {block: block.obj}
materials: {rubber: {youngs_modulus: 1.0, poisson_ratio: 0.3, density: 1.0e-3}}
volumes: [{name: block, level: 0, surfaces: [block], material: rubber}]
grid: {voxel_size: 0.5, samples_per_axis: 2}
)");
  for (const char* name : {"voxelise", "bind", "assemble"}) {
    const auto run = runCommand(stage(name, work / "model.yaml", work));
    ASSERT_EQ(run.exitCode, 0) << name << ": " << run.output;
  }

  // The model definition (everything before *STEP), then the stretch: symmetry planes x = y = z = 0,
  // the face x = side pulled to 1.2 × side, the other faces free (uniaxial stress).
  std::ifstream in(work / "model.inp");
  std::stringstream whole;
  whole << in.rdbuf();
  const std::string text = whole.str();
  const std::size_t step = text.find("\n*STEP");
  ASSERT_NE(step, std::string::npos);
  std::map<std::string, std::vector<int>> faces;
  std::istringstream lines(text.substr(text.find("*NODE"), step));
  std::string line;
  std::getline(lines, line);
  int nodes = 0;
  while (std::getline(lines, line) && line[0] != '*') {
    int id;
    double x, y, z;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d, %lf, %lf, %lf", &id, &x, &y, &z), 4) << line;
    ++nodes;
    if (x == 0) faces["X0"].push_back(id);
    if (y == 0) faces["Y0"].push_back(id);
    if (z == 0) faces["Z0"].push_back(id);
    if (x == kSide) faces["X1"].push_back(id);
  }
  ASSERT_EQ(nodes, 125);
  ASSERT_EQ(faces["X1"].size(), 25u);
  std::string deck = text.substr(0, step + 1);
  for (const auto& [name, ids] : faces) {
    deck += "*NSET, NSET=" + name + "\n";
    for (int id : ids) deck += std::to_string(id) + ",\n";
  }
  deck += "*STEP, NLGEOM, INC=1000\n*STATIC\n0.05, 1.\n*BOUNDARY\nX0, 1, 1, 0.\nY0, 2, 2, 0.\nZ0, 3, 3, 0.\n";
  deck +=
      "X1, 1, 1, " + std::to_string((kStretch - 1) * kSide) + "\n*NODE PRINT, NSET=X1, TOTALS=ONLY\nRF\n*END STEP\n";
  test::writeText(work / "stretch.inp", deck);
  const auto run = runCommand("cd " + work.string() + " && ccx -i stretch");
  ASSERT_EQ(run.exitCode, 0) << run.output;

  // The last "total force" block of stretch.dat is the end of the step.
  std::ifstream dat(work / "stretch.dat");
  std::stringstream datText;
  datText << dat.rdbuf();
  const std::string results = datText.str();
  const std::size_t last = results.rfind("total force");
  ASSERT_NE(last, std::string::npos) << results;
  std::istringstream block(results.substr(last));
  std::getline(block, line);
  double fx = 0, fy = 0, fz = 0;
  while (std::getline(block, line))
    if (std::sscanf(line.c_str(), "%lf %lf %lf", &fx, &fy, &fz) == 3) break;

  const double mu = kYoungs / (2 * (1 + kPoisson)), kappa = kYoungs / (3 * (1 - 2 * kPoisson));
  double lateral = 0;
  const double expected = uniaxialNominalStress(kStretch, mu, kappa, &lateral) * kSide * kSide;
  EXPECT_GT(lateral, 0.9);
  EXPECT_LT(lateral, 1.0);
  EXPECT_NEAR(fx, expected, 0.01 * expected) << "lateral stretch " << lateral;
  EXPECT_NEAR(fy, 0.0, 1e-3 * expected);
  EXPECT_NEAR(fz, 0.0, 1e-3 * expected);
}

}  // namespace
}  // namespace hexflesh
