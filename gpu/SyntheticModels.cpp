#include "hexflesh/solver/SyntheticModels.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "hexflesh/solver/DistanceField.h"
#include "hexflesh/solver/ElementKernel.h"

namespace hexflesh::solver {

Moduli moduliFromYoung(double youngsModulus, double poissonRatio) {
  return {youngsModulus / (2.0 * (1.0 + poissonRatio)), youngsModulus / (3.0 * (1.0 - 2.0 * poissonRatio))};
}

SolverModel makeBoxModel(const BoxModelOptions& options) {
  SolverModel model;
  model.frame.origin = options.origin;
  model.frame.voxelSize = options.voxelSize;
  model.frame.voxels = options.voxels;
  const auto [nx, ny, nz] = options.voxels;

  // Nodes in tile order of the node lattice, elements in tile order of the voxels.
  const std::array<std::int32_t, 3> nodeTiles{model.frame.nodeTiles(0), model.frame.nodeTiles(1),
                                              model.frame.nodeTiles(2)};
  const std::array<std::int32_t, 3> voxelTiles{model.frame.tiles(0), model.frame.tiles(1), model.frame.tiles(2)};
  std::vector<std::pair<std::uint64_t, std::array<std::int32_t, 3>>> nodes, voxels;
  for (std::int32_t i = 0; i <= nx; ++i)
    for (std::int32_t j = 0; j <= ny; ++j)
      for (std::int32_t k = 0; k <= nz; ++k) nodes.push_back({tileOrderKey(nodeTiles, i, j, k), {i, j, k}});
  for (std::int32_t i = 0; i < nx; ++i)
    for (std::int32_t j = 0; j < ny; ++j)
      for (std::int32_t k = 0; k < nz; ++k) voxels.push_back({tileOrderKey(voxelTiles, i, j, k), {i, j, k}});
  std::sort(nodes.begin(), nodes.end());
  std::sort(voxels.begin(), voxels.end());
  std::vector<std::int32_t> nodeAt(std::size_t(nx + 1) * (ny + 1) * (nz + 1));
  // Captures copies, not the structured bindings (which C++17 lambdas cannot capture: clang refuses).
  auto lattice = [ny = ny, nz = nz](std::int32_t i, std::int32_t j, std::int32_t k) {
    return (std::size_t(i) * (ny + 1) + j) * (nz + 1) + k;
  };
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const auto& ijk = nodes[n].second;
    model.nodeIjk.push_back(ijk);
    nodeAt[lattice(ijk[0], ijk[1], ijk[2])] = static_cast<std::int32_t>(n);
  }
  for (const auto& voxel : voxels) {
    const auto& ijk = voxel.second;
    std::array<std::int32_t, 8> corners{};
    for (int c = 0; c < kCorners; ++c)
      corners[c] =
          nodeAt[lattice(ijk[0] + cornerOffset(c, 0), ijk[1] + cornerOffset(c, 1), ijk[2] + cornerOffset(c, 2))];
    model.elementNodes.push_back(corners);
    model.elementIjk.push_back(ijk);
  }
  const std::size_t E = model.elementNodes.size();
  model.mu.assign(E, options.mu);
  model.kappa.assign(E, options.kappa);
  model.density.assign(E, options.density);
  validateModel(model, "box model");
  return model;
}

std::int32_t findNode(const SolverModel& model, std::int32_t i, std::int32_t j, std::int32_t k) {
  for (std::size_t n = 0; n < model.nodeCount(); ++n)
    if (model.nodeIjk[n][0] == i && model.nodeIjk[n][1] == j && model.nodeIjk[n][2] == k)
      return static_cast<std::int32_t>(n);
  return -1;
}

SlidingSurfaceField sampleDistanceField(const std::string& name, const std::array<double, 3>& origin,
                                        const std::array<double, 3>& spacing, const std::array<std::int32_t, 3>& counts,
                                        const std::function<double(double, double, double)>& distance, double band) {
  SlidingSurfaceField field;
  field.name = name;
  field.origin = origin;
  field.spacing = spacing;
  field.background = std::isfinite(band) ? static_cast<float>(band) : 0.0f;
  std::array<std::int32_t, 3> bricks{};
  for (int axis = 0; axis < 3; ++axis) bricks[axis] = (counts[axis] + kBrickEdge - 1) / kBrickEdge;
  std::vector<float> samples(kBrickSamples);
  for (std::int32_t bx = 0; bx < bricks[0]; ++bx)
    for (std::int32_t by = 0; by < bricks[1]; ++by)
      for (std::int32_t bz = 0; bz < bricks[2]; ++bz) {
        const std::array<std::int32_t, 3> first{bx * kBrickEdge, by * kBrickEdge, bz * kBrickEdge};
        bool inBand = false;
        for (int x = 0; x < kBrickEdge; ++x)
          for (int y = 0; y < kBrickEdge; ++y)
            for (int z = 0; z < kBrickEdge; ++z) {
              const double value = distance(origin[0] + (first[0] + x) * spacing[0],
                                            origin[1] + (first[1] + y) * spacing[1],
                                            origin[2] + (first[2] + z) * spacing[2]);
              inBand = inBand || std::abs(value) <= band;
              samples[(x * kBrickEdge + y) * kBrickEdge + z] = static_cast<float>(value);
            }
        if (!inBand) continue;
        field.brickOrigin.push_back(first);
        field.values.insert(field.values.end(), samples.begin(), samples.end());
      }
  return field;
}

SolverModel makeSkinBlockModel(const std::array<std::int32_t, 3>& voxels, double voxelSize) {
  BoxModelOptions options;
  options.voxels = voxels;
  options.voxelSize = {voxelSize, voxelSize, voxelSize};
  SolverModel model = makeBoxModel(options);
  const std::int32_t nz = voxels[2];
  // Layers from the bottom, a third each (3 / 2 / 4 voxels of the 9 in the paper's block proportions).
  const std::int32_t muscleTop = std::max(1, nz / 3), hypodermisTop = std::max(muscleTop + 1, (5 * nz) / 9);
  const Moduli muscle = moduliFromYoung(0.5, 0.49), hypodermis = moduliFromYoung(0.034, 0.49),
               dermis = moduliFromYoung(0.0814, 0.49);
  model.muscles.push_back({"muscle", 0.1});
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    const std::int32_t k = model.elementIjk[e][2];
    const Moduli& layer = k < muscleTop ? muscle : (k < hypodermisTop ? hypodermis : dermis);
    model.mu[e] = layer.mu;
    model.kappa[e] = layer.kappa;
    if (k < muscleTop) model.fibres.push_back({static_cast<std::int32_t>(e), 0, 1.0, {1.0, 0.0, 0.0}});
  }
  const std::size_t N = model.nodeCount();
  model.nodeKind.assign(N, NodeKindCode::Free);
  model.rigidGroup.assign(N, -1);
  model.slidingSurface.assign(N, -1);
  model.slidingDistance.assign(N, 0.0);
  for (std::size_t n = 0; n < N; ++n) {
    const auto& ijk = model.nodeIjk[n];
    if (ijk[0] == 0 || ijk[0] == voxels[0]) {
      model.nodeKind[n] = NodeKindCode::Rigid;
    } else if (ijk[2] == 0) {
      model.nodeKind[n] = NodeKindCode::Sliding;
      model.slidingSurface[n] = 0;
    }
  }
  // The skull: the plane z = 0, sampled on a coarse grid around the bottom (trilinear is exact for it).
  const double width = voxels[0] * voxelSize, depth = voxels[1] * voxelSize;
  model.slidingSurfaces.push_back(sampleDistanceField("skull", {-2.0, -2.0, -2.0}, {1.0, 1.0, 1.0},
                                                      {std::int32_t(width) + 5, std::int32_t(depth) + 5, 5},
                                                      [](double, double, double z) { return z; }));

  // The skin surface: a vertex at every top node, bound to the top voxel below it (eq. 6 weights).
  BoundSurface skin;
  skin.name = "skin";
  const std::int32_t nx = voxels[0], ny = voxels[1];
  std::vector<std::int32_t> topElement(std::size_t(nx) * ny, -1);
  for (std::size_t e = 0; e < model.elementCount(); ++e)
    if (model.elementIjk[e][2] == nz - 1)
      topElement[std::size_t(model.elementIjk[e][0]) * ny + model.elementIjk[e][1]] = static_cast<std::int32_t>(e);
  for (std::int32_t i = 0; i <= nx; ++i)
    for (std::int32_t j = 0; j <= ny; ++j) {
      const std::int32_t ei = std::min(i, nx - 1), ej = std::min(j, ny - 1);
      skin.element.push_back(topElement[std::size_t(ei) * ny + ej]);
      // w_i = 1 − (p_i − x_i)/e_i from the element's first node x.
      skin.weights.push_back({1.0 - double(i - ei), 1.0 - double(j - ej), 0.0});
    }
  for (std::int32_t i = 0; i < nx; ++i)
    for (std::int32_t j = 0; j < ny; ++j) {
      const std::int32_t v00 = i * (ny + 1) + j, v10 = (i + 1) * (ny + 1) + j;
      skin.triangles.push_back({v00, v10, v10 + 1});
      skin.triangles.push_back({v00, v10 + 1, v00 + 1});
    }
  model.boundSurfaces.push_back(std::move(skin));
  model.inputHash = fmt::format("synthetic-skin-block-{}x{}x{}-{}", voxels[0], voxels[1], voxels[2], voxelSize);
  validateModel(model, "skin block");
  return model;
}

std::string skinBlockScenarioJson(double duration, double rampTime, double frameInterval) {
  return fmt::format(R"({{
  "comment": "skin block muscle contraction: activation ramps 0 -> 1, then holds",
  "duration": {},
  "frameInterval": {},
  "damping": 0.5,
  "gravity": [0, 0, -9.81e-3],
  "activations": {{ "muscle": [[0, 0], [{}, 1]] }}
}}
)",
                     duration, frameInterval, rampTime);
}

}  // namespace hexflesh::solver
