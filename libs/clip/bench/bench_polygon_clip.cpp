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

#include "cgpipe/clip/weiler_atherton.hpp"

namespace {

using cgpipe::Vec2d;
using namespace cgpipe::clip;

Ring star(std::mt19937_64& rng, int n, bool smooth, Vec2d c) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> amp, phase;
  for (int k = 1; k <= 24; ++k) amp.push_back(0.25 * u(rng) / k), phase.push_back(2 * std::numbers::pi * u(rng));
  Ring r;
  r.reserve(size_t(n));
  for (int i = 0; i < n; ++i) {
    double t = 2 * std::numbers::pi * (i + 0.8 * u(rng)) / n;
    double rad;
    if (smooth) {
      rad = 1;
      for (size_t k = 0; k < amp.size(); ++k) rad += amp[k] * std::sin(double(k + 1) * t + phase[k]);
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
  Ring a = star(rng, n, smooth, {0, 0}), b = star(rng, n, smooth, {0.15, 0.1});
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
      "%-6s n=%-6d intersection: weiler-atherton %8.1f ms (%zu polygons, area %.9f) | "
      "clipper %8.1f ms (%.2fx ours, area %.9f) | geos %8.1f ms (%.2fx ours, area %.9f)\n",
      family, n, t_ours * 1e3, ours.size(), area(ours), t_clipper * 1e3, t_clipper / t_ours,
      area_clipper, t_geos * 1e3, t_geos / t_ours, area_geos);
  std::fflush(stdout);
  if (gsol) GEOSGeom_destroy_r(h, gsol);
  GEOSGeom_destroy_r(h, ga);
  GEOSGeom_destroy_r(h, gb);
}

}  // namespace

// `--all` adds spiky polygons of 100,000 vertices (each of the three takes many minutes).
int main(int argc, char** argv) {
  bool all = argc > 1 && std::string_view(argv[1]) == "--all";
  GEOSContextHandle_t h = GEOS_init_r();
  run_case("smooth", true, 10000, 5, h);
  run_case("smooth", true, 100000, 3, h);
  run_case("spiky", false, 10000, 1, h);
  if (all) run_case("spiky", false, 100000, 1, h);
  GEOS_finish_r(h);
  return 0;
}
