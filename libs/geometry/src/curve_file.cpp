// Reading and running curve files (curve_file.hpp).
#include "cgpipe/geometry/curve_file.hpp"

#include <glm/geometric.hpp>

#include <cmath>

#include "cgpipe/core/error.hpp"
#include "cgpipe/geometry/sweep.hpp"

namespace cgpipe::geometry {
namespace {

constexpr size_t kMaxControlPoints = 100000;
constexpr size_t kMaxSamples = 1000000;
constexpr size_t kMaxSubdivisionPoints = size_t(1) << 22;
constexpr int kMaxBezierDegree = 64;
constexpr int kMaxBSplineDegree = 32;

// A list of points of one dimension (2 or 3); `dim` is set by the first point, 0 = unknown.
std::vector<Point> read_points(const json::Value& v, int& dim, const char* what) {
  const auto& a = v.as_array();
  if (a.size() > kMaxControlPoints)
    throw Error(fmt::format("at most {} {} are accepted, got {}", kMaxControlPoints, what, a.size()),
                {}, v.line());
  std::vector<Point> pts;
  pts.reserve(a.size());
  for (const auto& p : a) {
    const std::vector<double> xs = json::numbers(p, 2, 3, "a point [x, y] or [x, y, z]");
    if (dim == 0) dim = int(xs.size());
    if (int(xs.size()) != dim)
      throw Error(fmt::format("all points must have {} coordinates", dim), {}, p.line());
    for (double x : xs)
      if (!std::isfinite(x)) throw Error("point coordinates must be finite", {}, p.line());
    pts.push_back(Point(xs[0], xs[1], xs.size() == 3 ? xs[2] : 0.0));
  }
  return pts;
}

std::array<double, 3> read_color(json::ObjectReader& r, std::string_view key, std::array<double, 3> def) {
  if (const json::Value* v = r.optional(key)) {
    double c[3];
    json::read_finite(*v, c, 3, "a color [r, g, b]");
    for (double x : c)
      if (x < 0 || x > 1) throw Error("color components must be in [0, 1]", {}, v->line());
    return {c[0], c[1], c[2]};
  }
  return def;
}

json::Value point_json(const Point& p, int dim) {
  json::Value::Array a{p.x, p.y};
  if (dim == 3) a.push_back(p.z);
  return json::Value(std::move(a));
}

}  // namespace

const char* curve_type_name(CurveType t) {
  switch (t) {
    case CurveType::Hermite: return "hermite";
    case CurveType::Bezier: return "bezier";
    case CurveType::BSpline: return "bspline";
    case CurveType::Chaikin: return "chaikin";
    case CurveType::FourPoint: return "four-point";
  }
  return "?";
}

CurveJob parse_curve_job(const json::Value& root) {
  json::ObjectReader r(root, "curve file");
  CurveJob job;
  const json::Value& type_v = r.required("type");
  const std::string type = r.choice("type", "", {"hermite", "bezier", "bspline", "chaikin", "four-point"});
  job.type = type == "hermite"   ? CurveType::Hermite
             : type == "bezier"  ? CurveType::Bezier
             : type == "bspline" ? CurveType::BSpline
             : type == "chaikin" ? CurveType::Chaikin
                                 : CurveType::FourPoint;
  const json::Value& pts_v = r.required("points");
  int dim = 0;
  job.points = read_points(pts_v, dim, "points");
  job.dimension = dim == 0 ? 2 : dim;
  const bool curve = job.type == CurveType::Hermite || job.type == CurveType::Bezier ||
                     job.type == CurveType::BSpline;
  auto not_for = [&](std::string_view key, const char* which) {
    if (const json::Value* v = r.optional(key))
      throw Error(fmt::format("\"{}\" applies to {} only, not to type \"{}\"", key, which, type), {},
                  v->line());
  };
  const size_t n = job.points.size();
  auto need = [&](size_t k) {
    if (n < k)
      throw Error(fmt::format("a {} curve needs at least {} points, got {}", type, k, n), {}, pts_v.line());
  };
  (void)type_v;

  if (job.type == CurveType::Hermite) {
    need(2);
    const json::Value& t = r.required("tangents");
    job.tangents = read_points(t, dim, "tangents");
    if (job.tangents.size() != n)
      throw Error(fmt::format("hermite needs one tangent per point: {} points, {} tangents", n,
                              job.tangents.size()), {}, t.line());
  } else {
    not_for("tangents", "hermite");
  }
  if (job.type == CurveType::Bezier) {
    need(2);
    const json::Value* d = r.optional("degree");
    job.degree = d ? int(d->as_int(1, kMaxBezierDegree)) : int(std::min<size_t>(n - 1, kMaxBezierDegree));
    if ((n - 1) % size_t(job.degree) != 0)
      throw Error(fmt::format("a piecewise Bezier of degree {} needs k·{} + 1 points, got {}",
                              job.degree, job.degree, n), {}, d ? d->line() : pts_v.line());
  } else if (job.type == CurveType::BSpline) {
    const json::Value* d = r.optional("degree");
    job.degree = d ? int(d->as_int(1, kMaxBSplineDegree)) : 3;
    need(size_t(job.degree) + 1);
    const json::Value* k = r.optional("knots");
    if (!k || k->is_string()) {
      const std::string kind = k ? k->as_string() : "uniform";
      if (kind == "uniform") job.knots = uniform_knots(n, job.degree);
      else if (kind == "open-uniform") job.knots = open_uniform_knots(n, job.degree);
      else throw Error(fmt::format("knots must be \"uniform\", \"open-uniform\" or a list of numbers, got \"{}\"", kind), {}, k->line());
    } else {
      const auto& a = k->as_array();
      if (a.size() > n + size_t(job.degree) + 1 + 1000)
        throw Error("too many knots", {}, k->line());
      for (const auto& x : a) job.knots.push_back(x.as_number());
    }
    BSpline s{job.degree, job.points, job.knots};
    try {
      validate_bspline(s);
    } catch (Error& e) {
      e.with_line(k ? k->line() : pts_v.line());
      throw;
    }
  } else {
    not_for("degree", "bezier and bspline");
  }
  if (job.type != CurveType::BSpline) not_for("knots", "bspline");

  if (curve) {
    not_for("closed", "chaikin and four-point");
    not_for("iterations", "chaikin and four-point");
    const json::Value* sv = r.optional("samples");
    const json::Value* tv = r.optional("tolerance");
    const json::Value* av = r.optional("arc_length");
    if (sv && tv) throw Error("give either \"samples\" or \"tolerance\", not both", {}, tv->line());
    if (sv) job.samples = size_t(sv->as_int(2, int64_t(kMaxSamples)));
    if (tv) {
      job.tolerance = tv->as_number();
      if (!(job.tolerance > 0) || !std::isfinite(job.tolerance))
        throw Error("tolerance must be a positive number", {}, tv->line());
    }
    if (av) {
      job.arc_length = av->as_bool();
      if (job.arc_length && tv)
        throw Error("\"arc_length\" spaces \"samples\"; it does not combine with \"tolerance\"", {}, av->line());
    }
  } else {
    not_for("samples", "hermite, bezier and bspline");
    not_for("tolerance", "hermite, bezier and bspline");
    not_for("arc_length", "hermite, bezier and bspline");
    need(2);
    job.closed = r.boolean("closed", false);
    if (job.closed) need(3);
    const json::Value* iv = r.optional("iterations");
    job.iterations = iv ? int(iv->as_int(0, 20)) : 4;
    // Chaikin doubles the points per step, 4-point nearly so: bound the output.
    if ((double(n) + 1) * std::ldexp(1.0, job.iterations) > double(kMaxSubdivisionPoints))
      throw Error(fmt::format("{} points refined {} times exceed {} points", n, job.iterations,
                              kMaxSubdivisionPoints), {}, iv ? iv->line() : pts_v.line());
  }
  if (const json::Value* pv = r.optional("plot")) {
    json::ObjectReader p(*pv, "plot");
    CurvePlotOptions& o = job.plot;
    o.width = int(p.integer("width", o.width, 8, 8192));
    o.height = int(p.integer("height", o.height, 8, 8192));
    o.margin = int(p.integer("margin", o.margin, 0, 4096));
    o.point_radius = int(p.integer("point_radius", o.point_radius, 0, 256));
    o.background = read_color(p, "background", o.background);
    o.curve_color = read_color(p, "curve_color", o.curve_color);
    o.polygon_color = read_color(p, "polygon_color", o.polygon_color);
    o.point_color = read_color(p, "point_color", o.point_color);
    p.finish();
  }
  r.finish();
  return job;
}

CurveJob read_curve_file(const std::string& path) {
  const json::Value root = json::parse_file(path);
  try {
    return parse_curve_job(root);
  } catch (Error& e) {
    e.with_file(path);
    throw;
  }
}

PiecewiseBezier curve_as_bezier(const CurveJob& job) {
  switch (job.type) {
    case CurveType::Hermite: return hermite_to_bezier(job.points, job.tangents);
    case CurveType::Bezier: return PiecewiseBezier{job.degree, job.points};
    case CurveType::BSpline: return bspline_to_bezier(BSpline{job.degree, job.points, job.knots});
    default: fail("type \"{}\" is a subdivision scheme, not a polynomial curve", curve_type_name(job.type));
  }
}

CurveResult run_curve_job(const CurveJob& job) {
  CurveResult out;
  if (job.type == CurveType::Chaikin || job.type == CurveType::FourPoint) {
    const SubdivisionOptions opt{.iterations = job.iterations, .closed = job.closed};
    out.points = job.type == CurveType::Chaikin ? chaikin(job.points, opt) : four_point(job.points, opt);
    out.closed = job.closed;
    const size_t m = out.points.size();
    for (size_t i = 0; i + 1 < m; ++i) out.length += glm::length(out.points[i + 1] - out.points[i]);
    if (job.closed && m > 1) out.length += glm::length(out.points[0] - out.points[m - 1]);
    out.segments = job.closed ? m : m - 1;
    return out;
  }
  const PiecewiseBezier c = curve_as_bezier(job);
  out.parameters = job.tolerance > 0 ? flatten(c, {.tolerance = job.tolerance})
                                     : sample_parameters(c, job.samples, job.arc_length);
  out.points.reserve(out.parameters.size());
  for (double t : out.parameters) out.points.push_back(evaluate(c, t));
  out.length = ArcLengthTable(c).length();
  out.segments = c.segments();
  return out;
}

json::Value curve_result_json(const CurveJob& job, const CurveResult& result) {
  json::Value o = json::Value::object();
  o.set("type", curve_type_name(job.type));
  json::Value::Array pts;
  pts.reserve(result.points.size());
  for (const Point& p : result.points) pts.push_back(point_json(p, job.dimension));
  o.set("points", json::Value(std::move(pts)));
  if (!result.parameters.empty()) {
    json::Value::Array ts(result.parameters.begin(), result.parameters.end());
    o.set("parameters", json::Value(std::move(ts)));
  }
  o.set("length", result.length);
  o.set("segments", result.segments);
  o.set("control_points", job.points.size());
  return o;
}

mesh::IndexedMesh sweep_from_json(const json::Value& object) {
  json::ObjectReader r(object, "sweep");
  const json::Value& sec_v = r.required("section");
  std::vector<glm::dvec2> section;
  {
    int dim = 2;
    for (const Point& p : read_points(sec_v, dim, "section points")) section.push_back({p.x, p.y});
  }
  const json::Value& spine_v = r.required("spine");
  json::ObjectReader sp(spine_v, "spine");
  const char* kinds[] = {"bspline", "bezier", "hermite", "polyline"};
  int kind = -1;
  const json::Value* pts_v = nullptr;
  for (int k = 0; k < 4; ++k)
    if (const json::Value* v = sp.optional(kinds[k])) {
      if (kind >= 0) throw Error("a spine has exactly one of bspline, bezier, hermite, polyline", {}, v->line());
      kind = k;
      pts_v = v;
    }
  if (kind < 0) throw Error("a spine needs one of bspline, bezier, hermite, polyline", {}, spine_v.line());
  int dim = 3;
  const std::vector<Point> pts = read_points(*pts_v, dim, "spine points");
  // The spine as a curve file job, so that it is validated exactly like `cgpipe curve`'s.
  json::Value job_v = json::Value::object();
  job_v.set_line(spine_v.line());
  const char* type = kind == 0 ? "bspline" : kind == 1 ? "bezier" : "hermite";
  job_v.set("type", type);
  job_v.set("points", *pts_v);
  for (const char* key : {"degree", "knots", "tangents"})
    if (const json::Value* v = sp.optional(key)) job_v.set(key, *v);
  sp.finish();
  const json::Value* samples_v = r.optional("samples");
  const size_t samples = samples_v ? size_t(samples_v->as_int(2, 100000)) : 64;
  const bool arc = r.boolean("arc_length", true);
  SweepOptions opt;
  opt.closed_section = r.boolean("closed", true);
  opt.caps = r.boolean("caps", true);
  if (const json::Value* v = r.optional("scale")) {
    double sc[2];
    json::read_finite(*v, sc, 2, "scale [begin, end]");
    opt.scale_begin = sc[0];
    opt.scale_end = sc[1];
  }
  if (const json::Value* v = r.optional("twist")) {
    opt.twist_degrees = v->as_number();
    if (!std::isfinite(opt.twist_degrees)) throw Error("twist must be finite", {}, v->line());
  }
  if (const json::Value* v = r.optional("up")) {
    double u[3];
    json::read_finite(*v, u, 3, "up [x, y, z]");
    opt.initial_normal = Point(u[0], u[1], u[2]);
  }
  r.finish();
  // Refuse before sampling the spine (10^5 arc-length samples take a while) or allocating.
  const size_t rings = kind == 3 ? pts.size() : samples;
  if (double(rings) * double(section.size()) > double(kMaxSweepVertices))
    throw Error(fmt::format("a sweep of {} spine samples by {} section points makes {} vertices; the limit "
                            "is {} (lower 'samples' or the section's points)",
                            rings, section.size(), double(rings) * double(section.size()), kMaxSweepVertices),
                {}, samples_v && kind != 3 ? samples_v->line() : object.line());
  SpineSamples spine;
  try {
    if (kind == 3) {
      spine = polyline_spine(pts);
    } else {
      const CurveJob job = parse_curve_job(job_v);
      spine = sample_spine(curve_as_bezier(job), samples, arc);
    }
    return sweep(section, spine, opt);
  } catch (Error& e) {
    e.with_line(object.line());
    throw;
  }
}

}  // namespace cgpipe::geometry
