#pragma once
#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/nurbs/NurbsVolume.h"

namespace hexflesh {

/// The shapes a muscle is fitted as (docs/stages/fit-muscle.md).
enum class MuscleShape {
  Auto,   ///< chosen from the mesh by classifyMuscleShape
  Tube,   ///< a spindle round a centre line (fitNurbsMuscleTube)
  Sheet,  ///< a thick curved surface, fibres along one of its directions (frontalis, occipitalis, procerus)
  Ring,   ///< a thick ring round an opening, fibres circling it (orbicularis oculi and oris)
  Fan,    ///< a thick sheet whose fibres converge on one end (temporalis)
};
const char* muscleShapeName(MuscleShape shape);
/// "auto", "tube", "sheet", "ring" or "fan"; throws Error naming `where` otherwise.
MuscleShape parseMuscleShape(const std::string& text, const std::string& where);

/// The vertex ids of a muscle's two attachment regions (attachmentVertices); both empty for none.
struct MuscleAttachments {
  std::vector<std::int32_t> origin, insertion;
  bool given() const { return !origin.empty() && !insertion.empty(); }
};

/// Options of fitNurbsMuscleShell.
struct FitMuscleShellOptions {
  int controlPointsAcross = 12;  ///< across the fibres (sheet, fan) or radially (ring)
  int controlPointsAlong = 12;   ///< along the fibres (sheet, fan) or round the ring (distinct, periodic)
  int degree = 3;                ///< of both surface directions; the thickness is linear
  int linesPerSpan = 6;          ///< lines cast through the sheet per knot span, in each direction
  /// Throws Error naming the option (command-line spelling) that is out of range.
  void check() const;
};

/// What the fit found, for the log and the tests.
struct FitMuscleShellReport {
  MuscleShape shape = MuscleShape::Sheet;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< area-weighted centroid of the surface, mm
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< through the thickness (unit)
  Eigen::Vector3d along = Eigen::Vector3d::Zero();   ///< in-plane fibre axis (sheet, fan; unit)
  Eigen::Vector3d apex = Eigen::Vector3d::Zero();    ///< fan: where the fibres converge, in the plane, mm
  int lines = 0, linesThrough = 0;                   ///< lines cast, and those that crossed the muscle
  double maxFitDeviation = 0, rmsFitDeviation = 0;   ///< fitted faces from the crossings, mm
  double padding = 0;                                ///< mm the faces were moved out to hold every crossing
};

/// The mesh's thickness direction: the principal axis of its area-weighted normals (Σ a n nᵀ), which
/// the two large faces of a sheet or ring dominate, signed so that its largest component is positive.
Eigen::Vector3d shellNormal(const SurfaceMesh& mesh);

/// Which shape a closed muscle mesh has: a ring if the line through its centroid along shellNormal
/// misses it and its outline surrounds the centroid; a tube if it is thick (2 × volume / area, the
/// thickness of a sheet, above a quarter of its smaller in-plane extent); a fan if it narrows to below
/// 0.4 of its widest along its main in-plane axis; else a sheet. `reason` says why.
MuscleShape classifyMuscleShape(const SurfaceMesh& mesh, std::string* reason = nullptr);

/// Fits a NURBS volume to a sheet, ring or fan muscle (docs/nurbs-format.md, the volume form).
///  1. Frame: the thickness normal n (shellNormal), the plane through the centroid across it, the
///     fibre axis in the plane: from the origin's centroid to the insertion's if given, else the
///     principal axis of the outline (sheet), its most tapering axis (fan).
///  2. Chart: a grid of lines along n through the plane: a rectangle over the outline (sheet); angle
///     and radius round the apex, found where the fan's width extrapolates to zero (fan); angle and
///     radius round the centroid between the inner and outer outline (ring).
///  3. Faces: each line's first and last crossing of the mesh are the back and front faces; where a
///     line misses the muscle (holes, the corners of the chart) the faces continue harmonically.
///  4. Fit: both faces by tensor-product least squares with the same knots (periodic round a ring),
///     moved out along n until every crossing lies between them; the volume is linear between them.
/// Directions of the volume: (0 across, 1 along, 2 thickness) for sheets and fans, (0 round, 1 radial,
/// 2 thickness) for rings, whose along direction is the closed direction 0.
/// Throws Error naming the muscle when the chart does not fit its shape (a ring without an opening, a
/// fan that does not taper, lines that miss the mesh) and what to give instead.
NurbsVolume fitNurbsMuscleShell(const SurfaceMesh& mesh, MuscleShape shape, const MuscleAttachments& attachments,
                                const FitMuscleShellOptions& options, FitMuscleShellReport* report = nullptr);

}  // namespace hexflesh
