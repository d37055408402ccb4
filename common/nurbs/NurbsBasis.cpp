#include "hexflesh/nurbs/NurbsBasis.h"

#include <algorithm>

namespace hexflesh {

int findKnotSpan(int degree, const double* knots, int controlCount, double u) {
  const int last = controlCount - 1;
  if (u >= knots[last + 1]) {
    // The upper end of the domain belongs to the last span of non-zero length.
    int span = last;
    while (span > degree && knots[span] >= knots[last + 1]) --span;
    return span;
  }
  if (u <= knots[degree]) {
    int span = degree;
    while (span < last && knots[span + 1] <= knots[degree]) ++span;
    return span;
  }
  // Binary search for knots[span] <= u < knots[span+1] in [degree, last].
  int low = degree, high = last + 1;
  while (high - low > 1) {
    const int middle = (low + high) / 2;
    if (u < knots[middle])
      high = middle;
    else
      low = middle;
  }
  return low;
}

void basisFunctions(int span, double u, int degree, const double* knots, double* values) {
  double left[kMaxNurbsDegree + 1], right[kMaxNurbsDegree + 1];
  values[0] = 1.0;
  for (int j = 1; j <= degree; ++j) {
    left[j] = u - knots[span + 1 - j];
    right[j] = knots[span + j] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double temp = values[r] / (right[r + 1] + left[j - r]);
      values[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    values[j] = saved;
  }
}

void basisFunctionsWithDerivatives(int span, double u, int degree, const double* knots, double* values,
                                   double* derivatives) {
  // Degree p-1 functions first; they give both the derivatives and, one level up, the values.
  double lower[kMaxNurbsDegree + 1];
  basisFunctions(span, u, degree - 1, knots, lower);
  // lower[r] = N_{span-degree+1+r, degree-1}, r = 0..degree-1.
  const int first = span - degree;
  double previous = 0.0;  // N_{first, p-1} / (t_{first+p} - t_first) term, zero for the function outside
  for (int r = 0; r <= degree; ++r) {
    const int i = first + r;
    // N_{i+1,p-1} has index r in `lower` (it is N_{first+1+r}); it exists for r < degree.
    double next = 0.0;
    if (r < degree) {
      const double span_length = knots[i + degree + 1] - knots[i + 1];
      next = span_length > 0.0 ? lower[r] / span_length : 0.0;
    }
    derivatives[r] = degree * (previous - next);
    previous = next;
  }
  // Values: one more level of the triangular recursion of A2.2.
  double saved = 0.0;
  for (int r = 0; r < degree; ++r) {
    const double leftDistance = u - knots[span + 1 - degree + r];
    const double rightDistance = knots[span + 1 + r] - u;
    const double temp = lower[r] / (rightDistance + leftDistance);
    values[r] = saved + rightDistance * temp;
    saved = leftDistance * temp;
  }
  values[degree] = saved;
}

void basisFunctionDerivatives(int span, double u, int degree, const double* knots, int order, double* result) {
  constexpr int kSize = kMaxNurbsDegree + 1;
  double ndu[kSize][kSize];  // ndu[j][r]: basis values (upper triangle) and knot differences (lower)
  double left[kSize], right[kSize];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= degree; ++j) {
    left[j] = u - knots[span + 1 - j];
    right[j] = knots[span + j] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  const int width = degree + 1;
  for (int r = 0; r <= degree; ++r) result[r] = ndu[r][degree];
  for (int k = 1; k <= order; ++k)
    for (int r = 0; r <= degree; ++r) result[k * width + r] = 0.0;
  const int computedOrder = std::min(order, degree);
  double a[2][kSize];
  for (int r = 0; r <= degree; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= computedOrder; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = degree - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : degree - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      result[k * width + r] = d;
      std::swap(s1, s2);
    }
  }
  int factor = degree;
  for (int k = 1; k <= computedOrder; ++k) {
    for (int r = 0; r <= degree; ++r) result[k * width + r] *= factor;
    factor *= degree - k;
  }
}

}  // namespace hexflesh
