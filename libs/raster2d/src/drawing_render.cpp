// Rendering of a parsed drawing: each shape is transformed to world coordinates, clipped,
// mapped to pixels (window-to-viewport), scan converted and painted in order.
#include <algorithm>
#include <cmath>

#include "cgpipe/clip/line_clip.hpp"
#include "cgpipe/clip/sutherland_hodgman.hpp"
#include "cgpipe/clip/weiler_atherton.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/raster2d/drawing.hpp"
#include "cgpipe/raster2d/flood_fill.hpp"
#include "cgpipe/raster2d/line.hpp"
#include "cgpipe/raster2d/midpoint.hpp"

namespace cgpipe::raster2d {
namespace {

constexpr double kExact = double(kMaxCoord);

bool finite(Vec2d p) { return std::isfinite(p.x) && std::isfinite(p.y); }

int64_t round_half_up(double v) { return int64_t(std::floor(v + 0.5)); }

// The pixel-center bounds of the clip rect seen from sample offset o: pixels whose point
// (x, y) + o lies in the closed rect, intersected with the image.
Bounds scissor(const Drawing& d, const Mat3d& pixel_from_world, Vec2d o) {
  Bounds b = Bounds::image(d.width, d.height);
  if (!d.clip_rect) return b;
  const clip::Rect& r = *d.clip_rect;
  Vec2d a = xform2d::apply(pixel_from_world, {r.xmin, r.ymin});
  Vec2d c = xform2d::apply(pixel_from_world, {r.xmax, r.ymax});
  double x0 = std::min(a.x, c.x) - o.x, x1 = std::max(a.x, c.x) - o.x;
  double y0 = std::min(a.y, c.y) - o.y, y1 = std::max(a.y, c.y) - o.y;
  auto clampd = [](double v, int64_t lo, int64_t hi) {
    return int64_t(std::clamp(v, double(lo) - 1, double(hi) + 1));
  };
  b.xmin = std::max(b.xmin, clampd(std::ceil(x0), b.xmin, b.xmax));
  b.xmax = std::min(b.xmax, clampd(std::floor(x1), b.xmin, b.xmax));
  b.ymin = std::max(b.ymin, clampd(std::ceil(y0), b.ymin, b.ymax));
  b.ymax = std::min(b.ymax, clampd(std::floor(y1), b.ymin, b.ymax));
  return b;
}

class Renderer {
 public:
  explicit Renderer(const Drawing& d)
      : d_(d),
        img_(d.width, d.height, 3),
        pixel_from_world_(xform2d::window_to_viewport(d.window_min, d.window_max, {0, 0},
                                                      {double(d.width), double(d.height)})) {
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x) std::copy(d.background.begin(), d.background.end(), img_.pixel(x, y));
    area_aa_ = d.antialias == AaMethod::Box || d.antialias == AaMethod::Weighted;
    if (area_aa_)
      acc_.emplace(d.width, d.height, d.subsamples,
                   d.antialias == AaMethod::Box ? AaFilter::Box : d.filter);
    full_ = scissor(d, pixel_from_world_, {0, 0});
  }

  ImageF run() {
    for (const Shape& s : d_.shapes) {
      try {
        draw(s);
      } catch (Error& e) {
        e.with_line(s.line);
        throw;
      }
    }
    return std::move(img_);
  }

 private:
  void paint(int x, int y, const Color& c) { std::copy(c.begin(), c.end(), img_.pixel(x, y)); }
  void blend(int x, int y, const Color& c, float k) {
    float* p = img_.pixel(x, y);
    for (int i = 0; i < 3; ++i) p[i] = p[i] * (1 - k) + c[size_t(i)] * k;
  }

  Vec2d to_pixel(const Shape& s, Vec2d p) const {
    Vec2d q = xform2d::apply(pixel_from_world_ * s.world_from_shape, p);
    if (!finite(q)) fail("shape coordinates are not finite after the transforms");
    return q;
  }

  void draw(const Shape& s) {
    switch (s.kind) {
      case Shape::Kind::Line: return draw_line(s);
      case Shape::Kind::Circle:
      case Shape::Kind::Ellipse: return draw_conic(s);
      case Shape::Kind::Polygon: return draw_polygon(s);
      case Shape::Kind::FloodFill: return draw_flood(s);
    }
  }

  // ---- lines ---------------------------------------------------------------------------
  void draw_line(const Shape& s) {
    Vec2d w0 = xform2d::apply(s.world_from_shape, s.points[0]);
    Vec2d w1 = xform2d::apply(s.world_from_shape, s.points[1]);
    if (!finite(w0) || !finite(w1)) fail("shape coordinates are not finite after the transforms");
    if (d_.clip_rect) {
      clip::Segment seg{w0, w1};
      auto c = d_.line_clip == LineClipAlgorithm::CohenSutherland
                   ? clip::cohen_sutherland(seg, *d_.clip_rect)
                   : clip::liang_barsky(seg, *d_.clip_rect);
      if (!c) return;
      w0 = c->p0;
      w1 = c->p1;
    }
    Vec2d p0 = xform2d::apply(pixel_from_world_, w0), p1 = xform2d::apply(pixel_from_world_, w1);
    if (!finite(p0) || !finite(p1)) fail("shape coordinates are not finite after the transforms");
    if (area_aa_) return aa_line(s, p0, p1);
    LineAlgorithm alg = d_.antialias == AaMethod::Wu ? LineAlgorithm::Wu : s.line_algorithm;
    const Bounds img = Bounds::image(d_.width, d_.height);
    if (alg == LineAlgorithm::Wu) {
      // Wu is floating point: clip to the image widened by 2 pixels (endpoint pixels of the
      // clipped part then fall outside the image).
      auto c = clip::liang_barsky({p0, p1}, {-2.0, -2.0, d_.width + 1.0, d_.height + 1.0});
      if (!c) return;
      wu_line(c->p0.x, c->p0.y, c->p1.x, c->p1.y, img,
              [&](int x, int y, float k) { blend(x, y, s.color, k); });
      return;
    }
    if (std::max({std::fabs(p0.x), std::fabs(p0.y), std::fabs(p1.x), std::fabs(p1.y)}) > kExact - 1) {
      auto c = clip::liang_barsky({p0, p1}, {-kExact + 1, -kExact + 1, kExact - 1, kExact - 1});
      if (!c) return;
      p0 = c->p0;
      p1 = c->p1;
    }
    IPoint a{round_half_up(p0.x), round_half_up(p0.y)}, b{round_half_up(p1.x), round_half_up(p1.y)};
    auto plot = [&](int x, int y) { paint(x, y, s.color); };
    if (alg == LineAlgorithm::Dda) dda_line(a, b, img, plot);
    else bresenham_line(a, b, img, plot);
  }

  // Area sampling of a line: the rectangle of width 1 around the segment, extended by 1/2.
  void aa_line(const Shape& s, Vec2d p0, Vec2d p1) {
    // Far-away parts cannot be seen: clip to the image widened by 2 pixels first.
    auto c = clip::liang_barsky({p0, p1}, {-2.0, -2.0, d_.width + 1.0, d_.height + 1.0});
    if (!c) return;
    p0 = c->p0;
    p1 = c->p1;
    Vec2d dir = p1 - p0;
    double len = std::sqrt(dir.x * dir.x + dir.y * dir.y);
    dir = len > 0 ? dir / len : Vec2d(1, 0);
    Vec2d n(-dir.y, dir.x);
    Vec2d a = p0 - 0.5 * dir, b = p1 + 0.5 * dir;
    std::vector<std::vector<Vec2d>> rings{{a - 0.5 * n, b - 0.5 * n, b + 0.5 * n, a + 0.5 * n}};
    aa_fill(rings, FillRule::NonZero);
    acc_->resolve([&](int x, int y, float k) { blend(x, y, s.color, k); });
  }

  // ---- circles and ellipses --------------------------------------------------------------
  void draw_conic(const Shape& s) {
    const Mat3d m = pixel_from_world_ * s.world_from_shape;
    Vec2d c = to_pixel(s, s.points[0]);
    Vec2d ax = xform2d::apply_vector(m, {s.radii.x, 0}), ay = xform2d::apply_vector(m, {0, s.radii.y});
    double ra = std::sqrt(ax.x * ax.x + ax.y * ax.y), rb = std::sqrt(ay.x * ay.x + ay.y * ay.y);
    if (!std::isfinite(ra) || !std::isfinite(rb)) fail("radius is not finite after the transforms");
    if (area_aa_) return aa_conic(s, c, ra, rb);
    if (std::fabs(c.x) > kExact || std::fabs(c.y) > kExact || ra > kExact || rb > kExact)
      fail("circle center or radius beyond ±2^52 pixels");
    IPoint ci{round_half_up(c.x), round_half_up(c.y)};
    int64_t a = round_half_up(ra), b = round_half_up(rb);
    auto plot = [&](int x, int y) { paint(x, y, s.color); };
    if (a == b) {
      midpoint_circle(ci, a, full_, plot);
    } else {
      if (a > kMaxEllipseRadius || b > kMaxEllipseRadius)
        fail("ellipse radii beyond {} pixels", kMaxEllipseRadius);
      midpoint_ellipse(ci, a, b, full_, plot);
    }
  }

  // The ring between the ellipses of radii (a ± 1/2, b ± 1/2), sampled per subsample.
  void aa_conic(const Shape& s, Vec2d c, double ra, double rb) {
    const double ao = ra + 0.5, bo = rb + 0.5, ai = ra - 0.5, bi = rb - 0.5;
    for (int k = 0; k < acc_->subsamples(); ++k) {
      Vec2d o = acc_->offsets()[size_t(k)];
      Bounds b = scissor(d_, pixel_from_world_, o);
      if (b.empty()) continue;
      // Sample rows whose offset y + o.y lies within bo of the center.
      double ylo = std::max(double(b.ymin), std::ceil(c.y - bo - o.y));
      double yhi = std::min(double(b.ymax), std::floor(c.y + bo - o.y));
      for (double yy = ylo; yy <= yhi; ++yy) {
        const int y = int(yy);
        const double dy = y + o.y - c.y;
        const double qo = 1 - (dy * dy) / (bo * bo);
        if (qo < 0) continue;
        const double xo = ao * std::sqrt(qo);
        double xi = -1;
        if (ai > 0 && bi > 0 && std::fabs(dy) < bi) xi = ai * std::sqrt(1 - (dy * dy) / (bi * bi));
        auto span = [&](double lo, double hi) {  // sample x + o.x in [lo, hi]
          double xa = std::max(double(b.xmin), std::ceil(lo - o.x));
          double xb = std::min(double(b.xmax), std::floor(hi - o.x));
          if (xa <= xb) acc_->add_span(k, y, int(xa), int(xb) + 1);
        };
        if (xi < 0) {
          span(c.x - xo, c.x + xo);
        } else {
          span(c.x - xo, c.x - xi);
          span(c.x + xi, c.x + xo);
        }
      }
    }
    acc_->resolve([&](int x, int y, float k) { blend(x, y, s.color, k); });
  }

  // ---- polygons ----------------------------------------------------------------------------
  void aa_fill(const std::vector<std::vector<Vec2d>>& rings, FillRule rule,
               FunctionRef<void(int k, const FillSpan&)>* on_span = nullptr) {
    std::vector<std::vector<Vec2d>> moved = rings;
    for (int k = 0; k < acc_->subsamples(); ++k) {
      Vec2d o = acc_->offsets()[size_t(k)];
      for (size_t r = 0; r < rings.size(); ++r)
        for (size_t i = 0; i < rings[r].size(); ++i) moved[r][i] = rings[r][i] - o;
      Bounds b = scissor(d_, pixel_from_world_, o);
      scanline_fill(moved, rule, b, [&](const FillSpan& sp) {
        acc_->add_span(k, sp.y, sp.x_begin, sp.x_end);
        if (on_span) (*on_span)(k, sp);
      });
    }
  }

  void draw_polygon(const Shape& s) {
    const bool colored = !s.vertex_colors.empty();
    std::vector<std::vector<Vec2d>> rings;
    std::vector<Vec2d> ring;
    for (Vec2d p : s.points) {
      Vec2d w = xform2d::apply(s.world_from_shape, p);
      if (!finite(w)) fail("shape coordinates are not finite after the transforms");
      ring.push_back(w);
    }
    Bounds bounds = Bounds::image(d_.width, d_.height);
    if (d_.clip_rect && !colored) {
      const clip::Rect& r = *d_.clip_rect;
      clip::Ring rect{{r.xmin, r.ymin}, {r.xmax, r.ymin}, {r.xmax, r.ymax}, {r.xmin, r.ymax}};
      clip::MultiPolygon subject{clip::Polygon{{ring}}};
      clip::MultiPolygon result =
          d_.polygon_clip == PolygonClipAlgorithm::SutherlandHodgman
              ? clip::sutherland_hodgman(subject, rect, clip::BoolOp::Intersection)
              : clip::weiler_atherton(subject, {clip::Polygon{{rect}}}, clip::BoolOp::Intersection);
      for (auto& poly : result)
        for (auto& rg : poly.rings) rings.push_back(rg);
    } else {
      rings.push_back(ring);
      if (d_.clip_rect) bounds = full_;  // vertex colors: clip per pixel center
    }
    for (auto& rg : rings)
      for (auto& p : rg) {
        p = xform2d::apply(pixel_from_world_, p);
        if (!finite(p)) fail("shape coordinates are not finite after the transforms");
      }
    if (rings.empty()) return;
    // Vertex colors: barycentric for triangles; otherwise along edges, then along spans.
    const bool triangle = colored && s.points.size() == 3;
    Vec2d t0, t1, t2;
    double area2 = 0;
    if (triangle) {
      t0 = rings[0][0], t1 = rings[0][1], t2 = rings[0][2];
      area2 = (t1.x - t0.x) * (t2.y - t0.y) - (t2.x - t0.x) * (t1.y - t0.y);
    }
    auto barycentric = [&](int x, int y) {
      Vec2d p(x, y);
      double l1 = ((p.x - t0.x) * (t2.y - t0.y) - (t2.x - t0.x) * (p.y - t0.y)) / area2;
      double l2 = ((t1.x - t0.x) * (p.y - t0.y) - (p.x - t0.x) * (t1.y - t0.y)) / area2;
      double l0 = 1 - l1 - l2;
      Color c;
      for (size_t i = 0; i < 3; ++i)
        c[i] = float(l0 * s.vertex_colors[0][i] + l1 * s.vertex_colors[1][i] + l2 * s.vertex_colors[2][i]);
      return c;
    };
    auto edge_color = [&](const EdgeCrossing& e) {
      Color c;
      for (size_t i = 0; i < 3; ++i)
        c[i] = float((1 - e.t) * s.vertex_colors[e.v0][i] + e.t * s.vertex_colors[e.v1][i]);
      return c;
    };
    auto span_color = [&](const FillSpan& sp, int x) {
      Color cl = edge_color(sp.left), cr = edge_color(sp.right), c;
      double w = sp.right.x - sp.left.x;
      double t = w > 0 ? std::clamp((x - sp.left.x) / w, 0.0, 1.0) : 0.0;
      for (size_t i = 0; i < 3; ++i) c[i] = float((1 - t) * cl[i] + t * cr[i]);
      return c;
    };
    if (!area_aa_) {
      scanline_fill(rings, s.rule, bounds, [&](const FillSpan& sp) {
        for (int x = sp.x_begin; x < sp.x_end; ++x) {
          if (!colored) paint(x, sp.y, s.color);
          else if (triangle && area2 != 0) paint(x, sp.y, barycentric(x, sp.y));
          else paint(x, sp.y, span_color(sp, x));
        }
      });
      return;
    }
    if (colored && !triangle) {
      // Each pixel takes the span color of the last subsample pass that covered it.
      colors_.resize(size_t(d_.width) * size_t(d_.height));
      auto record = [&](int, const FillSpan& sp) {
        for (int x = sp.x_begin; x < sp.x_end; ++x)
          colors_[size_t(sp.y) * size_t(d_.width) + size_t(x)] = span_color(sp, x);
      };
      FunctionRef<void(int, const FillSpan&)> fr(record);
      aa_fill(rings, s.rule, &fr);
    } else {
      aa_fill(rings, s.rule);
    }
    acc_->resolve([&](int x, int y, float k) {
      if (!colored) blend(x, y, s.color, k);
      else if (triangle && area2 != 0) blend(x, y, barycentric(x, y), k);
      else if (triangle) blend(x, y, s.vertex_colors[0], k);
      else blend(x, y, colors_[size_t(y) * size_t(d_.width) + size_t(x)], k);
    });
  }

  // ---- flood fill ----------------------------------------------------------------------------
  void draw_flood(const Shape& s) {
    Vec2d p = to_pixel(s, s.points[0]);
    if (std::fabs(p.x) > kExact || std::fabs(p.y) > kExact) return;  // far outside: nothing
    if (full_.empty()) return;
    FloodFillOptions opt;
    opt.connectivity = s.connectivity;
    opt.bounds = full_;
    flood_fill(img_, round_half_up(p.x), round_half_up(p.y), s.color, opt);
  }

  const Drawing& d_;
  ImageF img_;
  Mat3d pixel_from_world_;
  bool area_aa_ = false;
  std::optional<CoverageAccumulator> acc_;
  std::vector<Color> colors_;
  Bounds full_;
};

}  // namespace

ImageF render_drawing(const Drawing& drawing) { return Renderer(drawing).run(); }

}  // namespace cgpipe::raster2d
