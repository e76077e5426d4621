// Axis-aligned bounding boxes (closed: a box contains its boundary). The empty box has
// min = +inf, max = -inf, so expanding it by a point gives that point's box and it is the
// identity of unite(). After pbrt-v4's Bounds2/Bounds3 (Pharr, Jakob, Humphreys, 3.7).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <limits>

namespace cgpipe {

template <typename V>
struct Bbox {
  using Scalar = typename V::value_type;
  static constexpr int kDim = V::length();

  V min = V(std::numeric_limits<Scalar>::infinity());
  V max = V(-std::numeric_limits<Scalar>::infinity());

  Bbox() = default;
  Bbox(V a, V b) {  // the box of two corners, in any order
    for (int i = 0; i < kDim; ++i) {
      min[i] = a[i] < b[i] ? a[i] : b[i];
      max[i] = a[i] < b[i] ? b[i] : a[i];
    }
  }

  // True when no point is inside (some min > max).
  bool empty() const {
    for (int i = 0; i < kDim; ++i)
      if (!(min[i] <= max[i])) return true;
    return false;
  }
  void expand(V p) {
    for (int i = 0; i < kDim; ++i) {
      if (p[i] < min[i]) min[i] = p[i];
      if (p[i] > max[i]) max[i] = p[i];
    }
  }
  void expand(const Bbox& b) {
    if (b.empty()) return;
    expand(b.min);
    expand(b.max);
  }
  bool contains(V p) const {
    for (int i = 0; i < kDim; ++i)
      if (!(p[i] >= min[i] && p[i] <= max[i])) return false;
    return true;
  }
  // b inside this box (the empty box is inside every box).
  bool contains(const Bbox& b) const { return b.empty() || (contains(b.min) && contains(b.max)); }
  // max - min; zero for the empty box.
  V diagonal() const { return empty() ? V(0) : max - min; }
  // The center; the empty box is a contract violation (the result is NaN).
  V center() const { return (min + max) * Scalar(0.5); }
};

template <typename V>
Bbox<V> unite(const Bbox<V>& a, const Bbox<V>& b) {
  Bbox<V> r = a;
  r.expand(b);
  return r;
}

// The common part; the empty box when a and b do not meet (touching boxes meet).
template <typename V>
Bbox<V> intersect(const Bbox<V>& a, const Bbox<V>& b) {
  Bbox<V> r;
  for (int i = 0; i < Bbox<V>::kDim; ++i) {
    r.min[i] = a.min[i] > b.min[i] ? a.min[i] : b.min[i];
    r.max[i] = a.max[i] < b.max[i] ? a.max[i] : b.max[i];
  }
  if (r.empty()) return {};
  return r;
}

using Bbox2d = Bbox<glm::dvec2>;
using Bbox3f = Bbox<glm::vec3>;

}  // namespace cgpipe
