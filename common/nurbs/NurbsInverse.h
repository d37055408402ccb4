#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/nurbs/NurbsVolume.h"
#include "hexflesh/nurbs/NurbsVolumeEvaluator.h"

namespace hexflesh {

/// Settings of the inversion x -> u = V^-1(x).
struct NurbsInverseOptions {
  double tolerance = 1e-9;  ///< mm: converged when |x - V(u)| <= tolerance
  int maxIterations = 40;   ///< Newton steps per start before the start counts as failed
  int coldStarts = 4;       ///< lattice points tried, nearest first, before a sample counts as failed
  /// Throws Error naming the option if a value is out of range.
  void check() const;
};

/// Outcome of one inversion.
enum class NurbsInverseStatus : std::uint8_t {
  Converged,     ///< |x - V(u)| <= tolerance with u in the domain
  Outside,       ///< x lies outside the volume: Newton stopped on a boundary face (the surface, or an end of
                 ///< the along direction) at a point where x - V(u) points out of the volume, within about
                 ///< 3 degrees of the face normal
  NotConverged,  ///< no start reached the tolerance within the iteration cap
};

/// u = V^-1(x) with what the fibres stage needs next: the point and Jacobian at u.
struct NurbsInverse {
  Eigen::Vector3d parameter = Eigen::Vector3d::Zero();  ///< u; for Outside the boundary point nearest found
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      ///< V(parameter), mm
  Eigen::Matrix3d jacobian = Eigen::Matrix3d::Zero();   ///< column a = dV/du_a at parameter
  double residual = 0.0;                                ///< |x - point|, mm
  int iterations = 0;                                   ///< Newton steps taken in this call (over all starts)
  int evaluations = 0;                                  ///< evaluations of V and its Jacobian in this call
  NurbsInverseStatus status = NurbsInverseStatus::NotConverged;
  bool converged() const { return status == NurbsInverseStatus::Converged; }
};

/// Everything an inversion precomputes once per volume (libigl-style precompute / apply split): the
/// fast evaluator, and a lattice of parametric samples and their images with a k-d tree over the
/// images, to start inversions from the nearest one.
struct NurbsInverseLattice {
  NurbsVolumeEvaluator evaluator;           ///< the volume, ready for the hot loop
  std::array<int, 3> samples{0, 0, 0};      ///< samples per direction
  std::vector<Eigen::Vector3d> parameters;  ///< lattice parameters, in k-d tree order
  std::vector<Eigen::Vector3d> points;      ///< V(parameters), same order
  std::vector<std::uint8_t> splitAxis;      ///< per tree node (indexed by its middle element)
  /// Per knot span of the domain (one per non-empty span in each direction), the bounding box of the
  /// control points that span depends on: by the convex hull property (positive weights) the volume
  /// over the span lies inside it, so a point outside every box is outside the volume.
  std::vector<Eigen::AlignedBox3d> spanBoxes;
  Eigen::AlignedBox3d bounds;  ///< of all span boxes
};

/// Whether x lies in some span's box of control points (NurbsInverseLattice::spanBoxes); false proves
/// that x is outside the volume.
bool mayLieInNurbsVolume(const NurbsInverseLattice& lattice, const Eigen::Vector3d& x);

/// Samples V on a lattice of parameters: every direction at the centres of `samples` equal parameter
/// intervals (the closed direction at their starts, as it wraps). samples[d] = 0 picks 4 per knot span
/// (at least 8) for directions 0 and 1 and 4 for direction 2.
/// @param[in] volume   a valid volume
/// @param[in] samples  lattice size per direction, or zeros for the default
NurbsInverseLattice buildNurbsInverseLattice(const NurbsVolume& volume, std::array<int, 3> samples = {0, 0, 0});

/// Indices (into lattice.parameters) of the `count` lattice points nearest to x, nearest first.
std::vector<int> nearestLatticePoints(const NurbsInverseLattice& lattice, const Eigen::Vector3d& x, int count);

/// One Newton-Raphson run from `start`, without fallbacks: the building block of the two functions
/// below, public so that tests can start it anywhere. Each step solves J du = x - V(u) (3x3; damped
/// least squares where J is near singular, as next to the central curve), fixes the directions whose
/// bound the step would leave (active set; solves for the others by least squares), limits the step,
/// backtracks until |x - V| decreases, wraps the closed direction and clamps the others; crossing the
/// collapsed end (the central curve) continues on the opposite side, half a turn round the closed
/// direction. Near the central curve, where Newton in (around, depth) behaves like polar coordinates at
/// their pole, an iteration that fails to halve the residual re-seeds the angle and depth from 16
/// directions round the central point (at most twice per run). Stops when converged, when stationary on a boundary face
/// with x - V pointing outwards (Outside), when no decrease can be found or at the iteration cap (NotConverged).
/// @param[in] evaluator  the volume (NurbsInverseLattice::evaluator)
/// @param[in] x          spatial point, mm
/// @param[in] start      starting parameter (wrapped and clamped into the domain first)
NurbsInverse newtonInvertNurbsVolume(const NurbsVolumeEvaluator& evaluator, const Eigen::Vector3d& x,
                                     const Eigen::Vector3d& start, const NurbsInverseOptions& options);

/// V^-1(x) from a cold start: Newton from the nearest lattice point, then from the next nearest up to
/// options.coldStarts. A point outside every span box (mayLieInNurbsVolume) is Outside at once, with
/// the parameter, point and Jacobian of its nearest lattice point and no Newton step. Returns the first converged run; if none converges, Outside if some run ended
/// Outside (the one with the smallest residual), else NotConverged. iterations and evaluations add up
/// all runs.
/// @param[in] lattice  from buildNurbsInverseLattice(volume)
/// @param[in] x        spatial point, mm
NurbsInverse invertNurbsVolume(const NurbsInverseLattice& lattice, const Eigen::Vector3d& x,
                               const NurbsInverseOptions& options);

/// V^-1(x) warm-started from the inversion of a nearby point (for example the previous sample on the
/// same line): the start is the neighbour's parameter plus one Newton step with the neighbour's
/// Jacobian, u0 = u_n + J_n^-1 (x - V(u_n)), which costs no evaluation. If that run does not converge,
/// falls back to invertNurbsVolume (its work is added to iterations and evaluations). A point outside
/// every span box is answered as by invertNurbsVolume, without Newton.
/// @param[in] lattice    from buildNurbsInverseLattice(volume)
/// @param[in] x          spatial point, mm
/// @param[in] neighbour  a result of an earlier inversion in the same volume (any status)
NurbsInverse invertNurbsVolumeFrom(const NurbsInverseLattice& lattice, const Eigen::Vector3d& x,
                                   const NurbsInverse& neighbour, const NurbsInverseOptions& options);

}  // namespace hexflesh
