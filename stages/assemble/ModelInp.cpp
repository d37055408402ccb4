#include "hexflesh/assemble/ModelInp.h"

#include <fmt/compile.h>
#include <fmt/core.h>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numeric>
#include <tuple>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {
namespace {

constexpr std::size_t kBlock = 8192;     // lines formatted per task
constexpr std::size_t kIdsPerLine = 16;  // Abaqus reads at most 16 entries per data line

/// Label characters Abaqus and CalculiX accept in set and material names.
std::string label(const std::string& name) {
  std::string out;
  for (const char c : name) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  return out.substr(0, 70);
}

/// Formats `count` lines, `kBlock` per task, each by `line(i, buffer)`, and returns the blocks in order.
template <typename Line>
std::vector<fmt::memory_buffer> formatBlocks(std::size_t count, const Line& line) {
  std::vector<fmt::memory_buffer> blocks((count + kBlock - 1) / kBlock);
  tbb::parallel_for(std::size_t{0}, blocks.size(), [&](std::size_t b) {
    for (std::size_t i = b * kBlock, end = std::min(count, (b + 1) * kBlock); i < end; ++i) line(i, blocks[b]);
  });
  return blocks;
}

/// `ids` (0-based) as 1-based data lines of 16.
void appendIds(fmt::memory_buffer& out, const std::vector<std::int32_t>& ids) {
  for (std::size_t i = 0; i < ids.size(); ++i) {
    fmt::format_to(std::back_inserter(out), FMT_COMPILE("{}{}"), ids[i] + 1,
                   (i + 1) % kIdsPerLine == 0 || i + 1 == ids.size() ? "\n" : ", ");
  }
}

class Output {
 public:
  explicit Output(const std::filesystem::path& path) : path_(path), file_(std::fopen(path.c_str(), "wb")) {
    if (!file_) throw Error(describeWriteFailure(path, errno));
  }
  ~Output() {
    if (file_) std::fclose(file_);
  }
  void put(const fmt::memory_buffer& buffer) { put(buffer.data(), buffer.size()); }
  void put(const std::string& text) { put(text.data(), text.size()); }
  void close() {
    const int status = std::fclose(file_);
    file_ = nullptr;
    if (status != 0 && !failed_) failed_ = true, error_ = errno;
    if (failed_) throw Error(describeWriteFailure(path_, error_));
  }
  std::int64_t bytes() const { return bytes_; }

 private:
  void put(const char* data, std::size_t size) {
    if (!failed_ && std::fwrite(data, 1, size, file_) != size) failed_ = true, error_ = errno;
    bytes_ += std::int64_t(size);
  }
  std::filesystem::path path_;
  std::FILE* file_;
  bool failed_ = false;
  int error_ = 0;
  std::int64_t bytes_ = 0;
};

}  // namespace

InpStatistics writeModelInp(const std::filesystem::path& path, const AssembledModel& model,
                            const std::array<double, 3>& gravity, const std::string& heading) {
  const solver::SolverModel& s = model.solver;
  const std::size_t e = s.elementCount(), n = s.nodeCount();
  Output out(path);
  out.put(
      fmt::format("** hexflesh model.inp (docs/assemble.md): {} nodes, {} C3D8R elements.\n"
                  "** Units: mm, ms, g; force N, stress MPa, density g/mm^3, acceleration mm/ms^2.\n"
                  "** The model definition runs up to the line *STEP; replace or extend the step.\n"
                  "*HEADING\n{}\n*NODE, NSET=NALL\n",
                  n, e, heading));
  for (const auto& block : formatBlocks(n, [&](std::size_t i, fmt::memory_buffer&b) {
         const auto& p = model.nodePosition[i];
         fmt::format_to(std::back_inserter(b), FMT_COMPILE("{}, {}, {}, {}\n"), i + 1, p[0], p[1], p[2]);
       }))
    out.put(block);
  out.put(std::string("*ELEMENT, TYPE=C3D8R, ELSET=EALL\n"));
  for (const auto& block : formatBlocks(e, [&](std::size_t i, fmt::memory_buffer&b) {
         const auto& c = s.elementNodes[i];
         fmt::format_to(std::back_inserter(b), FMT_COMPILE("{}, {}, {}, {}, {}, {}, {}, {}, {}\n"), i + 1, c[0] + 1,
                        c[1] + 1, c[2] + 1, c[3] + 1, c[4] + 1, c[5] + 1, c[6] + 1, c[7] + 1);
       }))
    out.put(block);

  // Sets by dominant material, for selecting tissue in a viewer; they carry no properties.
  fmt::memory_buffer sets;
  const std::size_t m = model.materialNames.size();
  std::vector<std::vector<std::int32_t>> byMaterial(m);
  for (std::size_t i = 0; i < e; ++i) byMaterial[std::size_t(model.dominantMaterial[i])].push_back(std::int32_t(i));
  fmt::format_to(std::back_inserter(sets), "** Element sets by dominant material (the largest weight).\n");
  for (std::size_t c = 0; c < m; ++c) {
    if (byMaterial[c].empty()) continue;
    fmt::format_to(std::back_inserter(sets), "*ELSET, ELSET=M_{}\n", label(model.materialNames[c]));
    appendIds(sets, byMaterial[c]);
  }
  out.put(sets);

  // One material per distinct parameter triple, numbered in the order of first appearance: blended
  // elements keep their exact parameters, uniform regions share one material.
  std::map<std::tuple<double, double, double>, std::size_t> groupOf;
  std::vector<std::vector<std::int32_t>> groups;
  for (std::size_t i = 0; i < e; ++i) {
    const auto [it, added] = groupOf.try_emplace({s.mu[i], s.kappa[i], s.density[i]}, groups.size());
    if (added) groups.emplace_back();
    groups[it->second].push_back(std::int32_t(i));
  }
  std::vector<fmt::memory_buffer> materialBlocks(groups.size());
  tbb::parallel_for(std::size_t{0}, groups.size(), [&](std::size_t g) {
    fmt::memory_buffer& b = materialBlocks[g];
    const std::int32_t first = groups[g].front();
    fmt::format_to(std::back_inserter(b), "*ELSET, ELSET=P{}\n", g + 1);
    appendIds(b, groups[g]);
    fmt::format_to(std::back_inserter(b),
                   "*MATERIAL, NAME=P{0}\n*HYPERELASTIC, NEO HOOKE\n{1}, {2}\n*DENSITY\n{3}\n"
                   "*SOLID SECTION, ELSET=P{0}, MATERIAL=P{0}\n",
                   g + 1, s.mu[first] / 2, 2 / s.kappa[first], s.density[first]);
  });
  out.put(fmt::format("** {} materials, one per distinct (mu, kappa, density): C10 = mu/2, D1 = 2/kappa.\n",
                      groups.size()));
  for (const auto& block : materialBlocks) out.put(block);

  // Rigid nodes: fixed ones and one set per rigid group (prescribed motion belongs to a step); sliding
  // nodes as sets only (a standard solver has no signed-distance constraint; attach contact to them).
  fmt::memory_buffer boundary;
  std::vector<std::int32_t> fixed;
  std::vector<std::vector<std::int32_t>> rigid(s.rigidGroupNames.size()), sliding(s.slidingSurfaces.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (s.nodeKind[i] == solver::NodeKindCode::Rigid) {
      if (s.rigidGroup[i] < 0)
        fixed.push_back(std::int32_t(i));
      else
        rigid[std::size_t(s.rigidGroup[i])].push_back(std::int32_t(i));
    } else if (s.nodeKind[i] == solver::NodeKindCode::Sliding) {
      sliding[std::size_t(s.slidingSurface[i])].push_back(std::int32_t(i));
    }
  }
  std::vector<std::string> rigidSets;
  const auto nodeSet = [&](const std::string& name, const std::vector<std::int32_t>& ids) {
    if (ids.empty()) return false;
    fmt::format_to(std::back_inserter(boundary), "*NSET, NSET={}\n", name);
    appendIds(boundary, ids);
    return true;
  };
  if (nodeSet("RIGID_FIXED", fixed)) rigidSets.push_back("RIGID_FIXED");
  for (std::size_t g = 0; g < rigid.size(); ++g)
    if (nodeSet("RIGID_" + label(s.rigidGroupNames[g]), rigid[g]))
      rigidSets.push_back("RIGID_" + label(s.rigidGroupNames[g]));
  for (std::size_t k = 0; k < sliding.size(); ++k) nodeSet("SLIDING_" + label(s.slidingSurfaces[k].name), sliding[k]);
  if (!rigidSets.empty()) {
    fmt::format_to(std::back_inserter(boundary), "*BOUNDARY\n");
    for (const auto& set : rigidSets) fmt::format_to(std::back_inserter(boundary), "{}, 1, 3\n", set);
  }
  out.put(boundary);

  // Elastic anchors: grounded springs (SPRING1) on each anchored node's three directions, one
  // element set per distinct stiffness, numbered after the hexahedra.
  std::map<double, std::vector<std::int32_t>> anchored;
  for (std::size_t i = 0; i < s.elasticAnchorStiffness.size(); ++i)
    if (s.elasticAnchorStiffness[i] > 0) anchored[s.elasticAnchorStiffness[i]].push_back(std::int32_t(i));
  fmt::memory_buffer springs;
  std::size_t nextElement = e + 1, set = 0;
  for (const auto& [stiffness, ids] : anchored) {
    ++set;
    for (int dof = 1; dof <= 3; ++dof) {
      fmt::format_to(std::back_inserter(springs), "*ELEMENT, TYPE=SPRING1, ELSET=ANCHOR_{}_{}\n", set, dof);
      for (const std::int32_t id : ids) fmt::format_to(std::back_inserter(springs), "{}, {}\n", nextElement++, id + 1);
      fmt::format_to(std::back_inserter(springs), "*SPRING, ELSET=ANCHOR_{}_{}\n{}\n{}\n", set, dof, dof, stiffness);
    }
  }
  if (!anchored.empty())
    out.put(fmt::format("** Elastic anchors: {} nodes on grounded springs (N/mm), in {} stiffness sets.\n",
                        std::accumulate(anchored.begin(), anchored.end(), std::size_t{0},
                                        [](std::size_t sum, const auto& entry) { return sum + entry.second.size(); }),
                        anchored.size()));
  out.put(springs);

  const double g = std::sqrt(gravity[0] * gravity[0] + gravity[1] * gravity[1] + gravity[2] * gravity[2]);
  std::string step = "*STEP, NLGEOM\n*STATIC\n1., 1.\n";
  if (g > 0)
    step += fmt::format("*DLOAD\nEALL, GRAV, {}, {}, {}, {}\n", g, gravity[0] / g, gravity[1] / g, gravity[2] / g);
  step += "*NODE FILE\nU, RF\n*EL FILE\nS\n*END STEP\n";
  out.put(step);
  out.close();
  return {std::int64_t(groups.size()), out.bytes()};
}

}  // namespace hexflesh
