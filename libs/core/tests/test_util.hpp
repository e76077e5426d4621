// Helpers shared by the core tests: matrices written out row by row, seeded random
// transforms, and a chi-square bound.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include "cgpipe/core/rng.hpp"

namespace cgpipe::test {

// A 4x4 matrix from 16 numbers written as printed in a book (row by row).
inline glm::dmat4 rows4(std::initializer_list<double> v) {
  glm::dmat4 m(0.0);
  auto it = v.begin();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[c][r] = *it++;
  return m;
}

template <typename A, typename B>
double max_abs_diff4(const A& a, const B& b) {
  double d = 0;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) d = std::max(d, std::abs(double(a[c][r]) - double(b[c][r])));
  return d;
}
template <typename A, typename B>
double max_abs_diff3(const A& a, const B& b) {
  double d = 0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) d = std::max(d, std::abs(double(a[c][r]) - double(b[c][r])));
  return d;
}

inline double uniform(Pcg32& rng, double lo, double hi) {
  return lo + (hi - lo) * rng.uniform_double();
}
// A standard normal deviate (Box-Muller).
inline double gaussian(Pcg32& rng) {
  double u = 1.0 - rng.uniform_double(), v = rng.uniform_double();
  return std::sqrt(-2 * std::log(u)) * std::cos(2 * std::numbers::pi * v);
}
// A uniformly distributed unit vector.
inline glm::dvec3 random_unit(Pcg32& rng) {
  for (;;) {
    glm::dvec3 v(gaussian(rng), gaussian(rng), gaussian(rng));
    double l = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    if (l > 1e-6) return v / l;
  }
}
inline glm::dvec3 random_vec(Pcg32& rng, double lo, double hi) {
  return {uniform(rng, lo, hi), uniform(rng, lo, hi), uniform(rng, lo, hi)};
}

// Upper bound of the chi-square distribution with k degrees of freedom at tail probability
// about 1e-6 (Wilson-Hilferty), for tests on seeded streams.
inline double chi2_bound(int k) {
  double z = 4.753;
  double a = 2.0 / (9.0 * k);
  return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

// Pearson's statistic for observed counts against equal expected counts.
template <typename Counts>
double chi2_uniform(const Counts& counts, double total) {
  double expected = total / double(counts.size());
  double x = 0;
  for (auto c : counts) x += (double(c) - expected) * (double(c) - expected) / expected;
  return x;
}

}  // namespace cgpipe::test
