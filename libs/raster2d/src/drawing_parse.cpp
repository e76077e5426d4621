// Parsing of drawing files (SPEC.md section 4) with strict objects: every unknown key is an
// error naming the key and its line.
#include <cmath>
#include <initializer_list>
#include <string_view>

#include "cgpipe/core/error.hpp"
#include "cgpipe/image/image.hpp"
#include "cgpipe/raster2d/drawing.hpp"

namespace cgpipe::raster2d {
namespace {

Vec2d read_point(const json::Value& v, std::string_view what) {
  double p[2];
  json::read_finite(v, p, 2, what);
  return {p[0], p[1]};
}

Color read_color(const json::Value& v, std::string_view what) {
  double c[3];
  json::read_finite(v, c, 3, what);
  return {float(c[0]), float(c[1]), float(c[2])};
}

Mat3d read_transform(const json::Value& list) {
  Mat3d m(1.0);
  for (const json::Value& op : list.as_array()) {
    json::ObjectReader r(op, "transform step");
    Mat3d t(1.0);
    int kinds = 0;
    if (const json::Value* v = r.optional("rotate")) {
      double deg = v->as_number();
      if (!std::isfinite(deg)) throw Error("rotate must be finite", {}, v->line());
      t = xform2d::rotate(deg);
      ++kinds;
    }
    if (const json::Value* v = r.optional("translate")) {
      t = xform2d::translate(read_point(*v, "translate"));
      ++kinds;
    }
    if (const json::Value* v = r.optional("scale")) {
      t = xform2d::scale(read_point(*v, "scale"));
      ++kinds;
    }
    r.finish();
    if (kinds != 1)
      throw Error("a transform step needs exactly one of 'rotate', 'translate', 'scale'", {},
                  op.line());
    m = m * t;  // applied last-listed first: p' = T1·T2·…·Tn·p
  }
  return m;
}

void read_shapes(const json::Value& list, const Mat3d& parent, std::vector<Shape>& out);

void read_shape(const json::Value& v, const Mat3d& parent, std::vector<Shape>& out) {
  json::ObjectReader r(v, "shape");
  static constexpr std::string_view kKinds[] = {"line", "circle", "ellipse", "polygon",
                                                "flood_fill", "transform"};
  int kinds = 0;
  for (auto k : kKinds) kinds += r.has(k) ? 1 : 0;
  if (kinds != 1)
    throw Error("a shape needs exactly one of 'line', 'circle', 'ellipse', 'polygon', "
                "'flood_fill', 'transform'", {}, v.line());
  if (const json::Value* t = r.optional("transform")) {
    Mat3d m = parent * read_transform(*t);
    const json::Value& shapes = r.required("shapes");
    r.finish();
    read_shapes(shapes, m, out);
    return;
  }
  Shape s;
  s.world_from_shape = parent;
  s.line = v.line();
  if (const json::Value* c = r.optional("color")) s.color = read_color(*c, "color");
  if (const json::Value* l = r.optional("line")) {
    s.kind = Shape::Kind::Line;
    const auto& pts = l->as_array();
    if (pts.size() != 2)
      throw Error(fmt::format("a line needs 2 points, found {}", pts.size()), {}, l->line());
    s.points = {read_point(pts[0], "line point"), read_point(pts[1], "line point")};
    std::string a = r.choice("algorithm", "bresenham", {"dda", "bresenham", "wu"});
    s.line_algorithm = a == "dda" ? LineAlgorithm::Dda
                       : a == "wu" ? LineAlgorithm::Wu
                                   : LineAlgorithm::Bresenham;
  } else if (const json::Value* c = r.optional("circle")) {
    s.kind = Shape::Kind::Circle;
    json::ObjectReader cr(*c, "circle");
    s.points = {read_point(cr.required("center"), "center")};
    double rad = cr.required("radius").as_number();
    if (!(rad >= 0) || !std::isfinite(rad))
      throw Error("radius must be a finite number >= 0", {}, cr.required("radius").line());
    s.radii = {rad, rad};
    cr.finish();
    r.choice("algorithm", "midpoint", {"midpoint"});
  } else if (const json::Value* e = r.optional("ellipse")) {
    s.kind = Shape::Kind::Ellipse;
    json::ObjectReader er(*e, "ellipse");
    s.points = {read_point(er.required("center"), "center")};
    s.radii = read_point(er.required("radii"), "radii");
    if (s.radii.x < 0 || s.radii.y < 0)
      throw Error("radii must be >= 0", {}, er.required("radii").line());
    er.finish();
    r.choice("algorithm", "midpoint", {"midpoint"});
  } else if (const json::Value* p = r.optional("polygon")) {
    s.kind = Shape::Kind::Polygon;
    const auto& pts = p->as_array();
    if (pts.size() < 3)
      throw Error(fmt::format("a polygon needs at least 3 points, found {}", pts.size()), {},
                  p->line());
    for (const auto& q : pts) s.points.push_back(read_point(q, "polygon point"));
    r.choice("fill", "scanline", {"scanline"});
    s.rule = r.choice("rule", "even-odd", {"even-odd", "nonzero"}) == "nonzero" ? FillRule::NonZero
                                                                                : FillRule::EvenOdd;
    if (const json::Value* vc = r.optional("vertex_colors")) {
      const auto& cs = vc->as_array();
      if (cs.size() != pts.size())
        throw Error(fmt::format("vertex_colors needs one color per vertex ({}), found {}",
                                pts.size(), cs.size()), {}, vc->line());
      for (const auto& c2 : cs) s.vertex_colors.push_back(read_color(c2, "vertex color"));
    }
  } else if (const json::Value* f = r.optional("flood_fill")) {
    s.kind = Shape::Kind::FloodFill;
    json::ObjectReader fr(*f, "flood_fill");
    s.points = {read_point(fr.required("seed"), "seed")};
    if (const json::Value* fc = fr.optional("color")) {
      if (r.has("color"))
        throw Error("flood_fill has a color both inside and outside; give it once", {}, fc->line());
      s.color = read_color(*fc, "color");
    }
    s.connectivity = int(fr.integer("connectivity", 4, 4, 8));
    if (s.connectivity != 4 && s.connectivity != 8)
      throw Error("connectivity must be 4 or 8", {}, fr.required("connectivity").line());
    fr.finish();
  }
  r.finish();
  out.push_back(std::move(s));
}

void read_shapes(const json::Value& list, const Mat3d& parent, std::vector<Shape>& out) {
  for (const json::Value& v : list.as_array()) read_shape(v, parent, out);
}

}  // namespace

Drawing parse_drawing(const json::Value& doc) {
  json::ObjectReader r(doc, "drawing");
  Drawing d;
  const int64_t big = int64_t(1) << 40;
  int64_t w = r.integer("width", 320, 1, big), h = r.integer("height", 240, 1, big);
  try {
    check_image_size(w, h, 3);
  } catch (Error& e) {
    e.with_line(doc.line());
    throw;
  }
  d.width = int(w);
  d.height = int(h);
  if (const json::Value* b = r.optional("background")) d.background = read_color(*b, "background");
  d.window_min = {0, 0};
  d.window_max = {double(w), double(h)};
  if (const json::Value* win = r.optional("window")) {
    json::ObjectReader wr(*win, "window");
    d.window_min = read_point(wr.required("min"), "window min");
    d.window_max = read_point(wr.required("max"), "window max");
    wr.finish();
    if (d.window_min.x == d.window_max.x || d.window_min.y == d.window_max.y)
      throw Error("window min and max must differ in x and in y", {}, win->line());
  }
  if (const json::Value* c = r.optional("clip")) {
    json::ObjectReader cr(*c, "clip");
    double rect[4];
    const json::Value& rv = cr.required("rect");
    json::read_finite(rv, rect, 4, "clip rect");
    if (rect[0] > rect[2] || rect[1] > rect[3])
      throw Error("clip rect must be [xmin, ymin, xmax, ymax] with min <= max", {}, rv.line());
    d.clip_rect = clip::Rect{rect[0], rect[1], rect[2], rect[3]};
    d.line_clip = cr.choice("lines", "liang-barsky", {"cohen-sutherland", "liang-barsky"}) ==
                          "cohen-sutherland"
                      ? LineClipAlgorithm::CohenSutherland
                      : LineClipAlgorithm::LiangBarsky;
    d.polygon_clip = cr.choice("polygons", "sutherland-hodgman",
                               {"sutherland-hodgman", "weiler-atherton"}) == "weiler-atherton"
                         ? PolygonClipAlgorithm::WeilerAtherton
                         : PolygonClipAlgorithm::SutherlandHodgman;
    cr.finish();
  }
  if (const json::Value* a = r.optional("antialias")) {
    json::ObjectReader ar(*a, "antialias");
    std::string m = ar.choice("method", "none", {"none", "box", "weighted", "wu"});
    d.antialias = m == "box"        ? AaMethod::Box
                  : m == "weighted" ? AaMethod::Weighted
                  : m == "wu"       ? AaMethod::Wu
                                    : AaMethod::None;
    d.subsamples = int(ar.integer("subsamples", 16, 1, 256));
    if (!valid_subsample_count(d.subsamples))
      throw Error(fmt::format("subsamples must be a square count (1, 4, 9, 16, ... 256), found {}",
                              d.subsamples), {}, ar.required("subsamples").line());
    if (ar.has("filter") && d.antialias != AaMethod::Weighted)
      throw Error("'filter' is only for the weighted method", {}, ar.required("filter").line());
    d.filter = ar.choice("filter", "tent", {"tent", "gaussian"}) == "gaussian" ? AaFilter::Gaussian
                                                                              : AaFilter::Tent;
    ar.finish();
    if ((d.antialias == AaMethod::Box || d.antialias == AaMethod::Weighted) &&
        int64_t(d.width) * d.height > int64_t(1) << 26)
      throw Error("antialias box/weighted is limited to 2^26 pixels", {}, a->line());
  }
  if (const json::Value* s = r.optional("shapes")) read_shapes(*s, Mat3d(1.0), d.shapes);
  r.finish();
  return d;
}

Drawing read_drawing(const std::string& path) {
  try {
    return parse_drawing(json::parse_file(path));
  } catch (Error& e) {
    e.with_file(path);
    throw;
  }
}

}  // namespace cgpipe::raster2d
