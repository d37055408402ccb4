#include "hexflesh/fibres/HarmonicFibreField.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/winding/WindingNumberTree.h"

namespace hexflesh {
namespace {

using Cell = std::array<std::int64_t, 3>;

/// The field's cells: cell (i, j, k) spans corner + [i, i + 1] × spacing along x, and so on; x fastest.
struct CellGrid {
  Eigen::Vector3d corner;
  double spacing;
  Cell size;

  std::int64_t count() const { return size[0] * size[1] * size[2]; }
  bool contains(const Cell& c) const {
    return c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < size[0] && c[1] < size[1] && c[2] < size[2];
  }
  std::int64_t index(const Cell& c) const { return c[0] + size[0] * (c[1] + size[1] * c[2]); }
  Eigen::Vector3d centre(const Cell& c) const {
    return corner +
           spacing * (Eigen::Vector3d(double(c[0]), double(c[1]), double(c[2])) + Eigen::Vector3d::Constant(0.5));
  }
  /// x's position in cell units, cell i spanning [i, i + 1).
  Eigen::Vector3d local(const Eigen::Vector3d& x) const { return (x - corner) / spacing; }
  Cell cellOf(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d u = local(x);
    return {std::int64_t(std::floor(u[0])), std::int64_t(std::floor(u[1])), std::int64_t(std::floor(u[2]))};
  }
};

/// The cells of a mesh's bounding box with one cell to spare on every side, placed by the mesh and the
/// spacing alone.
CellGrid placeGrid(const SurfaceMesh& mesh, double spacing) {
  Eigen::Vector3d low = mesh.vertices.front(), high = low;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    if (!v.allFinite()) throw Error(fmt::format("muscle '{}': a vertex has a non-finite coordinate", mesh.name));
    low = low.cwiseMin(v);
    high = high.cwiseMax(v);
  }
  CellGrid grid{Eigen::Vector3d::Zero(), spacing, {}};
  Eigen::Vector3d size;
  for (int d = 0; d < 3; ++d) {
    grid.corner[d] = std::floor(low[d] / spacing) * spacing - spacing;
    size[d] = std::floor((high[d] - grid.corner[d]) / spacing) + 2;
  }
  // Inside cells are numbered in 32 bits.
  if (size.prod() > double(std::numeric_limits<std::int32_t>::max()))
    throw Error(
        fmt::format("muscle '{}': a field of {} mm cells over its bounding box would have {:.3g} cells, more "
                    "than 2^31 - 1; give a larger spacing",
                    mesh.name, spacing, size.prod()));
  for (int d = 0; d < 3; ++d) grid.size[std::size_t(d)] = std::int64_t(size[d]);
  return grid;
}

/// The cells whose centre is inside the mesh, numbered in grid order.
struct InsideCells {
  CellGrid grid;
  std::vector<std::int32_t> number;  ///< per grid cell: its index among the inside cells, or −1
  std::vector<Cell> cells;           ///< per inside cell

  /// The inside cell one step (±1) along axis from inside cell c, or −1.
  std::int32_t neighbour(std::int32_t c, int axis, int step) const {
    Cell n = cells[std::size_t(c)];
    n[std::size_t(axis)] += step;
    return grid.contains(n) ? number[std::size_t(grid.index(n))] : -1;
  }
};

/// Per cell, whether some triangle's bounding box, grown by a cell, reaches it: the cells the surface
/// may pass through or between the centres of.
std::vector<std::uint8_t> cellsNearTheSurface(const SurfaceMesh& mesh, const CellGrid& grid) {
  std::vector<std::uint8_t> near(std::size_t(grid.count()), 0);
  for (const auto& t : mesh.triangles) {
    Eigen::Vector3d low = mesh.vertices[std::size_t(t[0])], high = low;
    for (int c = 1; c < 3; ++c) {
      low = low.cwiseMin(mesh.vertices[std::size_t(t[c])]);
      high = high.cwiseMax(mesh.vertices[std::size_t(t[c])]);
    }
    const Cell first = grid.cellOf(low - Eigen::Vector3d::Constant(grid.spacing)),
               last = grid.cellOf(high + Eigen::Vector3d::Constant(grid.spacing));
    Cell from, to;
    for (std::size_t d = 0; d < 3; ++d) {
      from[d] = std::clamp<std::int64_t>(first[d], 0, grid.size[d] - 1);
      to[d] = std::clamp<std::int64_t>(last[d], 0, grid.size[d] - 1);
    }
    for (std::int64_t k = from[2]; k <= to[2]; ++k)
      for (std::int64_t j = from[1]; j <= to[1]; ++j)
        for (std::int64_t i = from[0]; i <= to[0]; ++i) near[std::size_t(grid.index({i, j, k}))] = 1;
  }
  return near;
}

/// The regions of face-connected cells away from the surface, each one winding-number query's worth:
/// two such neighbours cannot have the surface between their centres (a triangle crossing the segment
/// would reach both), so off a closed surface a region shares one integer winding number. Per cell:
/// its region, or −1 for a cell near the surface; `firsts` gets each region's first cell in grid order.
std::vector<std::int32_t> regionsAwayFromTheSurface(const CellGrid& grid, const std::vector<std::uint8_t>& near,
                                                    std::vector<std::int64_t>& firsts) {
  std::vector<std::int32_t> region(near.size(), -1);
  std::vector<std::int64_t> stack;
  for (std::int64_t start = 0; start < grid.count(); ++start) {
    if (near[std::size_t(start)] || region[std::size_t(start)] >= 0) continue;
    const std::int32_t label = std::int32_t(firsts.size());
    firsts.push_back(start);
    region[std::size_t(start)] = label;
    stack.push_back(start);
    while (!stack.empty()) {
      const std::int64_t at = stack.back();
      stack.pop_back();
      const Cell c{at % grid.size[0], (at / grid.size[0]) % grid.size[1], at / (grid.size[0] * grid.size[1])};
      for (std::size_t axis = 0; axis < 3; ++axis)
        for (const int step : {-1, 1}) {
          Cell n = c;
          n[axis] += step;
          if (!grid.contains(n)) continue;
          const std::int64_t index = grid.index(n);
          if (near[std::size_t(index)] || region[std::size_t(index)] >= 0) continue;
          region[std::size_t(index)] = label;
          stack.push_back(index);
        }
    }
  }
  return region;
}

InsideCells classifyCells(const SurfaceMesh& mesh, const CellGrid& grid) {
  InsideCells inside{grid, std::vector<std::int32_t>(std::size_t(grid.count()), -1), {}};
  const WindingNumberTree winding(mesh);
  // Off a closed surface one query decides each region away from it; the same answer as per cell, and
  // far fewer queries over a thin sheet's bounding box. An open surface's winding number varies off it:
  // every cell is asked then.
  std::vector<std::uint8_t> near(std::size_t(grid.count()), 1);
  std::vector<std::int64_t> firsts;
  std::vector<std::int32_t> region(near.size(), -1);
  if (analyseTopology(mesh).closed()) {
    near = cellsNearTheSurface(mesh, grid);
    region = regionsAwayFromTheSurface(grid, near, firsts);
  }
  std::vector<std::uint8_t> regionInside(firsts.size(), 0);
  const auto centreOf = [&](std::int64_t index) {
    return grid.centre({index % grid.size[0], (index / grid.size[0]) % grid.size[1], index / (grid.size[0] * grid.size[1])});
  };
  // Each query writes only its own entry, so the thread count changes nothing.
  tbb::parallel_for(std::size_t{0}, firsts.size(),
                    [&](std::size_t r) { regionInside[r] = winding(centreOf(firsts[r])) >= 0.5; });
  tbb::parallel_for(std::int64_t{0}, grid.count(), [&](std::int64_t index) {
    const bool isInside = near[std::size_t(index)] ? winding(centreOf(index)) >= 0.5
                                                   : bool(regionInside[std::size_t(region[std::size_t(index)])]);
    if (isInside) inside.number[std::size_t(index)] = 0;
  });
  for (std::int64_t k = 0; k < grid.size[2]; ++k)
    for (std::int64_t j = 0; j < grid.size[1]; ++j)
      for (std::int64_t i = 0; i < grid.size[0]; ++i) {
        std::int32_t& number = inside.number[std::size_t(grid.index({i, j, k}))];
        if (number < 0) continue;
        number = std::int32_t(inside.cells.size());
        inside.cells.push_back({i, j, k});
      }
  if (inside.cells.empty())
    throw Error(
        fmt::format("muscle '{}': no cell centre of a {} mm field lies inside it (the muscle is thinner than "
                    "a cell, or its surface is open or inside out); give a smaller spacing",
                    mesh.name, grid.spacing));
  return inside;
}

/// The inside cell whose centre is nearest to x (the lowest index among equals), searched in shells of
/// cells round x's cell: a cell r shells out is at least (r − ½) cells from x.
std::int32_t nearestInsideCell(const InsideCells& inside, const Eigen::Vector3d& x) {
  const CellGrid& grid = inside.grid;
  const Cell home = grid.cellOf(x);
  const std::int64_t shells = *std::max_element(grid.size.begin(), grid.size.end());
  std::int32_t best = -1;
  double bestSquared = std::numeric_limits<double>::infinity();
  for (std::int64_t r = 0; r <= shells; ++r) {
    const double reach = (double(r) - 0.5) * grid.spacing;
    if (best >= 0 && reach > 0 && reach * reach > bestSquared) break;
    for (std::int64_t dk = -r; dk <= r; ++dk)
      for (std::int64_t dj = -r; dj <= r; ++dj) {
        const bool onShell = std::abs(dk) == r || std::abs(dj) == r;
        for (std::int64_t di = -r; di <= r; di += onShell ? 1 : 2 * r) {
          const Cell c{home[0] + di, home[1] + dj, home[2] + dk};
          if (!grid.contains(c)) continue;
          const std::int32_t n = inside.number[std::size_t(grid.index(c))];
          if (n < 0) continue;
          const double squared = (grid.centre(c) - x).squaredNorm();
          if (squared < bestSquared || (squared == bestSquared && n < best)) {
            best = n;
            bestSquared = squared;
          }
        }
      }
  }
  return best;
}

constexpr std::int8_t kFree = -1, kOrigin = 0, kInsertion = 1;  ///< a cell's role; a held cell's value

const char* regionName(std::int8_t region) { return region == kOrigin ? "origin" : "insertion"; }

void checkRegion(const SurfaceMesh& mesh, const std::vector<std::int32_t>& vertices, std::int8_t region) {
  if (vertices.empty())
    throw Error(fmt::format("muscle '{}': the {} region is empty; give the indices of its vertices", mesh.name,
                            regionName(region)));
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (vertices[i] < 0 || std::size_t(vertices[i]) >= mesh.vertices.size())
      throw Error(
          fmt::format("muscle '{}': {} vertex {} (entry {} of the region) is out of range: the mesh has {} "
                      "vertices; give indices below that",
                      mesh.name, regionName(region), vertices[i], i, mesh.vertices.size()));
}

/// Marks the cells that hold the region's vertices, or the nearest inside cell where a vertex's cell
/// is outside, as held at the region's value.
void holdRegion(const SurfaceMesh& mesh, const InsideCells& inside, const std::vector<std::int32_t>& vertices,
                std::int8_t region, std::vector<std::int8_t>& role) {
  const CellGrid& grid = inside.grid;
  for (const std::int32_t v : vertices) {
    const Eigen::Vector3d& x = mesh.vertices[std::size_t(v)];
    const Cell home = grid.cellOf(x);
    std::int32_t c = grid.contains(home) ? inside.number[std::size_t(grid.index(home))] : -1;
    if (c < 0) c = nearestInsideCell(inside, x);
    if (role[std::size_t(c)] == region) continue;
    if (role[std::size_t(c)] != kFree) {
      const Eigen::Vector3d centre = grid.centre(inside.cells[std::size_t(c)]);
      throw Error(fmt::format(
          "muscle '{}': origin and insertion regions touch: the {} mm cell at ({:.3f}, {:.3f}, "
          "{:.3f}) mm holds {} vertex {} and a vertex of the {}; give regions more than a cell "
          "apart, or a smaller spacing",
          mesh.name, grid.spacing, centre.x(), centre.y(), centre.z(), regionName(region), v, regionName(1 - region)));
    }
    role[std::size_t(c)] = region;
  }
}

/// Per inside cell, the index of its connected component (6-connectivity), numbered in cell order.
std::vector<std::int32_t> labelComponents(const InsideCells& inside, std::int32_t& components) {
  std::vector<std::int32_t> component(inside.cells.size(), -1), stack;
  components = 0;
  for (std::int32_t seed = 0; seed < std::int32_t(inside.cells.size()); ++seed) {
    if (component[std::size_t(seed)] >= 0) continue;
    component[std::size_t(seed)] = components;
    stack.push_back(seed);
    while (!stack.empty()) {
      const std::int32_t c = stack.back();
      stack.pop_back();
      for (int axis = 0; axis < 3; ++axis)
        for (const int step : {-1, 1}) {
          const std::int32_t n = inside.neighbour(c, axis, step);
          if (n < 0 || component[std::size_t(n)] >= 0) continue;
          component[std::size_t(n)] = components;
          stack.push_back(n);
        }
    }
    ++components;
  }
  return component;
}

/// Per inside cell, whether its component holds both regions. A component that holds one region only
/// is a fragment the voxels cut off (a sliver of a thin sheet, a cell at the rim) and gets no value,
/// unless no component holds both: then the regions are not connected through the muscle, an error.
std::vector<bool> reachedCells(const SurfaceMesh& mesh, const InsideCells& inside,
                               const std::vector<std::int8_t>& role) {
  std::int32_t components = 0;
  const std::vector<std::int32_t> component = labelComponents(inside, components);
  std::vector<std::int64_t> cells(std::size_t(components), 0), held[2] = {cells, cells};
  for (std::size_t c = 0; c < component.size(); ++c) {
    ++cells[std::size_t(component[c])];
    if (role[c] != kFree) ++held[role[c]][std::size_t(component[c])];
  }
  auto holdsBoth = [&](std::size_t part) { return held[kOrigin][part] > 0 && held[kInsertion][part] > 0; };
  bool connected = false;
  for (std::size_t part = 0; part < std::size_t(components); ++part) connected = connected || holdsBoth(part);
  for (std::int32_t p = 0; p < components && !connected; ++p) {
    const std::size_t part = std::size_t(p);
    if (held[kOrigin][part] == 0 && held[kInsertion][part] == 0) continue;
    const std::int8_t present = held[kOrigin][part] > 0 ? kOrigin : kInsertion;
    const std::size_t first = std::size_t(std::find(component.begin(), component.end(), p) - component.begin());
    const Eigen::Vector3d at = inside.grid.centre(inside.cells[first]);
    throw Error(
        fmt::format("muscle '{}': the origin and insertion regions are not connected through the muscle: a "
                    "connected part of {} inside cells (one at ({:.3f}, {:.3f}, {:.3f}) mm) holds {} {} cells "
                    "but no {} cell, and no part holds both; give {} vertices on that part too, leave its {} "
                    "vertices out, or give a smaller spacing if the muscle narrows below a {} mm cell",
                    mesh.name, cells[part], at.x(), at.y(), at.z(), held[present][part], regionName(present),
                    regionName(1 - present), regionName(1 - present), regionName(present), inside.grid.spacing));
  }
  std::vector<bool> reached(component.size());
  for (std::size_t c = 0; c < component.size(); ++c) reached[c] = holdsBoth(std::size_t(component[c]));
  return reached;
}

/// Σ over inside neighbours n of (u_c − u_n) = 0 for every free reached cell c, the held neighbours'
/// values on the right-hand side: symmetric positive definite, since every reached component has held
/// cells.
struct LaplaceSystem {
  std::vector<std::int32_t> row;  ///< per inside cell: its unknown, or −1 where held or unreached
  Eigen::SparseMatrix<double> matrix;
  Eigen::VectorXd rhs;
};

LaplaceSystem assembleLaplace(const InsideCells& inside, const std::vector<std::int8_t>& role,
                              const std::vector<bool>& reached) {
  LaplaceSystem system;
  system.row.assign(inside.cells.size(), -1);
  std::int32_t rows = 0;
  for (std::size_t c = 0; c < inside.cells.size(); ++c)
    if (reached[c] && role[c] == kFree) system.row[c] = rows++;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(7 * std::size_t(rows));
  system.rhs = Eigen::VectorXd::Zero(rows);
  for (std::int32_t c = 0; c < std::int32_t(inside.cells.size()); ++c) {
    const std::int32_t row = system.row[std::size_t(c)];
    if (row < 0) continue;
    int degree = 0;
    for (int axis = 0; axis < 3; ++axis)
      for (const int step : {-1, 1}) {
        const std::int32_t n = inside.neighbour(c, axis, step);
        if (n < 0) continue;
        ++degree;
        if (system.row[std::size_t(n)] >= 0)
          entries.emplace_back(row, system.row[std::size_t(n)], -1.0);
        else
          system.rhs[row] += role[std::size_t(n)];
      }
    entries.emplace_back(row, row, double(degree));
  }
  system.matrix.resize(rows, rows);
  system.matrix.setFromTriplets(entries.begin(), entries.end());
  return system;
}

/// Per inside cell, the field: the held cells' values, the solution at the free reached cells, NaN at
/// the unreached ones.
std::vector<double> solveLaplace(const SurfaceMesh& mesh, const InsideCells& inside,
                                 const std::vector<std::int8_t>& role, const std::vector<bool>& reached,
                                 const HarmonicFieldOptions& options, HarmonicFieldStatistics& statistics) {
  const LaplaceSystem system = assembleLaplace(inside, role, reached);
  std::vector<double> values(inside.cells.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t c = 0; c < values.size(); ++c)
    if (reached[c] && role[c] != kFree) values[c] = role[c];
  if (system.rhs.size() == 0) return values;
  // Measured on a 4 × 3 × 20 mm box at 0.13 mm (109,802 cells, 2 busy cores), to a residual of 1e-10:
  // incomplete Cholesky in natural order 163 iterations, 0.41 s; the same factor in AMD order 275
  // iterations, 1.3 s; Jacobi 382 iterations, 0.40 s; SimplicialLDLT 36 s to factor. Natural order needs
  // the fewest iterations, which grow with a muscle's length in cells. Eigen runs it on one thread, its
  // sums in one fixed order: the same bits for any thread count.
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                           Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::NaturalOrdering<int>>>
      solver;
  solver.setTolerance(options.tolerance);
  solver.setMaxIterations(options.maxIterations);
  solver.compute(system.matrix);
  const Eigen::VectorXd u = solver.solve(system.rhs);
  statistics.iterations = int(solver.iterations());
  statistics.residual = solver.error();
  if (solver.info() != Eigen::Success)
    throw Error(
        fmt::format("muscle '{}': the harmonic field of {} free cells did not converge in {} conjugate-gradient "
                    "iterations (relative residual {:.3g}, tolerance {:.3g}); give a larger maxIterations or "
                    "tolerance, or a larger spacing",
                    mesh.name, system.rhs.size(), statistics.iterations, statistics.residual, options.tolerance));
  for (std::size_t c = 0; c < values.size(); ++c)
    if (system.row[c] >= 0) values[c] = u[system.row[c]];
  return values;
}

/// Per inside cell with a value, its gradient (per mm): central differences where both neighbours along
/// an axis are inside, one-sided where one is, zero where none is. A reached cell's inside neighbours are
/// in its component, so they have values too.
std::vector<Eigen::Vector3d> cellGradients(const InsideCells& inside, const std::vector<double>& values) {
  std::vector<Eigen::Vector3d> gradients(inside.cells.size(), Eigen::Vector3d::Zero());
  const double h = inside.grid.spacing;
  for (std::int32_t c = 0; c < std::int32_t(values.size()); ++c) {
    if (std::isnan(values[std::size_t(c)])) continue;
    for (int axis = 0; axis < 3; ++axis) {
      const std::int32_t below = inside.neighbour(c, axis, -1), above = inside.neighbour(c, axis, 1);
      const double low = below >= 0 ? values[std::size_t(below)] : values[std::size_t(c)];
      const double high = above >= 0 ? values[std::size_t(above)] : values[std::size_t(c)];
      const int steps = (below >= 0) + (above >= 0);
      if (steps > 0) gradients[std::size_t(c)][axis] = (high - low) / (steps * h);
    }
  }
  return gradients;
}

std::int64_t countRole(const std::vector<std::int8_t>& role, std::int8_t which) {
  return std::count(role.begin(), role.end(), which);
}

}  // namespace

void HarmonicFieldOptions::check() const {
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw Error(fmt::format("harmonic fibre field: spacing {} mm must be positive", spacing));
  if (!(tolerance > 0.0) || !(tolerance < 1.0))
    throw Error(fmt::format("harmonic fibre field: tolerance {} must be in (0, 1)", tolerance));
  if (maxIterations < 1)
    throw Error(fmt::format("harmonic fibre field: maxIterations {} must be at least 1", maxIterations));
}

HarmonicFibreField::HarmonicFibreField(const SurfaceMesh& mesh, const std::vector<std::int32_t>& originVertices,
                                       const std::vector<std::int32_t>& insertionVertices,
                                       const HarmonicFieldOptions& options) {
  options.check();
  checkRegion(mesh, originVertices, kOrigin);
  checkRegion(mesh, insertionVertices, kInsertion);
  InsideCells inside = classifyCells(mesh, placeGrid(mesh, options.spacing));
  std::vector<std::int8_t> role(inside.cells.size(), kFree);
  holdRegion(mesh, inside, originVertices, kOrigin, role);
  holdRegion(mesh, inside, insertionVertices, kInsertion, role);
  const std::vector<bool> reached = reachedCells(mesh, inside, role);
  statistics_.cells = std::int64_t(inside.cells.size());
  statistics_.originCells = countRole(role, kOrigin);
  statistics_.insertionCells = countRole(role, kInsertion);
  statistics_.unreachedCells = std::count(reached.begin(), reached.end(), false);
  values_ = solveLaplace(mesh, inside, role, reached, options, statistics_);
  gradients_ = cellGradients(inside, values_);
  spacing_ = inside.grid.spacing;
  corner_ = inside.grid.corner;
  size_ = inside.grid.size;
  inside_ = std::move(inside.number);
}

std::int32_t HarmonicFibreField::valuedCell(std::int64_t i, std::int64_t j, std::int64_t k) const {
  const CellGrid grid{corner_, spacing_, size_};
  if (!grid.contains({i, j, k})) return -1;
  const std::int32_t c = inside_[std::size_t(grid.index({i, j, k}))];
  return c >= 0 && !std::isnan(values_[std::size_t(c)]) ? c : -1;
}

std::int32_t HarmonicFibreField::nearestValuedCell(const Eigen::Vector3d& x) const {
  const CellGrid grid{corner_, spacing_, size_};
  // Centres within one spacing of x lie in the 4 × 4 × 4 cells round the 8 that surround it.
  const Cell base = grid.cellOf(x - Eigen::Vector3d::Constant(0.5 * spacing_));
  std::int32_t best = -1;
  double bestSquared = spacing_ * spacing_;
  for (std::int64_t k = base[2] - 1; k <= base[2] + 2; ++k)
    for (std::int64_t j = base[1] - 1; j <= base[1] + 2; ++j)
      for (std::int64_t i = base[0] - 1; i <= base[0] + 2; ++i) {
        const std::int32_t c = valuedCell(i, j, k);
        if (c < 0) continue;
        const double squared = (grid.centre({i, j, k}) - x).squaredNorm();
        if (squared < bestSquared || (squared == bestSquared && (best < 0 || c < best))) {
          best = c;
          bestSquared = squared;
        }
      }
  return best;
}

bool HarmonicFibreField::interpolate(const Eigen::Vector3d& x, Sample& sample) const {
  const CellGrid grid{corner_, spacing_, size_};
  // In units of cells from the first centre; no centre within one spacing beyond [−1, size].
  const Eigen::Vector3d u = grid.local(x) - Eigen::Vector3d::Constant(0.5);
  for (int d = 0; d < 3; ++d)
    if (!(u[d] >= -1.0 && u[d] <= double(size_[std::size_t(d)]))) return false;
  const Cell base{std::int64_t(std::floor(u[0])), std::int64_t(std::floor(u[1])), std::int64_t(std::floor(u[2]))};
  const Eigen::Vector3d t = u - Eigen::Vector3d(double(base[0]), double(base[1]), double(base[2]));
  double weights = 0;
  Sample sum;
  for (int corner = 0; corner < 8; ++corner) {
    const int di = corner & 1, dj = (corner >> 1) & 1, dk = corner >> 2;
    const std::int32_t c = valuedCell(base[0] + di, base[1] + dj, base[2] + dk);
    if (c < 0) continue;
    const double w = (di ? t[0] : 1 - t[0]) * (dj ? t[1] : 1 - t[1]) * (dk ? t[2] : 1 - t[2]);
    weights += w;
    sum.value += w * values_[std::size_t(c)];
    sum.gradient += w * gradients_[std::size_t(c)];
  }
  if (weights > 0) {
    sample.value = sum.value / weights;
    sample.gradient = sum.gradient / weights;
  } else {
    const std::int32_t c = nearestValuedCell(x);
    if (c < 0) return false;
    sample.value = values_[std::size_t(c)];
    sample.gradient = gradients_[std::size_t(c)];
  }
  return sample.gradient.norm() * spacing_ >= 1e-12;
}

bool HarmonicFibreField::direction(const Eigen::Vector3d& x, Eigen::Vector3d& direction) const {
  Sample sample;
  if (!interpolate(x, sample)) return false;
  direction = sample.gradient.normalized();
  return true;
}

double HarmonicFibreField::value(const Eigen::Vector3d& x) const {
  Sample sample;
  return interpolate(x, sample) ? sample.value : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace hexflesh
