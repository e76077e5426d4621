// Stripification: indices per triangle (restarts counted) and time of cgpipe's stripify vs
// meshoptimizer's meshopt_stripify on the same triangle lists: a 100x100 grid, the bunny
// (tests/data/bunny.obj) and a 1M-triangle torus. One line per mesh.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/strips.hpp"

#if __has_include(<meshoptimizer.h>) && defined(CGPIPE_HAVE_MESHOPTIMIZER)
#include <meshoptimizer.h>
#define CGPIPE_BENCH_MESHOPT 1
#endif

using namespace cgpipe::mesh;

namespace {

std::vector<uint32_t> grid(uint32_t w, uint32_t h) {
  std::vector<uint32_t> t;
  for (uint32_t j = 0; j < h; ++j)
    for (uint32_t i = 0; i < w; ++i) {
      uint32_t a = j * (w + 1) + i, b = a + 1, c = a + w + 2, d = a + w + 1;
      t.insert(t.end(), {a, b, c, a, c, d});
    }
  return t;
}
std::vector<uint32_t> torus(uint32_t nu, uint32_t nv) {
  std::vector<uint32_t> t;
  for (uint32_t j = 0; j < nv; ++j)
    for (uint32_t i = 0; i < nu; ++i) {
      uint32_t a = j * nu + i, b = j * nu + (i + 1) % nu, c = ((j + 1) % nv) * nu + (i + 1) % nu,
               d = ((j + 1) % nv) * nu + i;
      t.insert(t.end(), {a, b, c, a, c, d});
    }
  return t;
}

template <class F>
double best_ms(F f, int reps) {
  double best = 1e30;
  for (int r = 0; r < reps; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double, std::milli>(
                              std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

void compare(const char* name, const std::vector<uint32_t>& t, int reps) {
  size_t tris = t.size() / 3;
  std::vector<uint32_t> ours;
  double ms = best_ms([&] { ours = with_restarts(stripify(t)); }, reps);
  double ipt = indices_per_triangle(ours.size(), tris);
#ifdef CGPIPE_BENCH_MESHOPT
  uint32_t nv = 0;
  for (uint32_t v : t) nv = std::max(nv, v + 1);
  std::vector<unsigned int> dst(meshopt_stripifyBound(t.size()));
  size_t n = 0;
  double mms = best_ms([&] { n = meshopt_stripify(dst.data(), t.data(), t.size(), nv, ~0u); }, reps);
  double mipt = indices_per_triangle(n, tris);
  // meshoptimizer's recommended use: reorder for its strip-friendly vertex cache order first
  std::vector<unsigned int> reordered(t.size());
  meshopt_optimizeVertexCacheStrip(reordered.data(), t.data(), t.size(), nv);
  size_t n2 = meshopt_stripify(dst.data(), reordered.data(), t.size(), nv, ~0u);
  std::printf("stripify %s: %zu tris, %.3f indices/tri, %.2f ms (meshopt_stripify %.3f "
              "indices/tri, %.2f ms; %.3f after meshopt_optimizeVertexCacheStrip)\n",
              name, tris, ipt, ms, mipt, mms, indices_per_triangle(n2, tris));
#else
  std::printf("stripify %s: %zu tris, %.3f indices/tri, %.2f ms (meshoptimizer not found)\n",
              name, tris, ipt, ms);
#endif
}

void BM_Stripify1M(benchmark::State& s) {
  static const auto t = torus(1000, 500);
  for (auto _ : s) benchmark::DoNotOptimize(stripify(t).indices.size());
}
BENCHMARK(BM_Stripify1M)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  compare("grid 100x100", grid(100, 100), 5);
  IndexedMesh bunny = triangulate(read_mesh(std::string(CGPIPE_DATA_DIR) + "/bunny.obj"));
  compare("bunny", bunny.face_vertices, 5);
  compare("torus 1M", torus(1000, 500), 2);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
