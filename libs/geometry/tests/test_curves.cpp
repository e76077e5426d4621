// Curves against closed forms and against each other (curves.hpp).
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "cgpipe/core/error.hpp"
#include "cgpipe/geometry/curves.hpp"

using namespace cgpipe::geometry;

namespace {

std::vector<Point> random_points(std::mt19937& rng, size_t n, double range = 10.0) {
  std::uniform_real_distribution<double> d(-range, range);
  std::vector<Point> p(n);
  for (auto& q : p) q = Point(d(rng), d(rng), d(rng));
  return p;
}

double dist(const Point& a, const Point& b) { return glm::length(a - b); }

// A random valid knot vector (sometimes with repeated knots, clamped or not).
std::vector<double> random_knots(std::mt19937& rng, size_t n_ctrl, int p) {
  const size_t m = n_ctrl + size_t(p) + 1;
  std::uniform_real_distribution<double> d(0.1, 1.0);
  std::vector<double> k;
  double t = 0;
  const bool clamped = rng() % 2;
  for (;;) {
    k.clear();
    while (k.size() < m) {
      size_t mult = 1;
      if (rng() % 4 == 0) mult = 1 + rng() % size_t(p);  // up to p inside
      if (clamped && (k.empty() || k.size() + size_t(p) + 1 >= m)) mult = size_t(p) + 1;
      for (size_t i = 0; i < mult && k.size() < m; ++i) k.push_back(t);
      t += d(rng);
    }
    if (k[size_t(p)] < k[n_ctrl]) return k;  // a non-empty domain
  }
}

}  // namespace

TEST(Bezier, ThreeEvaluationsAgreeOnRandomCurves) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ut(0.0, 1.0);
  int cases = 0;
  for (int c = 0; c < 3000; ++c) {
    const size_t n = 1 + rng() % 11;  // degree 0..10
    const auto ctrl = random_points(rng, n);
    for (int k = 0; k < 5; ++k) {
      const double t = k == 0 ? 0.0 : k == 1 ? 1.0 : ut(rng);
      const Point a = bezier_de_casteljau(ctrl, t);
      const Point b = bezier_bernstein(ctrl, t);
      const Point m = bezier_matrix_form(ctrl, t);
      ASSERT_LT(dist(a, b), 1e-10) << "degree " << n - 1 << " t " << t;
      ASSERT_LT(dist(a, m), 1e-8) << "degree " << n - 1 << " t " << t;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 15000);
}

TEST(Bezier, CubicBasisMatrixIsTheGeneralMatrixAtDegreeThree) {
  const auto m = bezier_basis_matrix(3);
  const glm::dmat4 b = bezier_cubic_basis();
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) EXPECT_EQ(m[size_t(i * 4 + k)], b[k][i]) << i << "," << k;
  std::mt19937 rng(8);
  for (int c = 0; c < 500; ++c) {
    const auto g = random_points(rng, 4);
    const double t = double(c) / 499.0;
    EXPECT_LT(dist(cubic_matrix_eval(std::span<const Point, 4>(g.data(), 4), b, t),
                   bezier_de_casteljau(g, t)), 1e-11);
  }
}

TEST(Bezier, EndpointInterpolationAndConvexHullBound) {
  std::mt19937 rng(9);
  for (int c = 0; c < 200; ++c) {
    const auto ctrl = random_points(rng, 2 + rng() % 8);
    EXPECT_EQ(bezier_de_casteljau(ctrl, 0.0), ctrl.front());
    EXPECT_EQ(bezier_de_casteljau(ctrl, 1.0), ctrl.back());
    // Every coordinate lies within the control points' range (convex hull property).
    for (double t = 0; t <= 1.0; t += 0.05) {
      const Point p = bezier_de_casteljau(ctrl, t);
      for (int a = 0; a < 3; ++a) {
        double lo = 1e300, hi = -1e300;
        for (auto& q : ctrl) lo = std::min(lo, q[a]), hi = std::max(hi, q[a]);
        EXPECT_GE(p[a], lo - 1e-12);
        EXPECT_LE(p[a], hi + 1e-12);
      }
    }
  }
}

TEST(Bezier, DegreeElevationAndSubdivisionKeepTheCurve) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> ut(0.0, 1.0);
  std::vector<Point> left, right;
  for (int c = 0; c < 500; ++c) {
    const auto ctrl = random_points(rng, 1 + rng() % 9);
    const auto up = bezier_elevate(ctrl);
    ASSERT_EQ(up.size(), ctrl.size() + 1);
    const double ts = ut(rng);
    bezier_split(ctrl, ts, left, right);
    for (int k = 0; k < 10; ++k) {
      const double t = ut(rng);
      EXPECT_LT(dist(bezier_de_casteljau(up, t), bezier_de_casteljau(ctrl, t)), 1e-10);
      EXPECT_LT(dist(bezier_de_casteljau(left, t), bezier_de_casteljau(ctrl, ts * t)), 1e-10);
      EXPECT_LT(dist(bezier_de_casteljau(right, t), bezier_de_casteljau(ctrl, ts + (1 - ts) * t)),
                1e-10);
    }
  }
}

TEST(Bezier, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ut(0.1, 0.9);
  for (int c = 0; c < 300; ++c) {
    const auto ctrl = random_points(rng, 2 + rng() % 7, 1.0);
    const double t = ut(rng), h = 1e-4;
    for (int order = 1; order <= 3; ++order) {
      const Point fd = (bezier_derivative(ctrl, t + h, order - 1) -
                        bezier_derivative(ctrl, t - h, order - 1)) / (2 * h);
      const Point an = bezier_derivative(ctrl, t, order);
      EXPECT_LT(dist(fd, an), 1e-5 * std::max(1.0, glm::length(an))) << "order " << order;
    }
    EXPECT_EQ(bezier_derivative(ctrl, t, int(ctrl.size())), Point(0.0));  // beyond the degree
  }
}

TEST(Hermite, MatchesItsCubicPolynomialAndBezierForm) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> ut(0.0, 1.0);
  for (int c = 0; c < 1000; ++c) {
    const auto g = random_points(rng, 4);  // p0, p1, m0, m1
    const PiecewiseBezier b = hermite_to_bezier(std::span(g).first(2), std::span(g).last(2));
    // Closed form of the Bezier points (Foley 11.2.2): P2 = p0 + m0/3, P3 = p1 − m1/3.
    EXPECT_LT(dist(b.points[1], g[0] + g[2] / 3.0), 1e-12);
    EXPECT_LT(dist(b.points[2], g[1] - g[3] / 3.0), 1e-12);
    const double t = ut(rng);
    const Point h = hermite(g[0], g[1], g[2], g[3], t);
    EXPECT_LT(dist(h, cubic_matrix_eval(std::span<const Point, 4>(g.data(), 4), hermite_basis(), t)), 1e-11);
    EXPECT_LT(dist(h, evaluate(b, t)), 1e-11);
    // End conditions of the Hermite form.
    EXPECT_LT(dist(derivative(b, 0.0, 1), g[2]), 1e-11);
    EXPECT_LT(dist(derivative(b, 1.0, 1), g[3]), 1e-11);
    // Round trip back to Hermite geometry.
    const auto back = bezier_to_hermite(std::span<const Point, 4>(b.points.data(), 4));
    for (int i = 0; i < 4; ++i) EXPECT_LT(dist(back[size_t(i)], g[size_t(i)]), 1e-10);
  }
}

TEST(BSpline, UniformCubicBasisMatrixEqualsDeBoorOnUniformKnots) {
  std::mt19937 rng(13);
  for (int c = 0; c < 200; ++c) {
    const size_t n = 4 + rng() % 8;
    BSpline s{3, random_points(rng, n), uniform_knots(n, 3)};
    const PiecewiseBezier b = uniform_cubic_bspline_to_bezier(s.control);
    ASSERT_EQ(b.segments(), n - 3);
    for (size_t seg = 0; seg + 3 < n; ++seg)
      for (double t = 0; t <= 1.0; t += 0.125) {
        const Point m = cubic_matrix_eval(std::span<const Point, 4>(s.control.data() + seg, 4),
                                          bspline_uniform_basis(), t);
        EXPECT_LT(dist(m, de_boor(s, double(seg) + 3 + t)), 1e-10);
        EXPECT_LT(dist(m, evaluate(b, double(seg) + t)), 1e-10);
      }
  }
}

TEST(BSpline, DeBoorEqualsCoxDeBoorSumAndBasisIsAPartitionOfUnity) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> ut(0.0, 1.0);
  int checked = 0;
  for (int c = 0; c < 1500; ++c) {
    const int p = 1 + int(rng() % 5);
    const size_t n = size_t(p) + 1 + rng() % 8;
    BSpline s{p, random_points(rng, n), random_knots(rng, n, p)};
    ASSERT_NO_THROW(validate_bspline(s)) << c;
    for (int k = 0; k < 4; ++k) {
      const double t = k == 0   ? s.domain_begin()
                       : k == 1 ? s.domain_end()
                                : s.domain_begin() + ut(rng) * (s.domain_end() - s.domain_begin());
      Point sum(0.0);
      double unity = 0.0;
      for (size_t i = 0; i < n; ++i) {
        const double b = cox_de_boor(s.knots, i, p, t, s.domain_end());
        EXPECT_GE(b, -1e-14);
        unity += b;
        sum += b * s.control[i];
      }
      EXPECT_NEAR(unity, 1.0, 1e-12);
      EXPECT_LT(dist(sum, de_boor(s, t)), 1e-9) << "case " << c << " t " << t;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 6000);
}

TEST(BSpline, KnotInsertionAndBezierConversionKeepTheCurve) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> ut(0.0, 1.0);
  for (int c = 0; c < 500; ++c) {
    const int p = 1 + int(rng() % 5);
    const size_t n = size_t(p) + 1 + rng() % 7;
    BSpline s{p, random_points(rng, n), random_knots(rng, n, p)};
    const double a = s.domain_begin(), b = s.domain_end();
    const BSpline r = insert_knot(s, a + ut(rng) * (b - a));
    ASSERT_EQ(r.control.size(), n + 1);
    for (int k = 0; k < 8; ++k) {
      const double t = a + ut(rng) * (b - a);
      EXPECT_LT(dist(de_boor(r, t), de_boor(s, t)), 1e-9);
    }
    // B-spline -> Bezier: segment j covers the j-th non-empty knot span of the domain.
    const PiecewiseBezier bz = bspline_to_bezier(s);
    std::vector<double> spans;
    for (size_t i = size_t(p); i < n; ++i)
      if (s.knots[i] < s.knots[i + 1]) spans.push_back(s.knots[i]);
    spans.push_back(b);
    ASSERT_EQ(bz.segments() + 1, spans.size());
    for (size_t j = 0; j + 1 < spans.size(); ++j)
      for (double t = 0; t <= 1.0; t += 0.25) {
        const double u = spans[j] + t * (spans[j + 1] - spans[j]);
        EXPECT_LT(dist(evaluate(bz, double(j) + t), de_boor(s, u)), 1e-8) << "case " << c;
      }
  }
}

TEST(BSpline, CubicRoundTripsBetweenBases) {
  std::mt19937 rng(16);
  for (int c = 0; c < 1000; ++c) {
    const auto g = random_points(rng, 4);
    const std::span<const Point, 4> gs(g.data(), 4);
    const auto bs = bezier_to_uniform_bspline(gs);
    const PiecewiseBezier back = uniform_cubic_bspline_to_bezier(bs);
    for (int i = 0; i < 4; ++i) EXPECT_LT(dist(back.points[size_t(i)], g[size_t(i)]), 1e-10);
    // Through the general (Boehm) conversion on uniform knots as well.
    BSpline s{3, bs, uniform_knots(4, 3)};
    const PiecewiseBezier boehm = bspline_to_bezier(s);
    ASSERT_EQ(boehm.points.size(), 4u);
    for (int i = 0; i < 4; ++i) EXPECT_LT(dist(boehm.points[size_t(i)], g[size_t(i)]), 1e-10);
  }
}

TEST(BSpline, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> ut(0.05, 0.95);
  for (int c = 0; c < 300; ++c) {
    const int p = 2 + int(rng() % 4);
    const size_t n = size_t(p) + 1 + rng() % 6;
    BSpline s{p, random_points(rng, n, 1.0), open_uniform_knots(n, p)};
    const double t = ut(rng), h = 1e-5;
    // Away from knots the curve is polynomial: keep the stencil in one span.
    const size_t k = find_span(s, t);
    if (t - h < s.knots[k] || t + h >= s.knots[k + 1]) continue;
    for (int order = 1; order <= 2; ++order) {
      const Point fd = (bspline_derivative(s, t + h, order - 1) - bspline_derivative(s, t - h, order - 1)) / (2 * h);
      const Point an = bspline_derivative(s, t, order);
      EXPECT_LT(dist(fd, an), 1e-4 * std::max(1.0, glm::length(an)));
    }
  }
}

TEST(BSpline, InvalidKnotVectorsAreErrors) {
  BSpline s{3, std::vector<Point>(5, Point(0.0)), uniform_knots(5, 3)};
  EXPECT_NO_THROW(validate_bspline(s));
  auto bad = s;
  bad.knots.pop_back();
  EXPECT_THROW(validate_bspline(bad), cgpipe::Error);
  bad = s;
  std::swap(bad.knots[3], bad.knots[4]);
  EXPECT_THROW(validate_bspline(bad), cgpipe::Error);
  bad = s;
  bad.knots[4] = bad.knots[5] = bad.knots[3] = bad.knots[2];  // multiplicity > p inside
  EXPECT_THROW(validate_bspline(bad), cgpipe::Error);
  bad = s;
  bad.knots[6] = NAN;
  EXPECT_THROW(validate_bspline(bad), cgpipe::Error);
  bad = s;
  bad.degree = 0;
  EXPECT_THROW(validate_bspline(bad), cgpipe::Error);
  bad = s;
  bad.control.resize(3);
  bad.knots.resize(7);
  EXPECT_THROW(validate_bspline(bad), cgpipe::Error);  // fewer than p + 1 points
  bad = s;
  for (auto& k : bad.knots) k = 1.0;
  EXPECT_THROW(validate_bspline(bad), cgpipe::Error);  // empty domain
}

TEST(ArcLength, StraightLineWithUnevenSpeedAndCircleArc) {
  // Collinear control points at uneven spacing: length = distance, speed not constant.
  PiecewiseBezier line{3, {Point(0, 0, 0), Point(0.1, 0.2, 0), Point(2.0, 4.0, 0), Point(3, 6, 0)}};
  ArcLengthTable table(line);
  EXPECT_NEAR(table.length(), std::sqrt(45.0), 1e-12);
  for (double s = 0; s <= table.length(); s += 0.37) {
    const double t = table.parameter_at(s);
    EXPECT_NEAR(glm::length(evaluate(line, t)), s, 1e-9);  // the line starts at the origin
  }
  // A quarter circle of radius r by the standard cubic (k = 4/3 (sqrt 2 − 1)): the radius error
  // is below 2.8e-4 r, so the length is within that of π r / 2.
  const double r = 2.0, k = 4.0 / 3.0 * (std::sqrt(2.0) - 1.0);
  PiecewiseBezier arc{3, {Point(r, 0, 0), Point(r, k * r, 0), Point(k * r, r, 0), Point(0, r, 0)}};
  const double len = ArcLengthTable(arc).length();
  EXPECT_NEAR(len, std::numbers::pi * r / 2, 2.8e-4 * r * std::numbers::pi / 2);
  // And against an independent dense polyline sum.
  double poly = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) poly += dist(evaluate(arc, double(i) / n), evaluate(arc, double(i + 1) / n));
  EXPECT_NEAR(len, poly, 1e-9);
}

TEST(ArcLength, InversionAndEqualSpacingOnRandomCurves) {
  std::mt19937 rng(18);
  std::uniform_real_distribution<double> ut(0.0, 1.0);
  for (int c = 0; c < 100; ++c) {
    const int deg = 1 + int(rng() % 5);
    const size_t segs = 1 + rng() % 3;
    PiecewiseBezier curve{deg, random_points(rng, segs * size_t(deg) + 1)};
    ArcLengthTable table(curve);
    for (int k = 0; k < 10; ++k) {
      const double t = ut(rng) * double(segs);
      EXPECT_NEAR(table.parameter_at(table.length_at(t)), t, 1e-7 * double(segs));
    }
    const auto ts = sample_parameters(curve, 33, true);
    for (size_t i = 0; i + 1 < ts.size(); ++i)
      EXPECT_NEAR(table.length_at(ts[i + 1]) - table.length_at(ts[i]), table.length() / 32,
                  1e-8 * table.length());
  }
}

TEST(Flatten, MeetsItsToleranceOnDenseSampling) {
  std::mt19937 rng(19);
  for (int c = 0; c < 200; ++c) {
    const int deg = 2 + int(rng() % 6);
    const size_t segs = 1 + rng() % 3;
    PiecewiseBezier curve{deg, random_points(rng, segs * size_t(deg) + 1)};
    const double tol = c % 2 ? 1e-3 : 0.05;
    const auto ts = flatten(curve, {.tolerance = tol});
    ASSERT_GE(ts.size(), 2u);
    EXPECT_EQ(ts.front(), 0.0);
    EXPECT_EQ(ts.back(), double(segs));
    double worst = 0;
    for (size_t i = 0; i + 1 < ts.size(); ++i) {
      const Point a = evaluate(curve, ts[i]), b = evaluate(curve, ts[i + 1]);
      for (int k = 1; k < 16; ++k) {
        const double t = ts[i] + (ts[i + 1] - ts[i]) * k / 16.0;
        worst = std::max(worst, point_segment_distance(evaluate(curve, t), a, b));
      }
    }
    EXPECT_LE(worst, tol * (1 + 1e-9)) << "case " << c;
  }
  PiecewiseBezier curve{3, {Point(0.0), Point(1, 1, 0), Point(2, -1, 0), Point(3, 0, 0)}};
  EXPECT_THROW(flatten(curve, {.tolerance = 0}), cgpipe::Error);
  EXPECT_THROW(flatten(curve, {.tolerance = 1e-9, .max_points = 100}), cgpipe::Error);
}

TEST(Subdivision, ChaikinConvergesToTheQuadraticBSpline) {
  std::mt19937 rng(20);
  const auto poly = random_points(rng, 6);
  // Closed polygon: the periodic uniform quadratic B-spline (control points wrapped by 2).
  std::vector<Point> wrapped = poly;
  wrapped.push_back(poly[0]);
  wrapped.push_back(poly[1]);
  BSpline s{2, wrapped, uniform_knots(wrapped.size(), 2)};
  std::vector<Point> dense;
  for (int i = 0; i <= 60000; ++i)
    dense.push_back(de_boor(s, s.domain_begin() + (s.domain_end() - s.domain_begin()) * i / 60000.0));
  auto max_dist = [&](const std::vector<Point>& pts) {
    double worst = 0;
    for (const Point& p : pts) {
      double best = 1e300;
      for (size_t i = 0; i + 1 < dense.size(); ++i)
        best = std::min(best, point_segment_distance(p, dense[i], dense[i + 1]));
      worst = std::max(worst, best);
    }
    return worst;
  };
  double prev = 1e300;
  for (int it = 3; it <= 6; ++it) {
    const auto refined = chaikin(poly, {.iterations = it, .closed = true});
    ASSERT_EQ(refined.size(), poly.size() << it);
    const double d = max_dist(refined);
    // The refined polygon is the control polygon of the same curve: its distance to the curve
    // drops by 4 per step.
    EXPECT_LT(d, prev / 3.5) << it;
    prev = d;
  }
  EXPECT_LT(prev, 5e-3);
  // Open polygon: 2(n − 1) points per step.
  EXPECT_EQ(chaikin(poly, {.iterations = 1}).size(), 10u);
}

TEST(Subdivision, FourPointInterpolatesAndReproducesCubics) {
  auto cubic = [](double x) { return Point(x, 0.5 * x * x * x - 2 * x * x + x - 3, -x * x + 0.25 * x); };
  for (size_t n : {4u, 5u, 9u}) {
    std::vector<Point> poly;
    for (size_t i = 0; i < n; ++i) poly.push_back(cubic(double(i)));
    const auto r = four_point(poly, {.iterations = 3});
    ASSERT_EQ(r.size(), (n - 1) * 8 + 1);
    for (size_t i = 0; i < r.size(); ++i) EXPECT_LT(dist(r[i], cubic(double(i) / 8.0)), 1e-9) << i;
  }
  std::mt19937 rng(21);
  const auto poly = random_points(rng, 7);
  const auto r = four_point(poly, {.iterations = 2, .closed = true});
  ASSERT_EQ(r.size(), 28u);
  for (size_t i = 0; i < poly.size(); ++i) EXPECT_EQ(r[4 * i], poly[i]);  // interpolating
}
