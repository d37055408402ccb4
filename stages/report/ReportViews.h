#pragma once
// The choices behind the pictures that need no renderer: the cut plane, the camera direction, which
// fibres get a glyph and the stress on a bound surface. Lengths in mm, stress in MPa.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hexflesh/solver/SolverModel.h"

namespace hexflesh::report {

using Vec3 = std::array<double, 3>;

struct Box {
  Vec3 lo{0, 0, 0}, hi{0, 0, 0};
  Vec3 centre() const { return {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2}; }
  double extent(int axis) const { return hi[axis] - lo[axis]; }
};

/// Bounding box of `points` (which must not be empty).
Box boundingBox(const std::vector<Vec3>& points);

/// A planar cut at `at` across grid axis `axis`, seen with `horizontal` to the right and `vertical` up.
struct CutPlane {
  int axis = 0;
  double at = 0;  ///< mm
  int horizontal = 1, vertical = 2;
};

/// The cut: across `axis` if given, else across the longest axis of `box` (the first of equal ones),
/// so that the plane holds the thinnest axis and shows the layers; at `at` if given, else through the
/// centre of `box`. The plane's vertical is the in-plane axis closest to `up`, the other horizontal.
/// Throws Error if `at` lies outside the box along the axis.
CutPlane chooseCut(const Box& box, std::optional<int> axis, std::optional<double> at, const Vec3& up);

/// Ids of the elements whose voxel the plane crosses (a plane on a voxel face takes the voxels above
/// it, those whose lowest corner is on the plane), ascending.
std::vector<std::int32_t> cutElements(const solver::SolverModel& model, const CutPlane& cut);

/// Where the camera looks from: the unit direction from the model's centre towards the camera, and
/// the unit up vector, orthogonal to it.
struct ViewDirection {
  Vec3 towardsCamera{0, 0, 1}, up{0, 1, 0};
};

/// The camera for the 3-D pictures. With `view` given: from that side, `up` made orthogonal to it
/// (Error if they are parallel). Otherwise from the side the bound surfaces face (`facing`, their
/// area-weighted mean normal), raised: a surface facing up or down (within 45° of ±z) is seen from 55°
/// above the horizontal and 30° round from −y, any other from 20° above the direction it faces;
/// without a facing direction (closed or no surfaces), from −y, 20° above; up is `up` (default +z).
ViewDirection chooseView(const std::optional<Vec3>& facing, const std::optional<Vec3>& view, const Vec3& up);

/// Area-weighted mean outward normal of the bound surfaces at rest, normalised; nullopt when the
/// model has no bound surface or the normals cancel (a closed surface).
std::optional<Vec3> facingDirection(const solver::SolverModel& model);

/// A fibre glyph: the element, its muscle, its centre and unit direction.
struct FibreGlyph {
  std::int32_t element = 0, muscle = 0;
  Vec3 centre{}, direction{};
};

/// The glyphs of the fibre picture. Of the (element, muscle) pairs with weight > `minWeight`, one per
/// cell of a lattice of `stride`³ voxels and muscle: the heaviest (ties: lowest element). `stride` is
/// the smallest that puts about `alongLongest` glyphs along the longest extent of the muscles' elements
/// and at most `maxGlyphs` in all. Sorted by muscle, then element.
/// @param[out] stride  the lattice spacing chosen, voxels
std::vector<FibreGlyph> chooseFibreGlyphs(const solver::SolverModel& model, double minWeight, int alongLongest,
                                          std::size_t maxGlyphs, int* stride);

/// Von Mises stress at each vertex of `surface`: the element stresses averaged to the nodes (each
/// node the mean of its elements'), then interpolated trilinearly in the vertex's element with its
/// binding weights (paper eq. 6), so the colour is continuous across element faces.
/// @param[in] vonMises  E element stresses, MPa
/// @return V stresses, MPa
std::vector<double> surfaceStress(const solver::SolverModel& model, const solver::BoundSurface& surface,
                                  const std::vector<float>& vonMises);

/// The upper end of the stress colour scale: the 99th percentile of `values` (robust against a few
/// extreme vertices at sharp features), rounded up to two significant digits; 1e-6 MPa if all are 0.
double stressScaleTop(const std::vector<double>& values);

}  // namespace hexflesh::report
