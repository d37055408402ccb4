#pragma once
// 3-vectors and 3x3 matrices for the element and node kernels. Plain aggregates of float, so they live
// in registers on the GPU and compile to the same arithmetic on the CPU. The matrix functions are
// templates over the number type: float, or a SIMD vector of several elements' floats
// (SimdPasses.cpp), so that one source gives every backend the same operations in the same order.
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
template <typename T>
struct Vector3 {
  T v[3];
  // Zero, as every vector starts; written out (not a default member initialiser) so that the SIMD
  // pass's instantiations inline it too.
  HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Vector3() : v{T(0.0f), T(0.0f), T(0.0f)} {}
  HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Vector3(const T& x, const T& y, const T& z) : v{x, y, z} {}
  /// The same values in another number type (a float vector broadcast to SIMD lanes).
  template <typename U>
  HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE explicit Vector3(const Vector3<U>& other)
      : v{T(other[0]), T(other[1]), T(other[2])} {}
  HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE T& operator[](int i) { return v[i]; }
  HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE const T& operator[](int i) const { return v[i]; }
  HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE T x() const { return v[0]; }
  HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE T y() const { return v[1]; }
  HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE T z() const { return v[2]; }
};
using Vec3 = Vector3<float>;

template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Vector3<T> operator+(const Vector3<T>& a, const Vector3<T>& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Vector3<T> operator-(const Vector3<T>& a, const Vector3<T>& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
/// The scale's type follows the vector's (a float scales a vector of SIMD lanes too).
template <typename T>
struct ScaleOf {
  using type = T;
};
template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Vector3<T> operator*(const typename ScaleOf<T>::type& s,
                                                                const Vector3<T>& a) {
  return {s * a[0], s * a[1], s * a[2]};
}
template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE T dot(const Vector3<T>& a, const Vector3<T>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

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

/// Acting on some elements only: for one element the condition is a bool and these are a plain branch;
/// the SIMD pass's mask type has its own (SimdPasses.cpp).
HEXFLESH_HOST_DEVICE inline bool anyLane(bool active) { return active; }
template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE T selectLanes(bool active, const T& yes, const T& no) {
  return active ? yes : no;
}

/// Row-major 3x3 matrix: m[row][column].
template <typename T>
struct Matrix3 {
  T m[3][3];
  HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Matrix3()
      : m{{T(0.0f), T(0.0f), T(0.0f)}, {T(0.0f), T(0.0f), T(0.0f)}, {T(0.0f), T(0.0f), T(0.0f)}} {}
};
using Mat3 = Matrix3<float>;

HEXFLESH_HOST_DEVICE inline Mat3 identity3() {
  Mat3 r;
  r.m[0][0] = r.m[1][1] = r.m[2][2] = 1.0f;
  return r;
}

template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Matrix3<T> multiply(const Matrix3<T>& a, const Matrix3<T>& b) {
  Matrix3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
  return r;
}

/// aᵀ b
template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Matrix3<T> multiplyTransposedLeft(const Matrix3<T>& a, const Matrix3<T>& b) {
  Matrix3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[0][i] * b.m[0][j] + a.m[1][i] * b.m[1][j] + a.m[2][i] * b.m[2][j];
  return r;
}

/// a bᵀ
template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Matrix3<T> multiplyTransposedRight(const Matrix3<T>& a,
                                                                              const Matrix3<T>& b) {
  Matrix3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[i][0] * b.m[j][0] + a.m[i][1] * b.m[j][1] + a.m[i][2] * b.m[j][2];
  return r;
}

template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Vector3<T> multiply(const Matrix3<T>& a, const Vector3<T>& v) {
  return {a.m[0][0] * v[0] + a.m[0][1] * v[1] + a.m[0][2] * v[2],
          a.m[1][0] * v[0] + a.m[1][1] * v[1] + a.m[1][2] * v[2],
          a.m[2][0] * v[0] + a.m[2][1] * v[1] + a.m[2][2] * v[2]};
}

template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE T trace(const Matrix3<T>& a) {
  return a.m[0][0] + a.m[1][1] + a.m[2][2];
}

template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE T determinant(const Matrix3<T>& a) {
  return a.m[0][0] * (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[2][1]) -
         a.m[0][1] * (a.m[1][0] * a.m[2][2] - a.m[1][2] * a.m[2][0]) +
         a.m[0][2] * (a.m[1][0] * a.m[2][1] - a.m[1][1] * a.m[2][0]);
}

/// J^(−2/3) from +, −, × and ÷ alone. cbrtf's last bit differs between the host's libm and CUDA, and
/// in a nearly incompressible material such one-ulp differences grow to a visible CUDA–CPU mismatch;
/// the basic operations round identically everywhere (the CUDA backend is built without FMA), so this
/// keeps the two backends' states bitwise equal. y = J^(−1/3) by Newton on y⁻³ = J, y ← y (4 − J y³)/3,
/// from a first guess read off the float's exponent bits (within 4%): four steps reach float precision.
/// (The SIMD pass forms the same guess lane by lane.)
HEXFLESH_HOST_DEVICE inline float inverseCubeRootGuess(float J) {
#if defined(__CUDA_ARCH__)
  return __int_as_float(0x54a2fa8c - __float_as_int(J) / 3);
#else
  std::int32_t bits;
  __builtin_memcpy(&bits, &J, sizeof(bits));
  bits = 0x54a2fa8c - bits / 3;
  float y;
  __builtin_memcpy(&y, &bits, sizeof(y));
  return y;
#endif
}
template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE T inverseCubeRootSquared(const T& J) {
  T y = inverseCubeRootGuess(J);
  HEXFLESH_UNROLL
  for (int iteration = 0; iteration < 4; ++iteration) y = y * (4.0f - J * (y * y * y)) * (1.0f / 3.0f);
  return y * y;
}

/// Inverse of a symmetric matrix with determinant `det` (the right Cauchy–Green tensor here).
template <typename T>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Matrix3<T> inverseSymmetric(const Matrix3<T>& a, const T& det) {
  const T s = 1.0f / det;
  Matrix3<T> r;
  r.m[0][0] = s * (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[1][2]);
  r.m[1][1] = s * (a.m[0][0] * a.m[2][2] - a.m[0][2] * a.m[0][2]);
  r.m[2][2] = s * (a.m[0][0] * a.m[1][1] - a.m[0][1] * a.m[0][1]);
  r.m[0][1] = r.m[1][0] = s * (a.m[0][2] * a.m[1][2] - a.m[0][1] * a.m[2][2]);
  r.m[0][2] = r.m[2][0] = s * (a.m[0][1] * a.m[1][2] - a.m[0][2] * a.m[1][1]);
  r.m[1][2] = r.m[2][1] = s * (a.m[0][1] * a.m[0][2] - a.m[0][0] * a.m[1][2]);
  return r;
}

}  // namespace hexflesh::solver
