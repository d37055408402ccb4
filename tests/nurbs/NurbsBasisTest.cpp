#include "hexflesh/nurbs/NurbsBasis.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace hexflesh {
namespace {

// Independent reference: the Cox-de Boor recursion straight from its definition (0/0 = 0), with the
// half-open support convention; at the domain end it takes the limit from the left (as the code under
// test does), evaluated one ulp inside.
double coxDeBoorInside(const std::vector<double>& knots, int i, int degree, double u);
double coxDeBoor(const std::vector<double>& knots, int i, int degree, double u, double domainEnd) {
  return coxDeBoorInside(knots, i, degree, u >= domainEnd ? std::nextafter(domainEnd, -1e300) : u);
}
double coxDeBoorInside(const std::vector<double>& knots, int i, int degree, double u) {
  if (degree == 0) return knots[i] <= u && u < knots[i + 1] ? 1.0 : 0.0;
  double value = 0.0;
  const double left = knots[i + degree] - knots[i], right = knots[i + degree + 1] - knots[i + 1];
  if (left > 0) value += (u - knots[i]) / left * coxDeBoorInside(knots, i, degree - 1, u);
  if (right > 0) value += (knots[i + degree + 1] - u) / right * coxDeBoorInside(knots, i + 1, degree - 1, u);
  return value;
}

struct KnotCase {
  int degree;
  std::vector<double> knots;
};

std::vector<KnotCase> knotCases() {
  return {{1, {0, 0, 0.5, 1, 1}},
          {2, {0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1}},
          {3, {0, 0, 0, 0, 0.2, 0.5, 0.5, 0.9, 1, 1, 1, 1}},
          {3, {-0.375, -0.25, -0.125, 0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1, 1.125, 1.25, 1.375}},
          {5, {0, 0, 0, 0, 0, 0, 0.3, 0.7, 1, 1, 1, 1, 1, 1}}};
}

TEST(NurbsBasis, KnotSpanContainsParameter) {
  for (const auto& c : knotCases()) {
    const int n = static_cast<int>(c.knots.size()) - c.degree - 1;
    const double start = c.knots[c.degree], end = c.knots[n];
    for (int s = 0; s <= 1000; ++s) {
      const double u = start + (end - start) * s / 1000.0;
      const int span = findKnotSpan(c.degree, c.knots.data(), n, u);
      ASSERT_GE(span, c.degree);
      ASSERT_LE(span, n - 1);
      EXPECT_LE(c.knots[span], u);
      if (u < end) {
        EXPECT_LT(u, c.knots[span + 1]);
      }
      EXPECT_LT(c.knots[span], c.knots[span + 1]);  // never an empty span
    }
  }
}

TEST(NurbsBasis, ValuesAndDerivativesMatchCoxDeBoorAndFiniteDifferences) {
  std::mt19937 random(7);
  for (const auto& c : knotCases()) {
    const int p = c.degree, n = static_cast<int>(c.knots.size()) - p - 1;
    const double start = c.knots[p], end = c.knots[n];
    std::uniform_real_distribution<double> parameter(start, end);
    for (int trial = 0; trial < 300; ++trial) {
      const double u = trial == 0 ? start : (trial == 1 ? end : parameter(random));
      const int span = findKnotSpan(p, c.knots.data(), n, u);
      double values[kMaxNurbsDegree + 1], fastValues[kMaxNurbsDegree + 1], fastDerivatives[kMaxNurbsDegree + 1];
      double all[(kMaxNurbsDegree + 1) * (kMaxNurbsDegree + 1)];
      basisFunctions(span, u, p, c.knots.data(), values);
      basisFunctionsWithDerivatives(span, u, p, c.knots.data(), fastValues, fastDerivatives);
      basisFunctionDerivatives(span, u, p, c.knots.data(), 2, all);
      double sum = 0.0;
      for (int r = 0; r <= p; ++r) {
        const int i = span - p + r;
        const double reference = coxDeBoor(c.knots, i, p, u, end);
        EXPECT_NEAR(values[r], reference, 1e-14);
        EXPECT_NEAR(fastValues[r], reference, 1e-14);
        EXPECT_NEAR(all[r], reference, 1e-14);
        sum += values[r];
        // Central difference of the reference inside the span (one-sided where the span ends).
        const double h = 1e-6 * (end - start);
        const double low = std::max(u - h, c.knots[span]), high = std::min(u + h, c.knots[span + 1]);
        if (high - low < 1e-9) continue;
        auto inSpan = [&](double x) {  // this span's polynomial piece (values are continuous at its ends)
          return coxDeBoor(c.knots, i, p, std::min(x, std::nextafter(c.knots[span + 1], c.knots[span])), end);
        };
        const double difference = (inSpan(high) - inSpan(low)) / (high - low);
        // Central differences are O(h^2) accurate, one-sided ones (at a span end) only O(h).
        const bool central = high - low > 1.5 * h;
        EXPECT_NEAR(fastDerivatives[r], difference, (central ? 1e-6 : 1e-3) * (1 + std::abs(difference)));
        EXPECT_NEAR(all[(p + 1) + r], fastDerivatives[r], 1e-10 * (1 + std::abs(difference)));
      }
      EXPECT_NEAR(sum, 1.0, 1e-14);
    }
  }
}

TEST(NurbsBasis, SecondDerivativesMatchFiniteDifferencesOfFirst) {
  const auto c = knotCases()[2];
  const int p = c.degree, n = static_cast<int>(c.knots.size()) - p - 1;
  for (double u : {0.1, 0.3, 0.42, 0.7, 0.95}) {
    const int span = findKnotSpan(p, c.knots.data(), n, u);
    double all[3 * (kMaxNurbsDegree + 1)], values[kMaxNurbsDegree + 1], plus[kMaxNurbsDegree + 1],
        minus[kMaxNurbsDegree + 1];
    basisFunctionDerivatives(span, u, p, c.knots.data(), 2, all);
    const double h = 1e-6;
    basisFunctionsWithDerivatives(span, u + h, p, c.knots.data(), values, plus);
    basisFunctionsWithDerivatives(span, u - h, p, c.knots.data(), values, minus);
    for (int r = 0; r <= p; ++r) EXPECT_NEAR(all[2 * (p + 1) + r], (plus[r] - minus[r]) / (2 * h), 1e-4);
  }
}

}  // namespace
}  // namespace hexflesh
