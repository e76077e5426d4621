// raster2d throughput: lines (Bresenham vs DDA vs Wu on the same lines, short and long),
// scanline fill and an 8192x8192 flood fill. No peer library: absolute numbers, and the
// line algorithms against each other.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "cgpipe/raster2d/flood_fill.hpp"
#include "cgpipe/raster2d/line.hpp"
#include "cgpipe/raster2d/scanline_fill.hpp"

using namespace cgpipe;
using namespace cgpipe::raster2d;

namespace {
constexpr int kSize = 1024;

std::vector<std::array<double, 4>> make_lines(int n, double len, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, kSize - 1), a(0, 6.283185307179586);
  std::vector<std::array<double, 4>> out;
  while (int(out.size()) < n) {
    double x = u(rng), y = u(rng), t = a(rng);
    double x1 = x + len * std::cos(t), y1 = y + len * std::sin(t);
    if (x1 < 0 || y1 < 0 || x1 > kSize - 1 || y1 > kSize - 1) continue;
    out.push_back({x, y, x1, y1});
  }
  return out;
}

template <int Alg>
void BM_Lines(benchmark::State& st) {
  const double len = double(st.range(0));
  auto lines = make_lines(4096, len, 1);
  std::vector<float> img(size_t(kSize) * kSize, 0.0f);
  const Bounds b = Bounds::image(kSize, kSize);
  int64_t pixels = 0;
  for (auto _ : st) {
    for (const auto& l : lines) {
      IPoint p0{int64_t(std::floor(l[0] + 0.5)), int64_t(std::floor(l[1] + 0.5))};
      IPoint p1{int64_t(std::floor(l[2] + 0.5)), int64_t(std::floor(l[3] + 0.5))};
      if constexpr (Alg == 0) {
        bresenham_line(p0, p1, b, [&](int x, int y) { img[size_t(y) * kSize + size_t(x)] = 1; ++pixels; });
      } else if constexpr (Alg == 1) {
        dda_line(p0, p1, b, [&](int x, int y) { img[size_t(y) * kSize + size_t(x)] = 1; ++pixels; });
      } else {
        wu_line(l[0], l[1], l[2], l[3], b, [&](int x, int y, float c) {
          float& p = img[size_t(y) * kSize + size_t(x)];
          p = p * (1 - c) + c;
          ++pixels;
        });
      }
    }
    benchmark::ClobberMemory();
  }
  st.counters["Mlines/s"] = benchmark::Counter(double(st.iterations()) * double(lines.size()) / 1e6,
                                               benchmark::Counter::kIsRate);
  st.counters["Mpixels/s"] = benchmark::Counter(double(pixels) / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Lines<0>)->Name("bresenham")->Arg(8)->Arg(500)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Lines<1>)->Name("dda")->Arg(8)->Arg(500)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Lines<2>)->Name("wu")->Arg(8)->Arg(500)->Unit(benchmark::kMicrosecond);

void BM_ScanlineFill(benchmark::State& st) {
  // A 64-point star covering most of a 1024² image, even-odd.
  std::vector<std::vector<Vec2d>> rings(1);
  for (int i = 0; i < 64; ++i) {
    double a = 2 * 3.141592653589793 * i / 64, r = (i % 2 ? 250 : 510);
    rings[0].push_back({512 + r * std::cos(a), 512 + r * std::sin(a)});
  }
  std::vector<float> img(size_t(kSize) * kSize, 0.0f);
  int64_t pixels = 0;
  for (auto _ : st) {
    scanline_fill(rings, FillRule::EvenOdd, Bounds::image(kSize, kSize), [&](const FillSpan& s) {
      std::fill(img.begin() + s.y * kSize + s.x_begin, img.begin() + s.y * kSize + s.x_end, 1.0f);
      pixels += s.x_end - s.x_begin;
    });
    benchmark::ClobberMemory();
  }
  st.counters["Mpixels/s"] = benchmark::Counter(double(pixels) / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScanlineFill)->Unit(benchmark::kMillisecond);

void BM_FloodFill8K(benchmark::State& st) {
  const int n = 8192;
  ImageF img(n, n, 3, 0.0f);
  float colors[2][3] = {{1, 0, 0}, {0, 0, 1}};
  int k = 0;
  for (auto _ : st) {
    flood_fill(img, n / 2, n / 2, colors[k], {.connectivity = int(st.range(0))});
    k ^= 1;
  }
  st.counters["Mpixels/s"] = benchmark::Counter(double(st.iterations()) * n * double(n) / 1e6,
                                                benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FloodFill8K)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->Iterations(4);
}  // namespace

BENCHMARK_MAIN();
