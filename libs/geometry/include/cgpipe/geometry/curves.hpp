// Parametric polynomial curves: Hermite, Bezier (any degree), B-splines (uniform cubic by its
// basis matrix; any degree and knot vector by de Boor), basis conversions, Chaikin and 4-point
// subdivision, derivatives, arc length and adaptive flattening. Foley, van Dam et al.,
// "Computer Graphics: Principles and Practice" 2nd ed., ch. 11; Piegl & Tiller, "The NURBS
// Book" (A2.2, A3.1, Boehm insertion A5.1); Farin, "Curves and Surfaces for CAGD";
// Dyn, Levin & Gregory, "A 4-point interpolatory subdivision scheme", CAGD 4 (1987).
//
// Points are glm::dvec3; a 2D curve is a 3D curve with z = 0. Every curve kind can be turned
// into a PiecewiseBezier (segments of one degree sharing end points), on which arc length,
// sampling and flattening work.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <span>
#include <vector>

namespace cgpipe::geometry {

using Point = glm::dvec3;

// ---- cubic basis matrices (Foley 11.2): Q(t) = G · M · T(t), T(t) = (t³, t², t, 1) ----------
// G has the four geometry vectors as columns; M is column-major (glm), M[col][row].
glm::dmat4 hermite_basis();          // G = (P1, P4, R1, R4): end points and end tangents
glm::dmat4 bezier_cubic_basis();     // G = (P1, P2, P3, P4)
glm::dmat4 bspline_uniform_basis();  // G = (P_{i-3} .. P_i), the 1/6 matrix
// Q(t) = G · M · T(t) for a cubic given by four geometry vectors and a basis matrix.
Point cubic_matrix_eval(std::span<const Point, 4> g, const glm::dmat4& m, double t);
// Basis change of one cubic segment: the geometry G' with G'·M_to = G·M_from.
std::vector<Point> change_cubic_basis(std::span<const Point, 4> g, const glm::dmat4& m_from,
                                      const glm::dmat4& m_to);

// ---- Hermite --------------------------------------------------------------------------------
// p(t) = (2t³−3t²+1) p0 + (t³−2t²+t) m0 + (−2t³+3t²) p1 + (t³−t²) m1.
Point hermite(const Point& p0, const Point& p1, const Point& m0, const Point& m1, double t);

// ---- Bezier (any degree n = ctrl.size() − 1 >= 0) -------------------------------------------
double bernstein(int n, int i, double t);  // C(n,i) t^i (1−t)^(n−i)
Point bezier_de_casteljau(std::span<const Point> ctrl, double t);
Point bezier_bernstein(std::span<const Point> ctrl, double t);
// The power-basis matrix M (n+1)x(n+1), row-major: M[i*(n+1)+k] = coefficient of t^(n−k) in
// B_{i,n}(t), so that Q(t) = G · M · T(t) with T = (t^n, ..., t, 1). For n = 3 it is
// bezier_cubic_basis().
std::vector<double> bezier_basis_matrix(int n);
Point bezier_matrix_form(std::span<const Point> ctrl, double t);
// Degree elevation: the n+2 points of the same curve at degree n+1.
std::vector<Point> bezier_elevate(std::span<const Point> ctrl);
// Splits at t into two curves of the same degree (de Casteljau's triangle edges).
void bezier_split(std::span<const Point> ctrl, double t, std::vector<Point>& left,
                  std::vector<Point>& right);
// Control points of the hodograph (the derivative, degree n−1): n (P_{i+1} − P_i).
std::vector<Point> bezier_hodograph(std::span<const Point> ctrl);
// d^k/dt^k at t (zero beyond the degree).
Point bezier_derivative(std::span<const Point> ctrl, double t, int order);

// ---- B-splines -----------------------------------------------------------------------------
// A B-spline of degree p with n+1 control points has n+p+2 non-decreasing knots; its domain is
// [knots[p], knots[n+1]].
struct BSpline {
  int degree = 3;
  std::vector<Point> control;
  std::vector<double> knots;

  double domain_begin() const { return knots[size_t(degree)]; }
  double domain_end() const { return knots[control.size()]; }
};

// Knots 0, 1, ..., n+p+1 (the uniform B-spline; domain [p, n+1]).
std::vector<double> uniform_knots(size_t num_control, int degree);
// p+1 zeros, uniform interior knots, p+1 ones: the curve interpolates its end points.
std::vector<double> open_uniform_knots(size_t num_control, int degree);
// Throws cgpipe::Error unless degree >= 1, num_control >= degree + 1, the count is
// num_control + degree + 1, knots are finite and non-decreasing, no interior knot has
// multiplicity above degree + 1 and the domain is not empty.
void validate_bspline(const BSpline& s);

// de Boor's algorithm (NURBS Book A3.1 with the triangular scheme); t clamped to the domain.
Point de_boor(const BSpline& s, double t);
// The span index k with knots[k] <= t < knots[k+1] inside the domain (last span at the end).
size_t find_span(const BSpline& s, double t);
// The basis function N_{i,p}(t) by the Cox–de Boor recursion (right-open intervals; at the
// domain end the last non-empty span is closed).
double cox_de_boor(std::span<const double> knots, size_t i, int p, double t, double domain_end);
// The derivative B-spline (degree p−1): Q_i = p (P_{i+1} − P_i) / (t_{i+p+1} − t_{i+1}).
BSpline bspline_derivative_curve(const BSpline& s);
Point bspline_derivative(const BSpline& s, double t, int order);
// Boehm's knot insertion of one knot t inside the domain (same curve, one more point).
BSpline insert_knot(const BSpline& s, double t);

// ---- piecewise Bezier: the common form -------------------------------------------------------
// Segment k is points[k·degree .. k·degree + degree]; the global parameter runs over
// [0, segments], segment k on [k, k+1].
struct PiecewiseBezier {
  int degree = 3;
  std::vector<Point> points;
  size_t segments() const { return degree > 0 ? (points.size() - 1) / size_t(degree) : 0; }
  std::span<const Point> segment(size_t k) const {
    return {points.data() + k * size_t(degree), size_t(degree) + 1};
  }
};
Point evaluate(const PiecewiseBezier& c, double t);
Point derivative(const PiecewiseBezier& c, double t, int order);

// One Bezier per non-empty knot span of the domain, by inserting every distinct knot in the
// domain up to multiplicity p (Boehm); the segments are in order and share end points.
PiecewiseBezier bspline_to_bezier(const BSpline& s);
// Hermite spline through points with tangents (one cubic per consecutive pair).
PiecewiseBezier hermite_to_bezier(std::span<const Point> points, std::span<const Point> tangents);
// The uniform cubic B-spline of the control polygon: one cubic per 4 consecutive points
// (basis matrix conversion, Foley 11.2.3).
PiecewiseBezier uniform_cubic_bspline_to_bezier(std::span<const Point> control);
// Bezier cubic -> Hermite (p0, p1, m0, m1) and -> uniform B-spline geometry (4 points).
std::vector<Point> bezier_to_hermite(std::span<const Point, 4> bezier);
std::vector<Point> bezier_to_uniform_bspline(std::span<const Point, 4> bezier);

// ---- subdivision of control polygons -----------------------------------------------------------
struct SubdivisionOptions {
  int iterations = 4;
  bool closed = false;  // the polygon is a loop
};
// Chaikin corner cutting: each edge (P_i, P_{i+1}) gives 3/4 P_i + 1/4 P_{i+1} and
// 1/4 P_i + 3/4 P_{i+1}; the limit is the uniform quadratic B-spline of the polygon (open
// polygons keep neither end point: the limit runs between the first and last edge midpoints).
std::vector<Point> chaikin(std::span<const Point> polygon, const SubdivisionOptions& opt);
// The interpolating 4-point scheme (w = 1/16): old points stay, each edge gets
// −w(P_{i−1} + P_{i+2}) + (1/2 + w)(P_i + P_{i+1}). Open polygons extend their ends by
// cubic extrapolation (quadratic/linear for 3/2 points), so cubics are reproduced up to the ends.
std::vector<Point> four_point(std::span<const Point> polygon, const SubdivisionOptions& opt);

// ---- arc length, sampling, flattening ------------------------------------------------------------
struct ArcLengthOptions {
  double tolerance = 1e-10;  // relative, per adaptive Gauss–Legendre interval
  int max_depth = 30;
};
// Arc length of one Bezier over [t0, t1] by adaptive 7-point Gauss–Legendre quadrature.
double bezier_arc_length(std::span<const Point> ctrl, double t0, double t1,
                         const ArcLengthOptions& opt = {});

// Arc-length parameterization: cumulative lengths per segment, and s -> t by Newton's method
// safeguarded by bisection.
class ArcLengthTable {
 public:
  explicit ArcLengthTable(const PiecewiseBezier& c, const ArcLengthOptions& opt = {});
  double length() const { return cumulative_.back(); }
  // The global parameter t whose arc length from 0 is s (clamped to [0, length]).
  double parameter_at(double s) const;
  // Arc length from 0 to global parameter t.
  double length_at(double t) const;

 private:
  const PiecewiseBezier* curve_;
  ArcLengthOptions opt_;
  std::vector<double> cumulative_;  // segments + 1 entries
};

// n >= 2 samples: uniform in parameter, or (arc_length) at equal arc-length spacing.
std::vector<double> sample_parameters(const PiecewiseBezier& c, size_t n, bool arc_length);

struct FlattenOptions {
  double tolerance = 1e-3;      // max distance between curve and polyline (absolute)
  size_t max_points = 1 << 20;  // more is an Error (tolerance too small for the curve)
};
// Adaptive flattening: a segment is split at 1/2 until its interior control points lie within
// `tolerance` of the chord (the curve lies in their convex hull, so then within tolerance of
// the chord too). Returns the polyline's global parameters (first 0, last segments()).
std::vector<double> flatten(const PiecewiseBezier& c, const FlattenOptions& opt);

// Distance from p to segment [a, b].
double point_segment_distance(const Point& p, const Point& a, const Point& b);

}  // namespace cgpipe::geometry
