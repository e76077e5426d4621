// Curves: evaluation, conversion, subdivision, arc length and flattening (curves.hpp).
#include "cgpipe/geometry/curves.hpp"

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "cgpipe/core/check.hpp"
#include "cgpipe/core/error.hpp"

namespace cgpipe::geometry {
namespace {

// Row-major 4x4 (rows = geometry vectors, columns = powers t³, t², t, 1) into glm's M[col][row].
glm::dmat4 from_rows(const double (&r)[4][4], double scale = 1.0) {
  glm::dmat4 m(0.0);
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col) m[col][row] = r[row][col] * scale;
  return m;
}

// Scratch for de Casteljau-like triangles: on the stack up to kInline points.
constexpr size_t kInline = 32;
struct Scratch {
  std::array<Point, kInline> small;
  std::vector<Point> large;
  Point* get(size_t n) {
    if (n <= kInline) return small.data();
    large.resize(n);
    return large.data();
  }
};

double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  k = std::min(k, n - k);
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * double(n - k + i) / double(i);
  return n <= 60 ? std::round(c) : c;  // exact integers while they fit in 53 bits
}

}  // namespace

glm::dmat4 hermite_basis() {
  static constexpr double r[4][4] = {{2, -3, 0, 1}, {-2, 3, 0, 0}, {1, -2, 1, 0}, {1, -1, 0, 0}};
  return from_rows(r);
}
glm::dmat4 bezier_cubic_basis() {
  static constexpr double r[4][4] = {{-1, 3, -3, 1}, {3, -6, 3, 0}, {-3, 3, 0, 0}, {1, 0, 0, 0}};
  return from_rows(r);
}
glm::dmat4 bspline_uniform_basis() {
  static constexpr double r[4][4] = {{-1, 3, -3, 1}, {3, -6, 0, 4}, {-3, 3, 3, 1}, {1, 0, 0, 0}};
  return from_rows(r, 1.0 / 6.0);
}

Point cubic_matrix_eval(std::span<const Point, 4> g, const glm::dmat4& m, double t) {
  const glm::dvec4 T(t * t * t, t * t, t, 1.0);
  const glm::dvec4 mt = m * T;  // (M·T)_row
  return g[0] * mt[0] + g[1] * mt[1] + g[2] * mt[2] + g[3] * mt[3];
}

std::vector<Point> change_cubic_basis(std::span<const Point, 4> g, const glm::dmat4& m_from,
                                      const glm::dmat4& m_to) {
  // G' = G · M_from · M_to⁻¹; column c of G' is Σ_r G_r X(r, c).
  const glm::dmat4 x = m_from * glm::inverse(m_to);
  std::vector<Point> out(4, Point(0.0));
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[size_t(c)] += g[size_t(r)] * x[c][r];
  return out;
}

Point hermite(const Point& p0, const Point& p1, const Point& m0, const Point& m1, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * p1 +
         (t3 - t2) * m1;
}

double bernstein(int n, int i, double t) {
  if (i < 0 || i > n) return 0.0;
  return binomial(n, i) * std::pow(t, i) * std::pow(1.0 - t, n - i);
}

Point bezier_de_casteljau(std::span<const Point> ctrl, double t) {
  CGPIPE_CHECK(!ctrl.empty());
  Scratch s;
  Point* b = s.get(ctrl.size());
  std::copy(ctrl.begin(), ctrl.end(), b);
  for (size_t r = ctrl.size() - 1; r > 0; --r)
    for (size_t i = 0; i < r; ++i) b[i] = (1.0 - t) * b[i] + t * b[i + 1];
  return b[0];
}

Point bezier_bernstein(std::span<const Point> ctrl, double t) {
  CGPIPE_CHECK(!ctrl.empty());
  const int n = int(ctrl.size()) - 1;
  Point p(0.0);
  for (int i = 0; i <= n; ++i) p += bernstein(n, i, t) * ctrl[size_t(i)];
  return p;
}

std::vector<double> bezier_basis_matrix(int n) {
  CGPIPE_CHECK(n >= 0);
  const size_t w = size_t(n) + 1;
  std::vector<double> m(w * w, 0.0);
  // B_{i,n}(t) = Σ_{j=i..n} C(n,i) C(n−i, j−i) (−1)^(j−i) t^j.
  for (int i = 0; i <= n; ++i)
    for (int j = i; j <= n; ++j) {
      const double sign = ((j - i) % 2) ? -1.0 : 1.0;
      m[size_t(i) * w + size_t(n - j)] = binomial(n, i) * binomial(n - i, j - i) * sign;
    }
  return m;
}

Point bezier_matrix_form(std::span<const Point> ctrl, double t) {
  CGPIPE_CHECK(!ctrl.empty());
  const int n = int(ctrl.size()) - 1;
  const std::vector<double> m = bezier_basis_matrix(n);
  const size_t w = size_t(n) + 1;
  // G · (M · T): (M·T)_i by Horner over the powers t^n .. t^0.
  Point p(0.0);
  for (size_t i = 0; i < w; ++i) {
    double mt = 0.0;
    for (size_t k = 0; k < w; ++k) mt = mt * t + m[i * w + k];
    p += mt * ctrl[i];
  }
  return p;
}

std::vector<Point> bezier_elevate(std::span<const Point> ctrl) {
  CGPIPE_CHECK(!ctrl.empty());
  const size_t n = ctrl.size() - 1;
  std::vector<Point> q(n + 2);
  q[0] = ctrl[0];
  q[n + 1] = ctrl[n];
  for (size_t i = 1; i <= n; ++i) {
    const double a = double(i) / double(n + 1);
    q[i] = a * ctrl[i - 1] + (1.0 - a) * ctrl[i];
  }
  return q;
}

void bezier_split(std::span<const Point> ctrl, double t, std::vector<Point>& left,
                  std::vector<Point>& right) {
  CGPIPE_CHECK(!ctrl.empty());
  const size_t w = ctrl.size();
  std::vector<Point> b(ctrl.begin(), ctrl.end());
  left.resize(w);
  right.resize(w);
  left[0] = b[0];
  right[w - 1] = b[w - 1];
  for (size_t r = 1; r < w; ++r) {
    for (size_t i = 0; i + r < w; ++i) b[i] = (1.0 - t) * b[i] + t * b[i + 1];
    left[r] = b[0];
    right[w - 1 - r] = b[w - 1 - r];
  }
}

std::vector<Point> bezier_hodograph(std::span<const Point> ctrl) {
  CGPIPE_CHECK(!ctrl.empty());
  const size_t n = ctrl.size() - 1;
  if (n == 0) return {Point(0.0)};
  std::vector<Point> d(n);
  for (size_t i = 0; i < n; ++i) d[i] = double(n) * (ctrl[i + 1] - ctrl[i]);
  return d;
}

Point bezier_derivative(std::span<const Point> ctrl, double t, int order) {
  CGPIPE_CHECK(order >= 0 && !ctrl.empty());
  if (order == 0) return bezier_de_casteljau(ctrl, t);
  if (size_t(order) >= ctrl.size()) return Point(0.0);
  std::vector<Point> d(ctrl.begin(), ctrl.end());
  for (int k = 0; k < order; ++k) d = bezier_hodograph(d);
  return bezier_de_casteljau(d, t);
}

// ---- B-splines ----------------------------------------------------------------------------

std::vector<double> uniform_knots(size_t num_control, int degree) {
  std::vector<double> k(num_control + size_t(degree) + 1);
  for (size_t i = 0; i < k.size(); ++i) k[i] = double(i);
  return k;
}

std::vector<double> open_uniform_knots(size_t num_control, int degree) {
  CGPIPE_CHECK(degree >= 0 && num_control >= size_t(degree) + 1);
  const size_t p = size_t(degree), m = num_control + p + 1;
  const size_t interior = num_control - p;  // number of spans
  std::vector<double> k(m);
  for (size_t i = 0; i < m; ++i) {
    if (i <= p) k[i] = 0.0;
    else if (i >= num_control) k[i] = 1.0;
    else k[i] = double(i - p) / double(interior);
  }
  return k;
}

void validate_bspline(const BSpline& s) {
  if (s.degree < 1) fail("B-spline degree must be at least 1, got {}", s.degree);
  const size_t p = size_t(s.degree);
  if (s.control.size() < p + 1)
    fail("a B-spline of degree {} needs at least {} control points, got {}", p, p + 1,
         s.control.size());
  if (s.knots.size() != s.control.size() + p + 1)
    fail("a B-spline of degree {} with {} control points needs {} knots, got {}", p,
         s.control.size(), s.control.size() + p + 1, s.knots.size());
  for (size_t i = 0; i < s.knots.size(); ++i) {
    if (!std::isfinite(s.knots[i])) fail("knot {} is not finite", i);
    if (i > 0 && s.knots[i] < s.knots[i - 1])
      fail("knots must be non-decreasing: knot {} ({}) < knot {} ({})", i, s.knots[i], i - 1,
           s.knots[i - 1]);
  }
  for (const Point& c : s.control)
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z))
      fail("B-spline control points must be finite");
  const double a = s.domain_begin(), b = s.domain_end();
  if (!(a < b)) fail("the B-spline's domain [knot {}, knot {}] is empty", p, s.control.size());
  for (size_t i = 0; i < s.knots.size();) {
    size_t j = i;
    while (j < s.knots.size() && s.knots[j] == s.knots[i]) ++j;
    const size_t mult = j - i;
    const bool inside = s.knots[i] > a && s.knots[i] < b;
    if (mult > p + 1 || (inside && mult > p))
      fail("knot {} has multiplicity {}: at most {} {}", s.knots[i], mult, inside ? p : p + 1,
           inside ? "inside the domain (the curve would break)" : "allowed");
    i = j;
  }
}

size_t find_span(const BSpline& s, double t) {
  const size_t p = size_t(s.degree), n1 = s.control.size();  // n + 1
  // The last k in [p, n] with knots[k] <= t and knots[k] < knots[k+1].
  if (t >= s.knots[n1]) {
    size_t k = n1 - 1;
    while (k > p && s.knots[k] == s.knots[k + 1]) --k;
    return k;
  }
  if (t <= s.knots[p]) {
    size_t k = p;
    while (k + 1 < n1 && s.knots[k] == s.knots[k + 1]) ++k;
    return k;
  }
  auto it = std::upper_bound(s.knots.begin() + long(p), s.knots.begin() + long(n1) + 1, t);
  return size_t(it - s.knots.begin()) - 1;
}

Point de_boor(const BSpline& s, double t) {
  CGPIPE_CHECK(s.degree >= 0 && s.knots.size() == s.control.size() + size_t(s.degree) + 1);
  const size_t p = size_t(s.degree);
  t = std::clamp(t, s.domain_begin(), s.domain_end());
  const size_t k = find_span(s, t);
  Scratch scratch;
  Point* d = scratch.get(p + 1);
  for (size_t j = 0; j <= p; ++j) d[j] = s.control[j + k - p];
  for (size_t r = 1; r <= p; ++r)
    for (size_t j = p; j >= r; --j) {
      const double lo = s.knots[j + k - p], hi = s.knots[j + 1 + k - r];
      const double alpha = hi > lo ? (t - lo) / (hi - lo) : 0.0;
      d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
    }
  return d[p];
}

double cox_de_boor(std::span<const double> knots, size_t i, int p, double t, double domain_end) {
  if (p == 0) {
    // The domain end belongs to the (one) non-empty span ending there, not the one after it.
    if (t == domain_end) return knots[i] < knots[i + 1] && knots[i + 1] == domain_end ? 1.0 : 0.0;
    return knots[i] <= t && t < knots[i + 1] ? 1.0 : 0.0;
  }
  double v = 0.0;
  const double d0 = knots[i + size_t(p)] - knots[i];
  const double d1 = knots[i + size_t(p) + 1] - knots[i + 1];
  if (d0 > 0) v += (t - knots[i]) / d0 * cox_de_boor(knots, i, p - 1, t, domain_end);
  if (d1 > 0)
    v += (knots[i + size_t(p) + 1] - t) / d1 * cox_de_boor(knots, i + 1, p - 1, t, domain_end);
  return v;
}

BSpline bspline_derivative_curve(const BSpline& s) {
  CGPIPE_CHECK(s.degree >= 1 && s.control.size() >= 2);
  BSpline d;
  d.degree = s.degree - 1;
  const size_t p = size_t(s.degree);
  d.control.resize(s.control.size() - 1);
  for (size_t i = 0; i + 1 < s.control.size(); ++i) {
    const double den = s.knots[i + p + 1] - s.knots[i + 1];
    d.control[i] = den > 0 ? double(p) / den * (s.control[i + 1] - s.control[i]) : Point(0.0);
  }
  d.knots.assign(s.knots.begin() + 1, s.knots.end() - 1);
  return d;
}

Point bspline_derivative(const BSpline& s, double t, int order) {
  CGPIPE_CHECK(order >= 0);
  if (order == 0) return de_boor(s, t);
  if (order > s.degree) return Point(0.0);
  BSpline d = bspline_derivative_curve(s);
  for (int k = 1; k < order; ++k) d = bspline_derivative_curve(d);
  // The derivative's domain is the same knot values: evaluate there.
  return de_boor(d, t);
}

BSpline insert_knot(const BSpline& s, double t) {
  CGPIPE_CHECK(s.degree >= 1);
  const size_t p = size_t(s.degree);
  CGPIPE_CHECK(t >= s.domain_begin() && t <= s.domain_end() && t < s.knots.back());
  // k: the last index with knots[k] <= t (so knots[k] <= t < knots[k+1]).
  const size_t k = size_t(std::upper_bound(s.knots.begin(), s.knots.end(), t) - s.knots.begin()) - 1;
  BSpline r;
  r.degree = s.degree;
  const size_t n1 = s.control.size();
  r.control.resize(n1 + 1);
  for (size_t i = 0; i <= n1; ++i) {
    if (i + p <= k) {
      r.control[i] = s.control[i];
    } else if (i > k) {
      r.control[i] = s.control[i - 1];
    } else {
      const double den = s.knots[i + p] - s.knots[i];
      const double alpha = den > 0 ? (t - s.knots[i]) / den : 0.0;
      r.control[i] = alpha > 0 ? alpha * s.control[i] + (1.0 - alpha) * s.control[i - 1]
                               : s.control[i - 1];
    }
  }
  r.knots = s.knots;
  r.knots.insert(r.knots.begin() + long(k) + 1, t);
  return r;
}

// ---- piecewise Bezier -------------------------------------------------------------------------

namespace {
size_t locate(const PiecewiseBezier& c, double& t) {
  const size_t n = c.segments();
  CGPIPE_CHECK(n > 0);
  t = std::clamp(t, 0.0, double(n));
  size_t k = std::min(size_t(t), n - 1);
  t -= double(k);
  return k;
}
}  // namespace

Point evaluate(const PiecewiseBezier& c, double t) {
  const size_t k = locate(c, t);
  return bezier_de_casteljau(c.segment(k), t);
}

Point derivative(const PiecewiseBezier& c, double t, int order) {
  const size_t k = locate(c, t);
  return bezier_derivative(c.segment(k), t, order);
}

PiecewiseBezier bspline_to_bezier(const BSpline& s) {
  validate_bspline(s);
  const size_t p = size_t(s.degree);
  BSpline r = s;
  // Distinct knot values in the domain, each raised to multiplicity p.
  std::vector<double> values;
  for (double k : s.knots)
    if (k >= s.domain_begin() && k <= s.domain_end() && (values.empty() || values.back() != k))
      values.push_back(k);
  for (double u : values) {
    size_t mult = size_t(std::count(r.knots.begin(), r.knots.end(), u));
    for (; mult < p; ++mult) r = insert_knot(r, u);
  }
  PiecewiseBezier out;
  out.degree = s.degree;
  for (size_t k = p; k < r.control.size(); ++k) {
    if (!(r.knots[k] < r.knots[k + 1])) continue;
    const size_t first = out.points.empty() ? 0 : 1;  // shared end point
    for (size_t j = first; j <= p; ++j) out.points.push_back(r.control[k - p + j]);
  }
  return out;
}

PiecewiseBezier hermite_to_bezier(std::span<const Point> points, std::span<const Point> tangents) {
  CGPIPE_CHECK(points.size() >= 2 && tangents.size() == points.size());
  PiecewiseBezier out;
  out.degree = 3;
  out.points.push_back(points[0]);
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const std::array<Point, 4> g{points[i], points[i + 1], tangents[i], tangents[i + 1]};
    const std::vector<Point> b = change_cubic_basis(g, hermite_basis(), bezier_cubic_basis());
    out.points.push_back(b[1]);
    out.points.push_back(b[2]);
    out.points.push_back(points[i + 1]);  // exactly the given point
  }
  return out;
}

PiecewiseBezier uniform_cubic_bspline_to_bezier(std::span<const Point> control) {
  CGPIPE_CHECK(control.size() >= 4);
  PiecewiseBezier out;
  out.degree = 3;
  for (size_t i = 0; i + 3 < control.size(); ++i) {
    const std::vector<Point> b = change_cubic_basis(control.subspan(i).first<4>(),
                                                    bspline_uniform_basis(), bezier_cubic_basis());
    if (out.points.empty()) out.points.push_back(b[0]);
    out.points.insert(out.points.end(), b.begin() + 1, b.end());
  }
  return out;
}

std::vector<Point> bezier_to_hermite(std::span<const Point, 4> bezier) {
  return change_cubic_basis(bezier, bezier_cubic_basis(), hermite_basis());
}
std::vector<Point> bezier_to_uniform_bspline(std::span<const Point, 4> bezier) {
  return change_cubic_basis(bezier, bezier_cubic_basis(), bspline_uniform_basis());
}

// ---- subdivision of control polygons ------------------------------------------------------------

std::vector<Point> chaikin(std::span<const Point> polygon, const SubdivisionOptions& opt) {
  CGPIPE_CHECK(opt.iterations >= 0);
  std::vector<Point> cur(polygon.begin(), polygon.end()), next;
  for (int it = 0; it < opt.iterations && cur.size() >= 2; ++it) {
    const size_t n = cur.size(), edges = opt.closed ? n : n - 1;
    next.clear();
    next.reserve(2 * edges);
    for (size_t i = 0; i < edges; ++i) {
      const Point& a = cur[i];
      const Point& b = cur[(i + 1) % n];
      next.push_back(0.75 * a + 0.25 * b);
      next.push_back(0.25 * a + 0.75 * b);
    }
    cur.swap(next);
  }
  return cur;
}

std::vector<Point> four_point(std::span<const Point> polygon, const SubdivisionOptions& opt) {
  CGPIPE_CHECK(opt.iterations >= 0);
  constexpr double w = 1.0 / 16.0;
  std::vector<Point> cur(polygon.begin(), polygon.end()), next;
  for (int it = 0; it < opt.iterations && cur.size() >= 2; ++it) {
    const size_t n = cur.size();
    auto at = [&](long i) -> Point {
      if (opt.closed) return cur[size_t(((i % long(n)) + long(n)) % long(n))];
      if (i >= 0 && i < long(n)) return cur[size_t(i)];
      // Ghost points by polynomial extrapolation (cubic when 4 points exist).
      const bool front = i < 0;
      auto q = [&](size_t j) { return front ? cur[j] : cur[n - 1 - j]; };
      if (n >= 4) return 4.0 * q(0) - 6.0 * q(1) + 4.0 * q(2) - q(3);
      if (n == 3) return 3.0 * q(0) - 3.0 * q(1) + q(2);
      return 2.0 * q(0) - q(1);
    };
    const size_t edges = opt.closed ? n : n - 1;
    next.clear();
    next.reserve(n + edges);
    for (size_t i = 0; i < edges; ++i) {
      const long li = long(i);
      next.push_back(cur[i]);
      next.push_back((0.5 + w) * (at(li) + at(li + 1)) - w * (at(li - 1) + at(li + 2)));
    }
    if (!opt.closed) next.push_back(cur[n - 1]);
    cur.swap(next);
  }
  return cur;
}

// ---- arc length -----------------------------------------------------------------------------

namespace {
// 7-point Gauss–Legendre nodes and weights on [−1, 1].
constexpr double kGlX[7] = {0.0,
                            0.4058451513773971669066064,
                            -0.4058451513773971669066064,
                            0.7415311855993944398638648,
                            -0.7415311855993944398638648,
                            0.9491079123427585245261897,
                            -0.9491079123427585245261897};
constexpr double kGlW[7] = {0.4179591836734693877551020, 0.3818300505051189449503698,
                            0.3818300505051189449503698, 0.2797053914892766679014678,
                            0.2797053914892766679014678, 0.1294849661688696932706114,
                            0.1294849661688696932706114};

double gauss_legendre(std::span<const Point> hodo, double a, double b) {
  const double h = 0.5 * (b - a), m = 0.5 * (a + b);
  double s = 0.0;
  for (int i = 0; i < 7; ++i) s += kGlW[i] * glm::length(bezier_de_casteljau(hodo, m + h * kGlX[i]));
  return s * h;
}

double adaptive(std::span<const Point> hodo, double a, double b, double whole, double tol,
                int depth) {
  const double m = 0.5 * (a + b);
  const double l = gauss_legendre(hodo, a, m), r = gauss_legendre(hodo, m, b);
  if (depth <= 0 || std::abs(l + r - whole) <= tol * std::max(std::abs(l + r), 1e-300))
    return l + r;
  return adaptive(hodo, a, m, l, tol, depth - 1) + adaptive(hodo, m, b, r, tol, depth - 1);
}
}  // namespace

double bezier_arc_length(std::span<const Point> ctrl, double t0, double t1,
                         const ArcLengthOptions& opt) {
  if (ctrl.size() < 2 || t0 == t1) return 0.0;
  const std::vector<Point> hodo = bezier_hodograph(ctrl);
  const double whole = gauss_legendre(hodo, t0, t1);
  return adaptive(hodo, t0, t1, whole, opt.tolerance, opt.max_depth);
}

ArcLengthTable::ArcLengthTable(const PiecewiseBezier& c, const ArcLengthOptions& opt)
    : curve_(&c), opt_(opt) {
  cumulative_.assign(1, 0.0);
  for (size_t k = 0; k < c.segments(); ++k)
    cumulative_.push_back(cumulative_.back() + bezier_arc_length(c.segment(k), 0.0, 1.0, opt));
}

double ArcLengthTable::length_at(double t) const {
  const size_t k = locate(*curve_, t);
  return cumulative_[k] + bezier_arc_length(curve_->segment(k), 0.0, t, opt_);
}

double ArcLengthTable::parameter_at(double s) const {
  const size_t n = curve_->segments();
  if (!(s > 0)) return 0.0;
  if (s >= length()) return double(n);
  size_t k = size_t(std::upper_bound(cumulative_.begin(), cumulative_.end(), s) -
                    cumulative_.begin()) - 1;
  k = std::min(k, n - 1);
  const double target = s - cumulative_[k];
  const double seg_len = cumulative_[k + 1] - cumulative_[k];
  if (seg_len <= 0) return double(k);
  const std::span<const Point> seg = curve_->segment(k);
  const std::vector<Point> hodo = bezier_hodograph(seg);
  double lo = 0.0, hi = 1.0, t = target / seg_len;
  const double eps = 1e-13 * std::max(length(), 1e-300);
  for (int it = 0; it < 100; ++it) {
    const double f = bezier_arc_length(seg, 0.0, t, opt_) - target;
    if (std::abs(f) <= eps) break;
    if (f > 0) hi = t;
    else lo = t;
    const double speed = glm::length(bezier_de_casteljau(hodo, t));
    double next = speed > 0 ? t - f / speed : -1.0;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // bisection safeguard
    if (next == t || hi - lo < 1e-16) break;
    t = next;
  }
  return double(k) + t;
}

std::vector<double> sample_parameters(const PiecewiseBezier& c, size_t n, bool arc_length) {
  CGPIPE_CHECK(n >= 2 && c.segments() > 0);
  std::vector<double> ts(n);
  const double segs = double(c.segments());
  if (!arc_length) {
    for (size_t i = 0; i < n; ++i) ts[i] = segs * double(i) / double(n - 1);
    ts[n - 1] = segs;
    return ts;
  }
  ArcLengthTable table(c);
  for (size_t i = 0; i < n; ++i) ts[i] = table.parameter_at(table.length() * double(i) / double(n - 1));
  ts[0] = 0.0;
  ts[n - 1] = segs;
  return ts;
}

double point_segment_distance(const Point& p, const Point& a, const Point& b) {
  const Point ab = b - a;
  const double len2 = glm::dot(ab, ab);
  double u = len2 > 0 ? glm::dot(p - a, ab) / len2 : 0.0;
  u = std::clamp(u, 0.0, 1.0);
  return glm::length(p - (a + u * ab));
}

std::vector<double> flatten(const PiecewiseBezier& c, const FlattenOptions& opt) {
  if (!(opt.tolerance > 0) || !std::isfinite(opt.tolerance))
    fail("flattening tolerance must be a positive number, got {}", opt.tolerance);
  CGPIPE_CHECK(c.segments() > 0);
  constexpr int kMaxDepth = 48;  // below 2^-48 of a segment the chord is exact to rounding
  struct Item {
    std::vector<Point> ctrl;
    double t0, t1;
    int depth;
  };
  std::vector<double> ts{0.0};
  std::vector<Item> stack;
  std::vector<Point> left, right;
  for (size_t k = 0; k < c.segments(); ++k) {
    const auto seg = c.segment(k);
    stack.push_back({std::vector<Point>(seg.begin(), seg.end()), double(k), double(k + 1), 0});
    while (!stack.empty()) {
      Item item = std::move(stack.back());
      stack.pop_back();
      const Point& a = item.ctrl.front();
      const Point& b = item.ctrl.back();
      double dev = 0.0;
      for (size_t i = 1; i + 1 < item.ctrl.size(); ++i)
        dev = std::max(dev, point_segment_distance(item.ctrl[i], a, b));
      if (dev <= opt.tolerance || item.depth >= kMaxDepth) {
        ts.push_back(item.t1);
        if (ts.size() > opt.max_points)
          fail("flattening to tolerance {} needs more than {} points", opt.tolerance,
               opt.max_points);
        continue;
      }
      bezier_split(item.ctrl, 0.5, left, right);
      const double tm = 0.5 * (item.t0 + item.t1);
      stack.push_back({right, tm, item.t1, item.depth + 1});  // right after left
      stack.push_back({left, item.t0, tm, item.depth + 1});
    }
  }
  return ts;
}

}  // namespace cgpipe::geometry
