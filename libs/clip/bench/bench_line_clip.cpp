// Cohen-Sutherland vs Liang-Barsky throughput on seeded random segments (a third inside,
// a third crossing, a third outside the window), printed on one line with their agreement.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "cgpipe/clip/line_clip.hpp"

namespace {

using cgpipe::Vec2d;
using cgpipe::clip::Rect;
using cgpipe::clip::Segment;

const Rect kWindow{0, 0, 1, 1};

std::vector<Segment> segments(size_t n) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1, 2);
  std::vector<Segment> s(n);
  for (auto& x : s) x = {{u(rng), u(rng)}, {u(rng), u(rng)}};
  return s;
}

template <typename F>
double run(F f, const std::vector<Segment>& s, size_t* hits) {
  auto t0 = std::chrono::steady_clock::now();
  size_t h = 0;
  for (const Segment& x : s) {
    auto r = f(x, kWindow);
    h += r.has_value();
    benchmark::DoNotOptimize(r);
  }
  *hits = h;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_CohenSutherland(benchmark::State& state) {
  auto s = segments(4096);
  for (auto _ : state)
    for (const auto& x : s) benchmark::DoNotOptimize(cgpipe::clip::cohen_sutherland(x, kWindow));
  state.SetItemsProcessed(int64_t(state.iterations()) * 4096);
}
void BM_LiangBarsky(benchmark::State& state) {
  auto s = segments(4096);
  for (auto _ : state)
    for (const auto& x : s) benchmark::DoNotOptimize(cgpipe::clip::liang_barsky(x, kWindow));
  state.SetItemsProcessed(int64_t(state.iterations()) * 4096);
}
BENCHMARK(BM_CohenSutherland);
BENCHMARK(BM_LiangBarsky);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  // The one-line summary: best of 5 passes over 2M segments each.
  auto s = segments(2'000'000);
  double cs = 1e30, lb = 1e30;
  size_t hc = 0, hl = 0;
  for (int i = 0; i < 5; ++i) {
    cs = std::min(cs, run(cgpipe::clip::cohen_sutherland, s, &hc));
    lb = std::min(lb, run(cgpipe::clip::liang_barsky, s, &hl));
  }
  size_t same = 0;
  for (const auto& x : s) {
    auto a = cgpipe::clip::cohen_sutherland(x, kWindow), b = cgpipe::clip::liang_barsky(x, kWindow);
    same += a.has_value() == b.has_value() && (!a || (a->p0 == b->p0 && a->p1 == b->p1));
  }
  std::printf(
      "line clip: cohen-sutherland %.1f M seg/s, liang-barsky %.1f M seg/s (LB %.2fx CS), "
      "%zu of %zu hit, bit-identical results %.4f%%\n",
      s.size() / cs * 1e-6, s.size() / lb * 1e-6, cs / lb, hc, s.size(),
      100.0 * double(same) / double(s.size()));
  return 0;
}
