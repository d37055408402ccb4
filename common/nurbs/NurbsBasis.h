#pragma once
// B-spline basis functions and their derivatives (Piegl & Tiller, "The NURBS Book", 2nd ed.,
// algorithms A2.1, A2.2 and A2.3). Everything here works on raw knot arrays and fixed-size stack
// buffers, so the hot loop of the volume inversion allocates nothing.

namespace hexflesh {

/// Highest degree the evaluators accept; it sizes their stack buffers.
constexpr int kMaxNurbsDegree = 7;

/// Knot span index (A2.1): the i with knots[i] <= u < knots[i+1], degree <= i <= controlCount-1, so
/// that basis functions i-degree..i are the non-zero ones at u. u is clamped to the domain
/// [knots[degree], knots[controlCount]]; u at the upper end belongs to the last non-empty span.
/// @param[in] degree        polynomial degree p >= 1
/// @param[in] knots         controlCount + degree + 1 non-decreasing knots
/// @param[in] controlCount  number of control points n
/// @param[in] u             parameter
int findKnotSpan(int degree, const double* knots, int controlCount, double u);

/// The degree+1 non-zero basis functions N_{span-degree..span, degree}(u) (A2.2).
/// @param[in]  span    from findKnotSpan
/// @param[in]  u       parameter inside that span
/// @param[in]  degree  p <= kMaxNurbsDegree
/// @param[in]  knots   the knot vector
/// @param[out] values  degree+1 values, values[r] = N_{span-degree+r}(u); they sum to one
void basisFunctions(int span, double u, int degree, const double* knots, double* values);

/// The non-zero basis functions and their first derivatives in one pass (A2.2 to degree p-1, then the
/// derivative formula N'_{i,p} = p (N_{i,p-1}/(t_{i+p}-t_i) - N_{i+1,p-1}/(t_{i+p+1}-t_{i+1}))).
/// This is the hot-path variant used by the volume evaluation.
/// @param[out] values       degree+1 values N_{span-degree+r}(u)
/// @param[out] derivatives  degree+1 values dN_{span-degree+r}/du
void basisFunctionsWithDerivatives(int span, double u, int degree, const double* knots, double* values,
                                   double* derivatives);

/// Basis functions and all derivatives up to order `order` (A2.3).
/// @param[in]  order   highest derivative wanted, 0 <= order; orders above degree come out zero
/// @param[out] result  (order+1) x (degree+1) row-major: result[k*(degree+1)+r] = d^k N_{span-degree+r}/du^k
void basisFunctionDerivatives(int span, double u, int degree, const double* knots, int order, double* result);

}  // namespace hexflesh
