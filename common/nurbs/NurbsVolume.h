#pragma once
#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "hexflesh/nurbs/NurbsSurface.h"

namespace hexflesh {

/// A trivariate NURBS volume V(u) = sum_ijk R_ijk(u) c_ijk (paper equation 5), positions in mm.
/// Volumes made by makeNurbsVolumeFromSurface use the directions (0 around, 1 along, 2 depth).
struct NurbsVolume {
  std::string name;                          ///< muscle name, for messages
  std::array<int, 3> degrees{3, 3, 1};       ///< p0, p1, p2, each 1..kMaxNurbsDegree
  std::array<int, 3> counts{0, 0, 0};        ///< n0, n1, n2 control points per direction
  std::array<std::vector<double>, 3> knots;  ///< n_d + p_d + 1 non-decreasing knots per direction
  /// n0*n1*n2 homogeneous control points (w x, w y, w z, w), index i + n0*(j + n1*k)
  std::vector<Eigen::Vector4d> homogeneousControlPoints;
  int closedDirection = 0;  ///< direction that wraps around (its end equals its start), -1 for none
  int alongDirection = 1;   ///< direction along the fibres: dV/du_along (the closed one for a ring)
  /// Direction whose upper end is collapsed onto the central curve (not a boundary of the volume: an
  /// inversion that reaches it continues on the opposite side of the curve), -1 for none.
  int collapsedDirection = 2;

  int index(int i, int j, int k) const { return i + counts[0] * (j + counts[1] * k); }
  double domainStart(int direction) const { return knots[direction][degrees[direction]]; }
  double domainEnd(int direction) const { return knots[direction][counts[direction]]; }
};

/// The volume of paper Figure 7: the closed surface shrunk to its central curve.
/// Direction 0 is the surface's closed direction, 1 its along direction (both keep their degrees and
/// knots), 2 the depth: degree 1, knots {0,0,1,1}, 0 on the surface and 1 on the central curve.
/// For each control row along the closed direction (fixed along index j) a new control point C_j is the
/// mean of the row's distinct points (the wrapped repeats of a closed row are left out), with weight
/// omega_j, the mean of their weights. Layer k=0 holds the surface's points and weights, layer k=1 holds
/// C_j with weight omega_j for every i. Since the basis of direction 0 sums to one, the collapsed face
/// w = 1 is exactly the central curve C(u1) = sum_j N_j(u1) omega_j C_j / sum_j N_j(u1) omega_j for
/// any weights, and
///   V(u0,u1,w) = (1-l) S(u0,u1) + l C(u1),  l = w Omega / ((1-w) W(u0,u1) + w Omega) in [0,1],
/// with W and Omega the surface's and the central curve's weight functions: every line of constant
/// (u0,u1) is the straight segment from the surface to the central curve (l = w where the weights are
/// all one, as in fitted surfaces).
/// Linear depth is the choice because it adds no interior control points that would have to be
/// invented, it keeps the volume inside the convex hull of the surface net and its centre points, and
/// its two basis functions make the volume evaluation cheapest.
/// @param[in] surface  a valid surface (checkNurbsSurface)
/// @return the volume, named after the surface
NurbsVolume makeNurbsVolumeFromSurface(const NurbsSurface& surface);

/// Point and Jacobian of a NURBS volume (A2.2 basis with first derivatives per direction, tensor
/// contraction of the homogeneous control points, rational quotient rule). Parameters outside the
/// domain are clamped, the closed direction is wrapped. Allocates nothing; specialised code for degrees
/// 1..3 in each direction.
/// @param[in]  volume    a valid volume
/// @param[in]  u         (u0, u1, u2)
/// @param[out] point     V(u)
/// @param[out] jacobian  if not null: 3x3, column a = dV/du_a
void evaluateNurbsVolume(const NurbsVolume& volume, const Eigen::Vector3d& u, Eigen::Vector3d& point,
                         Eigen::Matrix3d* jacobian = nullptr);

/// Throws Error "<context>: <defect>" for wrong sizes, degrees, knot vectors (length != count +
/// degree + 1, decreasing, empty domain), non-positive weights or direction roles out of range.
void checkNurbsVolume(const NurbsVolume& volume, const std::string& context);

/// The central curve of a volume from makeNurbsVolumeFromSurface: V(u0, s, 1) at along parameter s.
Eigen::Vector3d nurbsVolumeCentralPoint(const NurbsVolume& volume, double along);

}  // namespace hexflesh
