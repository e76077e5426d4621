// Reading, running and writing clip files (SPEC.md section 5).
#include "cgpipe/clip/clip_file.hpp"

#include <cmath>

#include "cgpipe/clip/sutherland_hodgman.hpp"
#include "cgpipe/clip/weiler_atherton.hpp"
#include "cgpipe/core/error.hpp"

namespace cgpipe::clip {
namespace {

Vec2d read_point(const json::Value& v, const char* what) {
  double xy[2];
  json::read_finite(v, xy, 2, what);
  return {xy[0], xy[1]};
}

// A ring: at least three distinct points; a repeated closing point is dropped.
Ring read_ring(const json::Value& v) {
  const auto& pts = v.as_array();
  Ring r;
  r.reserve(pts.size());
  for (const auto& p : pts) r.push_back(read_point(p, "a ring point [x, y]"));
  if (r.size() >= 2 && r.front() == r.back()) r.pop_back();
  size_t distinct = 0;
  for (size_t i = 0; i < r.size() && distinct < 3; ++i) {
    bool seen = false;
    for (size_t j = 0; j < i && !seen; ++j) seen = r[j] == r[i];
    distinct += !seen;
  }
  if (distinct < 3)
    throw Error(fmt::format("a ring needs at least 3 distinct points, found {}", distinct), {},
                v.line());
  return r;
}

Polygon read_polygon(const json::Value& v) {
  const auto& rings = v.as_array();
  if (rings.empty()) throw Error("a polygon needs at least its outer ring", {}, v.line());
  Polygon p;
  for (const auto& r : rings) {
    if (!r.is_array() || (!r.as_array().empty() && !r.as_array()[0].is_array()))
      throw Error("a polygon is a list of rings, each a list of [x, y] points", {}, r.line());
    p.rings.push_back(read_ring(r));
  }
  return p;
}

MultiPolygon read_polygons(const json::Value& v) {
  MultiPolygon m;
  for (const auto& p : v.as_array()) {
    if (!p.is_array() || p.as_array().empty() || !p.as_array()[0].is_array() ||
        p.as_array()[0].as_array().empty() || !p.as_array()[0].as_array()[0].is_array())
      throw Error(
          "POLYGONS is a list of polygons, each a list of rings, each a list of [x, y] points",
          {}, p.line());
    m.push_back(read_polygon(p));
  }
  return m;
}

json::Value point_json(Vec2d p) { return json::Value(json::Value::Array{p.x, p.y}); }

}  // namespace

ClipJob parse_clip_job(const json::Value& root) {
  json::ObjectReader r(root, "clip file");
  std::string algo =
      r.choice("algorithm", "", {"cohen-sutherland", "liang-barsky", "sutherland-hodgman",
                                 "weiler-atherton"});
  if (algo.empty()) r.required("algorithm");  // throws: names the missing key
  if (algo == "cohen-sutherland" || algo == "liang-barsky") {
    LineClipJob job;
    job.algorithm = algo == "cohen-sutherland" ? LineAlgorithm::CohenSutherland
                                               : LineAlgorithm::LiangBarsky;
    const json::Value& w = r.required("window");
    double b[4];
    json::read_finite(w, b, 4, "window [xmin, ymin, xmax, ymax]");
    if (!(b[0] <= b[2] && b[1] <= b[3]))
      throw Error("window must have xmin <= xmax and ymin <= ymax", {}, w.line());
    job.window = {b[0], b[1], b[2], b[3]};
    for (const auto& l : r.required("lines").as_array()) {
      const auto& ends = l.as_array();
      if (ends.size() != 2)
        throw Error(fmt::format("a line is [[x0, y0], [x1, y1]], found {} points", ends.size()),
                    {}, l.line());
      job.lines.push_back({read_point(ends[0], "a line end [x, y]"),
                           read_point(ends[1], "a line end [x, y]")});
    }
    r.finish();
    return job;
  }
  PolygonClipJob job;
  job.algorithm = algo == "sutherland-hodgman" ? PolygonAlgorithm::SutherlandHodgman
                                               : PolygonAlgorithm::WeilerAtherton;
  std::string op =
      r.choice("operation", "intersection", {"intersection", "union", "difference"});
  job.operation = op == "union"        ? BoolOp::Union
                  : op == "difference" ? BoolOp::Difference
                                       : BoolOp::Intersection;
  job.subject = read_polygons(r.required("subject"));
  const json::Value& clip = r.required("clip");
  job.clip = read_polygons(clip);
  job.clip_line = clip.line();
  if (job.algorithm == PolygonAlgorithm::SutherlandHodgman &&
      (job.clip.size() != 1 || job.clip[0].rings.size() != 1))
    throw Error("sutherland-hodgman takes exactly one convex clip polygon without holes", {},
                clip.line());
  r.finish();
  return job;
}

ClipJob read_clip_file(const std::string& path) {
  json::Value root = json::parse_file(path);
  try {
    return parse_clip_job(root);
  } catch (Error& e) {
    e.with_file(path);
    throw;
  }
}

json::Value polygons_to_json(const MultiPolygon& m) {
  json::Value::Array polys;
  polys.reserve(m.size());
  for (const Polygon& p : m) {
    json::Value::Array rings;
    for (const Ring& r : p.rings) {
      json::Value::Array pts;
      pts.reserve(r.size());
      for (Vec2d q : r) pts.push_back(point_json(q));
      rings.emplace_back(std::move(pts));
    }
    polys.emplace_back(std::move(rings));
  }
  return json::Value(std::move(polys));
}

json::Value run_clip_job(const ClipJob& job) {
  json::Value out = json::Value::object();
  if (const auto* lj = std::get_if<LineClipJob>(&job)) {
    json::Value::Array lines;
    lines.reserve(lj->lines.size());
    for (const Segment& s : lj->lines) {
      auto c = lj->algorithm == LineAlgorithm::CohenSutherland ? cohen_sutherland(s, lj->window)
                                                               : liang_barsky(s, lj->window);
      if (c) lines.emplace_back(json::Value::Array{point_json(c->p0), point_json(c->p1)});
      else lines.emplace_back(nullptr);
    }
    out.set("lines", json::Value(std::move(lines)));
    return out;
  }
  const auto& pj = std::get<PolygonClipJob>(job);
  MultiPolygon result;
  if (pj.algorithm == PolygonAlgorithm::SutherlandHodgman) {
    try {
      result = sutherland_hodgman(pj.subject, pj.clip.at(0).rings.at(0), pj.operation);
    } catch (Error& e) {
      e.with_line(pj.clip_line);  // the clip polygon is what S-H refuses
      throw;
    }
  } else {
    result = weiler_atherton(pj.subject, pj.clip, pj.operation);
  }
  out.set("result", polygons_to_json(result));
  return out;
}

}  // namespace cgpipe::clip
