#pragma once

namespace hexflesh {

/// The farthest any input coordinate (a mesh vertex, a NURBS control point) may lie from the origin
/// along an axis, in mm (1,000 km): beyond it a coordinate is a stray value or another unit, float
/// ray tracing (Embree) loses it altogether, and squared distances overflow.
inline constexpr double kFarthestCoordinate = 1e9;

}  // namespace hexflesh
