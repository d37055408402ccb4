#pragma once
#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace hexflesh {

/// A NURBS surface S(u0,u1) = sum_ij R_ij(u0,u1) P_ij describing a muscle as a tube: one parametric
/// direction closes around the muscle, the other runs along it (docs/nurbs-format.md). Positions in mm.
struct NurbsSurface {
  std::string name;                            ///< muscle name, for messages
  std::array<int, 2> degrees{3, 3};            ///< p0, p1, each 1..kMaxNurbsDegree
  std::array<int, 2> counts{0, 0};             ///< n0, n1 control points per direction
  std::array<std::vector<double>, 2> knots;    ///< n_d + p_d + 1 non-decreasing knots per direction
  std::vector<Eigen::Vector3d> controlPoints;  ///< n0*n1 points, index i + n0*j (direction 0 fastest)
  std::vector<double> weights;                 ///< n0*n1 positive weights, same indexing
  int closedDirection = 0;                     ///< 0 or 1: the direction that wraps around the muscle
  int alongDirection = 1;                      ///< the other one: runs from one end of the muscle to the other

  int index(int i, int j) const { return i + counts[0] * j; }
  double domainStart(int direction) const { return knots[direction][degrees[direction]]; }
  double domainEnd(int direction) const { return knots[direction][counts[direction]]; }
};

/// How a closed direction closes (docs/nurbs-format.md, "Closed direction").
enum class NurbsClosure {
  Clamped,   ///< clamped knot vector (p+1 equal knots at each end) and the last control row equals the first
  Periodic,  ///< the last p control rows repeat the first p and the knot intervals repeat with period n-p
};

/// What is wrong with a surface, and where, so that a reader can name the line.
struct NurbsSurfaceDefect {
  enum class Where { Header, Knots, ControlPoint };
  std::string message;
  Where where = Where::Header;
  int direction = -1;          ///< for Knots: which knot vector
  int controlPointIndex = -1;  ///< for ControlPoint: index i + n0*j
};

/// The first defect of a surface: degree out of range, too few control points, sizes that disagree,
/// knot vector length != count + degree + 1, decreasing knots, an empty domain, an interior knot repeated
/// more than `degree` times, non-finite or non-positive weights, closed and along directions not 0 and 1,
/// or a net that is not closed along its closed direction in either of the two forms of NurbsClosure
/// (points compared within 1e-9 of the net's bounding-box diagonal, weights within 1e-9 relative).
/// @return nothing if the surface is valid
std::optional<NurbsSurfaceDefect> findNurbsSurfaceDefect(const NurbsSurface& surface);

/// Throws Error "<context>: <defect>" if findNurbsSurfaceDefect finds one.
void checkNurbsSurface(const NurbsSurface& surface, const std::string& context);

/// Which of the two closed forms the closed direction of a valid surface uses.
NurbsClosure nurbsSurfaceClosure(const NurbsSurface& surface);

/// Point and first partial derivatives of a NURBS surface (A2.2/A2.3-style basis with derivatives and
/// the rational quotient rule of A4.4 to first order). Parameters are clamped to the domain; the closed
/// direction is wrapped into it.
/// @param[in]  surface   a valid surface
/// @param[in]  u         (u0, u1)
/// @param[out] point     S(u)
/// @param[out] partials  if not null: columns dS/du0, dS/du1 (3x2)
void evaluateNurbsSurface(const NurbsSurface& surface, const Eigen::Vector2d& u, Eigen::Vector3d& point,
                          Eigen::Matrix<double, 3, 2>* partials = nullptr);

/// Wraps a parameter of a closed direction into [start, end) (keeps `end` itself as end).
double wrapParameter(double u, double start, double end);

}  // namespace hexflesh
