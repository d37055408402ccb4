#include "hexflesh/solver/SolverData.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "hexflesh/solver/SlidingFieldTable.h"
#include "hexflesh/util/Error.h"

namespace hexflesh::solver {

ElementShape computeElementShape(const std::array<double, 3>& voxelSize) {
  ElementShape shape;
  double sign[kCorners][3];
  for (int c = 0; c < kCorners; ++c)
    for (int axis = 0; axis < 3; ++axis) sign[c][axis] = 2.0 * cornerOffset(c, axis) - 1.0;
  // Trilinear N_c = Π_i (1 + s_ci ξ_i)/2 with ξ_i = 2 (x_i − centre_i)/h_i, so at the centre
  // ∂N_c/∂x_i = s_ci / (4 h_i).
  double gradient[kCorners][3];
  double normSquared = 0;
  for (int c = 0; c < kCorners; ++c)
    for (int axis = 0; axis < 3; ++axis) {
      gradient[c][axis] = sign[c][axis] / (4.0 * voxelSize[axis]);
      shape.gradient[c][axis] = static_cast<float>(gradient[c][axis]);
      normSquared += gradient[c][axis] * gradient[c][axis];
    }
  for (int axis = 0; axis < 3; ++axis) shape.gradientScale[axis] = static_cast<float>(1.0 / (4.0 * voxelSize[axis]));
  shape.volume = static_cast<float>(voxelSize[0] * voxelSize[1] * voxelSize[2]);
  shape.gradientNormSquared = static_cast<float>(normSquared);
  // Flanagan–Belytschko base vectors h = (s_y s_z, s_x s_z, s_x s_y, s_x s_y s_z), made orthogonal to
  // every linear field: Γ_α = h_α − Σ_i (h_α · X_i) ∇_i N (X_i: corner coordinates along axis i).
  for (int a = 0; a < kHourglassModes; ++a) {
    double h[kCorners];
    for (int c = 0; c < kCorners; ++c) {
      const double sx = sign[c][0], sy = sign[c][1], sz = sign[c][2];
      h[c] = a == 0 ? sy * sz : a == 1 ? sx * sz : a == 2 ? sx * sy : sx * sy * sz;
    }
    double projection[3] = {0, 0, 0};
    for (int axis = 0; axis < 3; ++axis)
      for (int c = 0; c < kCorners; ++c) projection[axis] += h[c] * cornerOffset(c, axis) * voxelSize[axis];
    for (int c = 0; c < kCorners; ++c) {
      double g = h[c];
      for (int axis = 0; axis < 3; ++axis) g -= projection[axis] * gradient[c][axis];
      shape.gamma[a][c] = static_cast<float>(g);
      // The kernel uses the base vector's signs directly; that is exact only if the projection
      // removed nothing, which holds for every axis-aligned cuboid.
      if (std::abs(g - hourglassSign(a, c)) > 1e-9)
        throw Error(fmt::format("hourglass vector {} of a {} x {} x {} voxel is not the base vector", a, voxelSize[0],
                                voxelSize[1], voxelSize[2]));
    }
  }
  return shape;
}

double characteristicLength(const std::array<double, 3>& voxelSize) {
  double sum = 0;
  for (double h : voxelSize) sum += 1.0 / (h * h);
  return 1.0 / std::sqrt(sum);
}

double dilatationalWaveSpeed(double mu, double kappa, double density) {
  return std::sqrt((kappa + 4.0 * mu / 3.0) / density);
}

std::vector<double> lumpedNodeMasses(const SolverModel& model, const std::vector<double>& densityFactor) {
  std::vector<double> mass(model.nodeCount(), 0.0);
  const double volume = model.frame.voxelSize[0] * model.frame.voxelSize[1] * model.frame.voxelSize[2];
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    const double cornerMass = model.density[e] * (densityFactor.empty() ? 1.0 : densityFactor[e]) * volume / kCorners;
    for (const std::int32_t n : model.elementNodes[e]) mass[std::size_t(n)] += cornerMass;
  }
  return mass;
}

double anchoredCriticalStep(double elementStep, double largestAnchorRate) {
  return elementStep / std::sqrt(1.0 + largestAnchorRate * elementStep * elementStep / 4.0);
}

TimeStepEstimate estimateCriticalTimeStep(const SolverModel& model, const std::vector<double>& densityFactor) {
  const double length = characteristicLength(model.frame.voxelSize);
  TimeStepEstimate estimate;
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    const double density = model.density[e] * (densityFactor.empty() ? 1.0 : densityFactor[e]);
    const double speed = dilatationalWaveSpeed(model.mu[e], model.kappa[e], density);
    const double step = length / speed;
    if (estimate.stiffestElement < 0 || step < estimate.criticalStep) {
      estimate.criticalStep = step;
      estimate.stiffestElement = static_cast<std::int32_t>(e);
      estimate.waveSpeed = speed;
    }
  }
  if (model.elasticAnchorStiffness.empty()) return estimate;
  const std::vector<double> mass = lumpedNodeMasses(model, densityFactor);
  for (std::size_t n = 0; n < mass.size(); ++n)
    if (model.nodeKind[n] != NodeKindCode::Rigid)
      estimate.largestAnchorRate = std::max(estimate.largestAnchorRate, model.elasticAnchorStiffness[n] / mass[n]);
  estimate.criticalStep = anchoredCriticalStep(estimate.criticalStep, estimate.largestAnchorRate);
  return estimate;
}

std::vector<double> massScalingFactors(const SolverModel& model, double timeStep, double safetyFactor) {
  const double length = characteristicLength(model.frame.voxelSize);
  std::vector<double> factors(model.elementCount(), 1.0);
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    const double step = safetyFactor * length / dilatationalWaveSpeed(model.mu[e], model.kappa[e], model.density[e]);
    // The critical step grows with the square root of the density.
    if (timeStep > step) factors[e] = (timeStep / step) * (timeStep / step);
  }
  return factors;
}

SolverData buildSolverData(const SolverModel& model, const std::vector<double>& densityFactor) {
  auto limit = [](std::size_t count, int maximum, const char* what) {
    if (count > std::size_t(maximum))
      throw Error(fmt::format("the model has {} {}; the solver handles at most {}", count, what, maximum));
  };
  limit(model.muscles.size(), kMaxMuscles, "muscles");
  limit(model.rigidGroupNames.size(), kMaxRigidGroups, "rigid groups");
  limit(model.loadGroupNames.size(), kMaxLoadGroups, "load groups");
  limit(model.slidingSurfaces.size(), kMaxSlidingSurfaces, "sliding surfaces");
  if (model.elementCount() * kCorners > std::size_t(INT32_MAX))
    throw Error(fmt::format("the model has {} elements; the solver handles at most {}", model.elementCount(),
                            INT32_MAX / kCorners));

  SolverData data;
  const std::int32_t E = static_cast<std::int32_t>(model.elementCount());
  const std::int32_t N = static_cast<std::int32_t>(model.nodeCount());
  data.elementCount = E;
  data.nodeCount = N;
  data.shape = computeElementShape(model.frame.voxelSize);

  data.elementNodes.resize(std::size_t(E) * kCorners);
  data.elementMu.resize(E);
  data.elementKappa.resize(E);
  for (std::int32_t e = 0; e < E; ++e) {
    for (int c = 0; c < kCorners; ++c) data.elementNodes[std::size_t(e) * kCorners + c] = model.elementNodes[e][c];
    data.elementMu[e] = static_cast<float>(model.mu[e]);
    data.elementKappa[e] = static_cast<float>(model.kappa[e]);
  }

  data.fibreOffsets.assign(E + 1, 0);
  for (const ElementFibre& fibre : model.fibres) {
    ++data.fibreOffsets[fibre.element + 1];
    data.fibreDirectionWeight.push_back({static_cast<float>(fibre.direction[0]), static_cast<float>(fibre.direction[1]),
                                         static_cast<float>(fibre.direction[2]), static_cast<float>(fibre.weight)});
    data.fibreMuscle.push_back(fibre.muscle);
  }
  for (std::int32_t e = 0; e < E; ++e) data.fibreOffsets[e + 1] += data.fibreOffsets[e];

  // Node→element map: each node's corner slots in increasing element order, so the gather adds the
  // same forces in the same order on every run and backend.
  data.nodeSlotOffsets.assign(N + 1, 0);
  for (std::int32_t e = 0; e < E; ++e)
    for (int c = 0; c < kCorners; ++c) ++data.nodeSlotOffsets[model.elementNodes[e][c] + 1];
  for (std::int32_t n = 0; n < N; ++n) data.nodeSlotOffsets[n + 1] += data.nodeSlotOffsets[n];
  data.nodeSlots.resize(std::size_t(E) * kCorners);
  std::vector<std::int32_t> fill(data.nodeSlotOffsets.begin(), data.nodeSlotOffsets.end() - 1);
  for (std::int32_t e = 0; e < E; ++e)
    for (int c = 0; c < kCorners; ++c) {
      const std::int32_t n = model.elementNodes[e][c];
      data.nodeSlots[fill[n]++] = c * E + e;
    }
  data.nodeMass = lumpedNodeMasses(model, densityFactor);
  data.nodeInverseMass.resize(N);
  for (std::int32_t n = 0; n < N; ++n) data.nodeInverseMass[n] = static_cast<float>(1.0 / data.nodeMass[n]);

  std::vector<SlidingFieldTable> tables;
  for (const SlidingSurfaceField& field : model.slidingSurfaces) {
    tables.push_back(buildSlidingFieldTable(field));
    DistanceFieldView frame = fieldView(field, tables.back());
    frame.brickTable = nullptr;
    frame.values = nullptr;
    data.surfaceFrames.push_back(frame);
    data.surfaceValues.push_back(field.values);
  }
  data.nodeConstraint.resize(N);
  const bool anchors = !model.elasticAnchorStiffness.empty();
  if (anchors) data.elasticAnchorRate.assign(N, 0.0f);
  for (std::int32_t n = 0; n < N; ++n) {
    const bool anchored = anchors && model.elasticAnchorStiffness[n] > 0 && model.nodeKind[n] != NodeKindCode::Rigid;
    if (anchored) data.elasticAnchorRate[n] = static_cast<float>(model.elasticAnchorStiffness[n] / data.nodeMass[n]);
    switch (model.nodeKind[n]) {
      case NodeKindCode::Rigid:
        data.nodeConstraint[n] = encodeConstraint(kRigidNode, model.rigidGroup[n] + 1);
        break;
      case NodeKindCode::Sliding: {
        const std::int32_t surface = model.slidingSurface[n];
        Vec3 offset;
        SlidingAnchor anchor = slidingAnchorAt(model.slidingSurfaces[std::size_t(surface)],
                                               tables[std::size_t(surface)], model.nodePosition(n), &offset);
        anchor.surface = surface;
        data.nodeConstraint[n] =
            encodeConstraint(kSlidingNode, static_cast<std::int32_t>(data.slidingReference.size()), anchored);
        data.slidingReference.push_back(withW(offset, static_cast<float>(model.slidingDistance[n])));
        data.slidingAnchor.push_back(anchor);
        data.slidingNodes.push_back(n);
        break;
      }
      case NodeKindCode::Free:
        data.nodeConstraint[n] = model.loadGroup[n] >= 0 ? encodeConstraint(kLoadedNode, model.loadGroup[n], anchored)
                                                         : encodeConstraint(kFreeNode, 0, anchored);
        break;
    }
  }
  for (SlidingFieldTable& table : tables) data.surfaceBrickTables.push_back(std::move(table.brickTable));
  return data;
}

}  // namespace hexflesh::solver
