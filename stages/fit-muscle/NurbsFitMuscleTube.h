#pragma once
#include <Eigen/Core>

#include <string>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/nurbs/NurbsSurface.h"

namespace hexflesh {

/// Options of fitNurbsMuscleTube (lengths in mm where they are lengths).
struct FitMuscleTubeOptions {
  int stations = 40;             ///< cross-sections cut along the centre line
  int rays = 72;                 ///< rays cast from each cross-section's centre to the mesh
  int controlPointsAround = 12;  ///< distinct control points of each closed (periodic) row
  int controlRowsAlong = 10;     ///< control rows along the muscle (<= stations)
  int degreeAround = 3;          ///< degree of the closed direction (u)
  int degreeAlong = 3;           ///< degree of the along direction (v)
  /// Fraction of the centre line's length left out at each end: the tips of a muscle have degenerate
  /// cross-sections that no tube can follow.
  double endInset = 0.05;
  /// Passes that re-cut the cross-sections perpendicular to the centre line found by the pass before
  /// (the first pass cuts perpendicular to the initial axis or the given centre line).
  int refinementPasses = 2;
  /// Throws Error naming the option (command-line spelling) that is out of range.
  void check() const;
};

/// What the fit found, for the log and the tests.
struct FitMuscleTubeReport {
  Eigen::Vector3d initialAxisPoint = Eigen::Vector3d::Zero();  ///< centroid of the mesh surface (PCA)
  Eigen::Vector3d initialAxisDirection =
      Eigen::Vector3d::Zero();                  ///< principal axis (unit), or first segment of the given line
  std::vector<Eigen::Vector3d> sectionCentres;  ///< #stations cross-section centroids of the last pass, mm
  std::vector<double> sectionMeanRadii;         ///< #stations mean ray length of the last pass, mm
  double maxFitDeviation = 0.0;  ///< largest distance from a ray hit to the fitted surface at its parameter, mm
  double rmsFitDeviation = 0.0;  ///< root mean square of the same, mm
};

/// Makes a NURBS tube surface (docs/nurbs-format.md; closed direction u, periodic; along direction v,
/// clamped) that approximates a muscle's closed surface mesh.
///  1. Centre line: the given polyline, or the principal axis (PCA of the surface, area weighted)
///     across the mesh's extent.
///  2. Cross-sections: at `stations` points equally spaced along the centre line (ends inset), the mesh
///     is cut by the plane perpendicular to the line; the section's area centroid is its centre; `rays`
///     rays in the plane, at equal angles from a rotation-minimising frame (so the rows do not twist),
///     go from the centre to the nearest crossing of the section.
///  3. Refinement: the section centres become the centre line of the next pass.
///  4. Fit: each section's hit points get a periodic degree-`degreeAround` least-squares curve of
///     `controlPointsAround` distinct control points; the rows are fitted along v by a clamped
///     degree-`degreeAlong` least-squares curve of `controlRowsAlong` rows at chord-length parameters.
/// @param[in] mesh        closed, consistently oriented muscle surface (mm); name used in messages
/// @param[in] options     checked first
/// @param[in] centreLine  #P >= 2 points of a centre polyline from one end of the muscle to the other,
///                        or empty for the principal axis
/// @param[out] report     if not null, what the fit found
/// Throws Error naming the mesh and the station where a cross-section is empty or its centre lies
/// outside it (give a centre line then), or if the mesh has no area.
NurbsSurface fitNurbsMuscleTube(const SurfaceMesh& mesh, const FitMuscleTubeOptions& options,
                                const std::vector<Eigen::Vector3d>& centreLine = {},
                                FitMuscleTubeReport* report = nullptr);

}  // namespace hexflesh
