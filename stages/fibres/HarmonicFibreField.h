#pragma once
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// Settings of a harmonic fibre field.
struct HarmonicFieldOptions {
  double spacing = 0.5;      ///< mm, edge of the field's cubic cells
  double tolerance = 1e-10;  ///< relative residual |b − Au| / |b| at which the conjugate-gradient solve stops
  int maxIterations = 5000;  ///< conjugate-gradient iterations before the solve counts as failed
  /// Throws Error naming the option if a value is out of range.
  void check() const;
};

/// Counters of one harmonic field.
struct HarmonicFieldStatistics {
  std::int64_t cells = 0;           ///< inside cells
  std::int64_t originCells = 0;     ///< inside cells held at 0
  std::int64_t insertionCells = 0;  ///< inside cells held at 1
  std::int64_t unreachedCells = 0;  ///< inside cells in a component without both regions: no value
  int iterations = 0;               ///< conjugate-gradient iterations
  double residual = 0;              ///< relative residual the solve ended at
};

/// Fibre directions of a muscle as the normalised gradient of a harmonic field (the second fibre source
/// of issue 17, the one game-engine flesh tools use): Laplace's equation on the muscle's voxels, 0 at
/// its origin and 1 at its insertion.
///
/// The field lives on a grid of cubic cells of edge `spacing` aligned with the axes, its corner at
/// floor(bbox.min / spacing) × spacing − spacing (bbox of mesh.vertices), so that it depends only on the
/// mesh and the spacing. A cell is inside when the winding number (WindingNumberTree, β = 2) at its
/// centre is at least ½. The origin's cells are the inside cells that hold an origin vertex and, for a
/// vertex whose cell is outside, the inside cell whose centre is nearest to it (the lowest cell index
/// among equals); the same for the insertion. Over the inside cells the 7-point graph Laplacian (a
/// neighbour that is not inside is left out: no flux through the muscle's surface) is solved for the
/// free cells by conjugate gradients preconditioned with an incomplete Cholesky factor, on one thread.
/// The gradient of a cell is the central difference where both neighbours along an axis are inside,
/// one-sided where one is, zero where none is. Every value is a pure function of the inputs: the same
/// bits for any thread count. Queries are thread-safe.
///
/// Accuracy: where the surface is not aligned with the axes the inside cells form a staircase whose
/// steps no flux crosses, so the directions of the first cell or two under the surface follow the steps:
/// on a ring segment 4 mm thick at 0.5 mm, 0.8° mean and 4.2° largest error 1 mm and more inside, but
/// 3.7° mean and 48° largest over all inside cells (tests/fibres/HarmonicFibreFieldTest.cpp). The surface
/// layer thins with the spacing; its largest error does not.
class HarmonicFibreField {
 public:
  /// @param[in] mesh               a closed, outward-oriented muscle surface (mm)
  /// @param[in] originVertices     indices into mesh.vertices of where the muscle starts (non-empty)
  /// @param[in] insertionVertices  indices into mesh.vertices of where it ends (non-empty, apart from the
  ///                               origin's cells)
  /// @param[in] options            grid spacing and the solve's stopping rule; checked
  /// Throws Error naming the mesh if a region is empty or holds an index out of range, no cell centre is
  /// inside (the spacing is too coarse for the muscle), the two regions share a cell, no connected
  /// component of the inside cells (6-connectivity) holds both regions, or the solve does not converge
  /// in options.maxIterations. Components that do not hold both (fragments a thin sheet's voxels cut
  /// off) get no value.
  HarmonicFibreField(const SurfaceMesh& mesh, const std::vector<std::int32_t>& originVertices,
                     const std::vector<std::int32_t>& insertionVertices, const HarmonicFieldOptions& options);

  /// The fibre direction at x: the trilinear interpolation of the cell gradients over the 8 cell centres
  /// around x, only cells with a value taken and their weights renormalised, or where none of them has a
  /// weight, the gradient of the nearest cell with a value whose centre is within one spacing of x
  /// (the lowest cell index among equals); normalised, pointing from the origin to the insertion.
  /// @param[out] direction  unit vector; unchanged where false
  /// @return false where no cell with a value is that near, or the gradient is below 1e-12 per cell (as at
  ///         the centre of a held cell whose inside neighbours are all held at its value)
  bool direction(const Eigen::Vector3d& x, Eigen::Vector3d& direction) const;

  /// The field at x (0 at the origin, 1 at the insertion), interpolated as direction() does; NaN where
  /// direction() is false.
  double value(const Eigen::Vector3d& x) const;

  const HarmonicFieldStatistics& statistics() const { return statistics_; }
  /// mm, the cells' edge.
  double spacing() const { return spacing_; }

 private:
  struct Sample {
    double value = 0;
    Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  };
  bool interpolate(const Eigen::Vector3d& x, Sample& sample) const;
  std::int32_t nearestValuedCell(const Eigen::Vector3d& x) const;
  /// The inside cell (i, j, k) if it has a value, else −1.
  std::int32_t valuedCell(std::int64_t i, std::int64_t j, std::int64_t k) const;

  double spacing_ = 0;
  Eigen::Vector3d corner_;                  ///< the grid's lowest corner, mm
  std::array<std::int64_t, 3> size_{};      ///< cells along x, y, z
  std::vector<std::int32_t> inside_;        ///< per grid cell (x fastest): its index among the inside cells, or −1
  std::vector<double> values_;              ///< per inside cell; NaN where unreached
  std::vector<Eigen::Vector3d> gradients_;  ///< per inside cell, per mm
  HarmonicFieldStatistics statistics_;
};

}  // namespace hexflesh
