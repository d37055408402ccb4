#pragma once
// 3-vectors and 3x3 matrices for the element and node kernels. Plain aggregates of float, so they live
// in registers on the GPU and compile to the same arithmetic on the CPU.
#include <cmath>
#include <cstdint>

#include "hexflesh/util/HostDevice.h"

// Asks nvcc to unroll a loop with a constant trip count (so small arrays stay in registers); the host
// compiler unrolls such loops at -O2 by itself.
#if defined(__CUDACC__)
#define HEXFLESH_UNROLL _Pragma("unroll")
#elif defined(__GNUC__) && !defined(__clang__)
#define HEXFLESH_UNROLL _Pragma("GCC unroll 16")
#else
#define HEXFLESH_UNROLL
#endif

namespace hexflesh::solver {

/// Components in an array so loops over axes index them directly (no branches; registers on the GPU
/// once the loops are unrolled).
struct Vec3 {
  float v[3] = {0, 0, 0};
  HEXFLESH_HOST_DEVICE Vec3() = default;
  HEXFLESH_HOST_DEVICE Vec3(float x, float y, float z) : v{x, y, z} {}
  HEXFLESH_HOST_DEVICE float& operator[](int i) { return v[i]; }
  HEXFLESH_HOST_DEVICE float operator[](int i) const { return v[i]; }
  HEXFLESH_HOST_DEVICE float x() const { return v[0]; }
  HEXFLESH_HOST_DEVICE float y() const { return v[1]; }
  HEXFLESH_HOST_DEVICE float z() const { return v[2]; }
};

HEXFLESH_HOST_DEVICE inline Vec3 operator+(Vec3 a, Vec3 b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
HEXFLESH_HOST_DEVICE inline Vec3 operator-(Vec3 a, Vec3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
HEXFLESH_HOST_DEVICE inline Vec3 operator*(float s, Vec3 a) { return {s * a[0], s * a[1], s * a[2]}; }
HEXFLESH_HOST_DEVICE inline float dot(Vec3 a, Vec3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// Four floats operated on lane by lane: the x, y, z (and an unused w) of a corner's displacement or
/// force. On the host a GCC vector (one SSE register, four lanes per instruction), on the GPU and
/// elsewhere a plain struct; both perform the same IEEE operations per lane, so results agree.
#if defined(__CUDACC__) || !defined(__GNUC__)
struct Lane4 {
  float v[4];
  HEXFLESH_HOST_DEVICE float& operator[](int i) { return v[i]; }
  HEXFLESH_HOST_DEVICE float operator[](int i) const { return v[i]; }
};
HEXFLESH_HOST_DEVICE inline Lane4 operator+(const Lane4& a, const Lane4& b) {
  return {{a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2], a.v[3] + b.v[3]}};
}
HEXFLESH_HOST_DEVICE inline Lane4 operator-(const Lane4& a, const Lane4& b) {
  return {{a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2], a.v[3] - b.v[3]}};
}
HEXFLESH_HOST_DEVICE inline Lane4 operator*(float s, const Lane4& a) {
  return {{s * a.v[0], s * a.v[1], s * a.v[2], s * a.v[3]}};
}
#else
typedef float Lane4 __attribute__((vector_size(16)));
#endif
HEXFLESH_HOST_DEVICE inline Lane4 makeLanes(float x, float y, float z) { return Lane4{x, y, z, 0.0f}; }

/// Row-major 3x3 matrix: m[row][column].
struct Mat3 {
  float m[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
};

HEXFLESH_HOST_DEVICE inline Mat3 identity3() {
  Mat3 r;
  r.m[0][0] = r.m[1][1] = r.m[2][2] = 1.0f;
  return r;
}

HEXFLESH_HOST_DEVICE inline Mat3 multiply(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
  return r;
}

/// aᵀ b
HEXFLESH_HOST_DEVICE inline Mat3 multiplyTransposedLeft(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[0][i] * b.m[0][j] + a.m[1][i] * b.m[1][j] + a.m[2][i] * b.m[2][j];
  return r;
}

/// a bᵀ
HEXFLESH_HOST_DEVICE inline Mat3 multiplyTransposedRight(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[i][0] * b.m[j][0] + a.m[i][1] * b.m[j][1] + a.m[i][2] * b.m[j][2];
  return r;
}

HEXFLESH_HOST_DEVICE inline Vec3 multiply(const Mat3& a, Vec3 v) {
  return {a.m[0][0] * v[0] + a.m[0][1] * v[1] + a.m[0][2] * v[2],
          a.m[1][0] * v[0] + a.m[1][1] * v[1] + a.m[1][2] * v[2],
          a.m[2][0] * v[0] + a.m[2][1] * v[1] + a.m[2][2] * v[2]};
}

HEXFLESH_HOST_DEVICE inline float trace(const Mat3& a) { return a.m[0][0] + a.m[1][1] + a.m[2][2]; }

HEXFLESH_HOST_DEVICE inline float determinant(const Mat3& a) {
  return a.m[0][0] * (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[2][1]) -
         a.m[0][1] * (a.m[1][0] * a.m[2][2] - a.m[1][2] * a.m[2][0]) +
         a.m[0][2] * (a.m[1][0] * a.m[2][1] - a.m[1][1] * a.m[2][0]);
}

/// J^(−2/3) from +, −, × and ÷ alone. cbrtf's last bit differs between the host's libm and CUDA, and
/// in a nearly incompressible material such one-ulp differences grow to a visible CUDA–CPU mismatch;
/// the basic operations round identically everywhere (the CUDA backend is built without FMA), so this
/// keeps the two backends' states bitwise equal. y = J^(−1/3) by Newton on y⁻³ = J, y ← y (4 − J y³)/3,
/// from a first guess read off the float's exponent bits (within 4%): four steps reach float precision.
HEXFLESH_HOST_DEVICE inline float inverseCubeRootSquared(float J) {
#if defined(__CUDA_ARCH__)
  float y = __int_as_float(0x54a2fa8c - __float_as_int(J) / 3);
#else
  std::int32_t bits;
  __builtin_memcpy(&bits, &J, sizeof(bits));
  bits = 0x54a2fa8c - bits / 3;
  float y;
  __builtin_memcpy(&y, &bits, sizeof(y));
#endif
  HEXFLESH_UNROLL
  for (int iteration = 0; iteration < 4; ++iteration) y = y * (4.0f - J * (y * y * y)) * (1.0f / 3.0f);
  return y * y;
}

/// Inverse of a symmetric matrix with determinant `det` (the right Cauchy–Green tensor here).
HEXFLESH_HOST_DEVICE inline Mat3 inverseSymmetric(const Mat3& a, float det) {
  const float s = 1.0f / det;
  Mat3 r;
  r.m[0][0] = s * (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[1][2]);
  r.m[1][1] = s * (a.m[0][0] * a.m[2][2] - a.m[0][2] * a.m[0][2]);
  r.m[2][2] = s * (a.m[0][0] * a.m[1][1] - a.m[0][1] * a.m[0][1]);
  r.m[0][1] = r.m[1][0] = s * (a.m[0][2] * a.m[1][2] - a.m[0][1] * a.m[2][2]);
  r.m[0][2] = r.m[2][0] = s * (a.m[0][1] * a.m[1][2] - a.m[0][2] * a.m[1][1]);
  r.m[1][2] = r.m[2][1] = s * (a.m[0][1] * a.m[0][2] - a.m[0][0] * a.m[1][2]);
  return r;
}

}  // namespace hexflesh::solver
