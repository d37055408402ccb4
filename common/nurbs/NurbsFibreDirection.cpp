#include "hexflesh/nurbs/NurbsFibreDirection.h"

#include <cmath>

namespace hexflesh {

bool nurbsFibreDirection(const NurbsVolume& volume, const NurbsInverse& inversion, Eigen::Vector3d& direction) {
  const Eigen::Vector3d tangent = inversion.jacobian.col(volume.alongDirection);
  const double length = tangent.norm();
  if (!(length > 0.0) || !std::isfinite(length)) return false;
  direction = tangent / length;
  return true;
}

UnitDirectionMean::UnitDirectionMean(const Eigen::Vector3d& reference) : reference_(reference) {}

void UnitDirectionMean::add(const Eigen::Vector3d& direction) {
  const double length = direction.norm();
  if (!(length > 0.0) || !std::isfinite(length)) return;
  Eigen::Vector3d unit = direction / length;
  if (reference_.squaredNorm() == 0.0) reference_ = unit;
  if (unit.dot(reference_) < 0.0) unit = -unit;
  sum_ += unit;
  ++count_;
}

bool UnitDirectionMean::mean(Eigen::Vector3d& direction) const {
  const double length = sum_.norm();
  if (count_ == 0 || !(length > 0.0)) return false;
  direction = sum_ / length;
  return true;
}

bool averageUnitDirections(const std::vector<Eigen::Vector3d>& directions, Eigen::Vector3d& mean) {
  UnitDirectionMean accumulator;
  for (const auto& direction : directions) accumulator.add(direction);
  return accumulator.mean(mean);
}

}  // namespace hexflesh
