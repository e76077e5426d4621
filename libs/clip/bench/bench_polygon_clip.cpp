// Polygon clipping of two random concave polygons (10,000 and 100,000 vertices each):
// Weiler-Atherton (ours) against Clipper 6 (libpolyclipping) and GEOS (geos_c) on the
// same inputs in the same run, one line per case with times, ratios and result areas.
// Two families: "smooth" star-shaped polygons whose radius varies smoothly with angle
// (few edges per vertical line), and "spiky" ones with independent random radii (many
// long, nearly parallel edges, which makes sweep-based peers quadratic).
// Times are the best of a few runs; peers are timed on the operation only (their input
// conversion is outside the clock), ours includes snapping the doubles.
#include <geos_c.h>
#include <polyclipping/clipper.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <string_view>
#include <unordered_set>

#include "cgpipe/clip/weiler_atherton.hpp"

namespace {

using cgpipe::Vec2d;
using namespace cgpipe::clip;

// Smooth noise of the angle t in [0, 2 pi): `knots` random values spaced evenly around the
// circle, joined by periodic Catmull-Rom cubics (C1, so the boundary stays smooth).
struct AngularNoise {
  std::vector<double> v;
  double at(double t) const {
    const int m = int(v.size());
    double s = t / (2 * std::numbers::pi) * m;
    int i = int(std::floor(s));
    double f = s - i;
    auto k = [&](int j) { return v[size_t(((i + j) % m + m) % m)]; };
    double p0 = k(-1), p1 = k(0), p2 = k(1), p3 = k(2);
    return p1 + 0.5 * f * (p2 - p0 + f * (2 * p0 - 5 * p1 + 4 * p2 - p3 + f * (3 * (p1 - p2) + p3 - p0)));
  }
};

using Noise = std::vector<std::pair<AngularNoise, double>>;  // (noise, amplitude)

// Noise of `knots` = first, 4 first, 16 first, ... up to `last` knots per turn, with
// amplitude amp0 at `first` knots times (knots / first)^-decay.
Noise multiscale_noise(std::mt19937_64& rng, int first, int last, double amp0, double decay) {
  std::uniform_real_distribution<double> u(-1, 1);
  Noise noise;
  for (int knots = first; knots <= last; knots *= 4) {
    AngularNoise an;
    for (int j = 0; j < knots; ++j) an.v.push_back(u(rng));
    noise.emplace_back(std::move(an), amp0 * std::pow(double(knots) / first, -decay));
  }
  return noise;
}

// A star-shaped ring of n vertices around c. Smooth: the radius is noise of several
// scales: a coarse outline (4 to 64 knots per turn) shared by both polygons plus their
// own finer noise (n/64 to n/4 knots, all of amplitude 0.01), so the two boundaries are smooth, concave and
// cross each other thousands of times ("smooth random concave"). Spiky: independent
// random radii in [0.5, 1] (long, nearly radial edges).
Ring star(std::mt19937_64& rng, int n, bool smooth, Vec2d c, const Noise& outline) {
  std::uniform_real_distribution<double> u(0, 1);
  Noise own = smooth ? multiscale_noise(rng, n / 64, n / 4, 0.01, 0) : Noise{};
  Ring r;
  r.reserve(size_t(n));
  for (int i = 0; i < n; ++i) {
    double t = 2 * std::numbers::pi * (i + 0.8 * u(rng)) / n;
    double rad;
    if (smooth) {
      rad = 1;
      for (const Noise* ns : {&outline, const_cast<const Noise*>(&own)})
        for (const auto& [an, amp] : *ns) rad += amp * an.at(t);
    } else {
      rad = 0.5 + 0.5 * u(rng);
    }
    r.push_back({c.x + rad * std::cos(t), c.y + rad * std::sin(t)});
  }
  return r;
}

double seconds_best(int runs, const std::function<void()>& f) {
  double best = INFINITY;
  for (int i = 0; i < runs; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

constexpr double kClipperScale = 0x1p29;  // |coordinates| < 2: inside Clipper's 30-bit fast range

ClipperLib::Path to_clipper(const Ring& r) {
  ClipperLib::Path p;
  for (const Vec2d& v : r)
    p.push_back({ClipperLib::cInt(std::llround(v.x * kClipperScale)),
                 ClipperLib::cInt(std::llround(v.y * kClipperScale))});
  return p;
}

GEOSGeometry* to_geos(GEOSContextHandle_t h, const Ring& r) {
  GEOSCoordSequence* cs = GEOSCoordSeq_create_r(h, unsigned(r.size() + 1), 2);
  for (size_t i = 0; i <= r.size(); ++i) GEOSCoordSeq_setXY_r(h, cs, unsigned(i), r[i % r.size()].x, r[i % r.size()].y);
  return GEOSGeom_createPolygon_r(h, GEOSGeom_createLinearRing_r(h, cs), nullptr, 0);
}

void run_case(const char* family, bool smooth, int n, int runs, GEOSContextHandle_t h) {
  std::mt19937_64 rng(1000 + n + (smooth ? 1 : 0));
  Noise outline = smooth ? multiscale_noise(rng, 4, 64, 0.12, 0.35) : Noise{};
  Ring a = star(rng, n, smooth, {0, 0}, outline);
  Ring b = star(rng, n, smooth, smooth ? Vec2d{0.001, 0.0005} : Vec2d{0.15, 0.1}, outline);
  MultiPolygon ma{{{a}}}, mb{{{b}}};

  MultiPolygon ours;
  double t_ours = seconds_best(runs, [&] { ours = weiler_atherton(ma, mb, BoolOp::Intersection); });

  ClipperLib::Path ca = to_clipper(a), cb = to_clipper(b);
  ClipperLib::Paths csol;
  double t_clipper = seconds_best(runs, [&] {
    ClipperLib::Clipper c;
    c.AddPath(ca, ClipperLib::ptSubject, true);
    c.AddPath(cb, ClipperLib::ptClip, true);
    csol.clear();
    c.Execute(ClipperLib::ctIntersection, csol, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  });
  double area_clipper = 0;
  for (const auto& p : csol) area_clipper += ClipperLib::Area(p);
  // Intersection points: vertices of Clipper's result that are no input vertex (Clipper
  // keeps input points exactly on its integer grid).
  std::unordered_set<uint64_t> input_points;
  auto key = [](const ClipperLib::IntPoint& q) { return uint64_t(q.X) * 0x9E3779B97F4A7C15ull ^ uint64_t(q.Y); };
  for (const auto* path : {&ca, &cb})
    for (const auto& q : *path) input_points.insert(key(q));
  size_t crossings = 0;
  for (const auto& p : csol)
    for (const auto& q : p) crossings += !input_points.count(key(q));
  area_clipper /= kClipperScale * kClipperScale;

  GEOSGeometry *ga = to_geos(h, a), *gb = to_geos(h, b);
  GEOSGeometry* gsol = nullptr;
  double t_geos = seconds_best(runs, [&] {
    if (gsol) GEOSGeom_destroy_r(h, gsol);
    gsol = GEOSIntersection_r(h, ga, gb);
  });
  double area_geos = NAN;
  if (gsol) GEOSArea_r(h, gsol, &area_geos);

  std::printf(
      "%-6s n=%-6d %zu crossings, intersection: weiler-atherton %8.1f ms (%zu polygons, area %.9f) | "
      "clipper %8.1f ms (%.2fx ours, area %.9f) | geos %8.1f ms (%.2fx ours, area %.9f)\n",
      family, n, crossings, t_ours * 1e3, ours.size(), area(ours), t_clipper * 1e3, t_clipper / t_ours,
      area_clipper, t_geos * 1e3, t_geos / t_ours, area_geos);
  std::fflush(stdout);
  if (gsol) GEOSGeom_destroy_r(h, gsol);
  GEOSGeom_destroy_r(h, ga);
  GEOSGeom_destroy_r(h, gb);
}

}  // namespace

// `--all` adds spiky polygons of 100,000 vertices (each of the three takes many minutes);
// `--smooth` runs the smooth cases only.
int main(int argc, char** argv) {
  bool all = argc > 1 && std::string_view(argv[1]) == "--all";
  bool smooth_only = argc > 1 && std::string_view(argv[1]) == "--smooth";
  GEOSContextHandle_t h = GEOS_init_r();
  run_case("smooth", true, 10000, 5, h);
  run_case("smooth", true, 100000, 3, h);
  if (!smooth_only) run_case("spiky", false, 10000, 1, h);
  if (all) run_case("spiky", false, 100000, 1, h);
  GEOS_finish_r(h);
  return 0;
}
