#pragma once
#include <Eigen/Core>

#include <vector>

#include "hexflesh/nurbs/NurbsVolume.h"

namespace hexflesh {

/// The hot-path evaluation of a NURBS volume, precomputed once per volume (libigl-style precompute /
/// apply split): every knot span's basis functions as polynomials (Taylor coefficients at the span
/// start, from A2.3, so evaluating them needs no division), and, for the tube volumes of
/// makeNurbsVolumeFromSurface, the structure V_h = (1-w) S_h(u0,u1) + w C_h(u1) in homogeneous
/// coordinates (the central layer's rows are constant, so they reduce to a curve), and for the shells
/// hexflesh-fit-muscle writes (sheets, rings, fans) V_h = (1-w) A_h(u0,u1) + w B_h(u0,u1) between two
/// faces. A volume of any other form is evaluated by the general tensor product. Agrees with
/// evaluateNurbsVolume to rounding.
class NurbsVolumeEvaluator {
 public:
  NurbsVolumeEvaluator() = default;
  /// @param[in] volume  a valid volume (checkNurbsVolume); copied, so it may go away afterwards
  explicit NurbsVolumeEvaluator(const NurbsVolume& volume);

  /// Point and Jacobian at u (clamped to the domain; the closed direction wraps).
  /// @param[in]  u         (u0, u1, u2)
  /// @param[out] point     V(u), mm
  /// @param[out] jacobian  3x3, column a = dV/du_a
  void evaluate(const Eigen::Vector3d& u, Eigen::Vector3d& point, Eigen::Matrix3d& jacobian) const;

  const NurbsVolume& volume() const { return volume_; }
  /// True if the tube fast path is used.
  bool isTube() const { return tube_; }
  /// True if the shell fast path is used.
  bool isShell() const { return shell_; }

 private:
  struct Direction {
    int degree = 0, controlCount = 0;
    double start = 0, end = 0;
    bool wraps = false;
    std::vector<double> knots;
    std::vector<double> inverseSpanLength;  ///< per span index (knot index)
    std::vector<double> coefficients;       ///< per span index: (degree+1) functions x (degree+1) powers
  };
  struct Basis {
    int first;
    double values[8], derivatives[8];
  };
  void basis(int direction, double u, Basis& out) const;

  NurbsVolume volume_;
  Direction directions_[3];
  bool tube_ = false, shell_ = false;
  std::vector<Eigen::Vector4d> surfacePoints_;  ///< tube: homogeneous surface points, i + n0*j
  std::vector<Eigen::Vector4d> centrePoints_;   ///< tube: homogeneous central curve points, j
  std::vector<Eigen::Vector4d> facePoints_;     ///< shell: back and front homogeneous points, 2 (i + n0*j) + face
};

}  // namespace hexflesh
