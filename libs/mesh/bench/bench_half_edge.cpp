// Half-edge construction from an indexed 1M-triangle mesh: HalfEdgeMesh::from_indexed vs
// OpenMesh's TriMesh built from the same arrays (add_vertex + add_face), same run, plus the
// winged-edge and triangle-neighbor builds. Prints one comparison line, then the Google
// Benchmark table.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "cgpipe/mesh/half_edge.hpp"
#include "cgpipe/mesh/triangle_neighbor.hpp"
#include "cgpipe/mesh/winged_edge.hpp"

#if __has_include(<OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>) && defined(CGPIPE_HAVE_OPENMESH)
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#define CGPIPE_BENCH_OPENMESH 1
#endif

using namespace cgpipe::mesh;

namespace {

// A torus of nu x nv quads, two triangles each (closed, regular valence 6).
IndexedMesh torus(uint32_t nu, uint32_t nv) {
  IndexedMesh m;
  m.positions.reserve(size_t(nu) * nv);
  for (uint32_t j = 0; j < nv; ++j)
    for (uint32_t i = 0; i < nu; ++i) {
      float u = 6.2831853f * float(i) / float(nu), v = 6.2831853f * float(j) / float(nv);
      m.positions.push_back({(2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u),
                             std::sin(v)});
    }
  m.face_vertices.reserve(size_t(nu) * nv * 6);
  m.face_offsets.reserve(size_t(nu) * nv * 2 + 1);
  for (uint32_t j = 0; j < nv; ++j)
    for (uint32_t i = 0; i < nu; ++i) {
      uint32_t a = j * nu + i, b = j * nu + (i + 1) % nu, c = ((j + 1) % nv) * nu + (i + 1) % nu,
               d = ((j + 1) % nv) * nu + i;
      m.add_face({a, b, c});
      m.add_face({a, c, d});
    }
  return m;
}

const IndexedMesh& mesh_1m() {
  static const IndexedMesh m = torus(1000, 500);  // 1,000,000 triangles
  return m;
}

#ifdef CGPIPE_BENCH_OPENMESH
size_t build_openmesh(const IndexedMesh& m) {
  OpenMesh::TriMesh_ArrayKernelT<> om;
  om.reserve(m.num_vertices(), size_t(m.num_faces()) * 3 / 2, m.num_faces());
  std::vector<OpenMesh::VertexHandle> vh(m.num_vertices());
  for (uint32_t v = 0; v < m.num_vertices(); ++v)
    vh[v] = om.add_vertex({m.positions[v].x, m.positions[v].y, m.positions[v].z});
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    auto s = m.face(FaceHandle(f));
    om.add_face(vh[s[0]], vh[s[1]], vh[s[2]]);
  }
  return om.n_edges();
}
#endif

template <class F>
double best_ms(F f, int reps = 3) {
  double best = 1e30;
  for (int r = 0; r < reps; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(f());
    auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  return best;
}

void BM_HalfEdgeFromIndexed(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(HalfEdgeMesh::from_indexed(mesh_1m()).n_edges());
}
BENCHMARK(BM_HalfEdgeFromIndexed)->Unit(benchmark::kMillisecond);
void BM_WingedEdgeFromIndexed(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(WingedEdgeMesh::from_indexed(mesh_1m()).num_edges());
}
BENCHMARK(BM_WingedEdgeFromIndexed)->Unit(benchmark::kMillisecond);
void BM_TriangleNeighborFromIndexed(benchmark::State& s) {
  for (auto _ : s)
    benchmark::DoNotOptimize(TriangleNeighborMesh::from_indexed(mesh_1m()).num_triangles());
}
BENCHMARK(BM_TriangleNeighborFromIndexed)->Unit(benchmark::kMillisecond);
#ifdef CGPIPE_BENCH_OPENMESH
void BM_OpenMeshBuild(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(build_openmesh(mesh_1m()));
}
BENCHMARK(BM_OpenMeshBuild)->Unit(benchmark::kMillisecond);
#endif

}  // namespace

int main(int argc, char** argv) {
  const IndexedMesh& m = mesh_1m();
  double ours = best_ms([&] { return HalfEdgeMesh::from_indexed(m).n_edges(); });
#ifdef CGPIPE_BENCH_OPENMESH
  double om = best_ms([&] { return build_openmesh(m); });
  std::printf("half-edge build: %u tris, %.1f ms (OpenMesh %.1f ms, %.2fx %s)\n", m.num_faces(),
              ours, om, ours < om ? om / ours : ours / om, ours < om ? "faster" : "slower");
#else
  std::printf("half-edge build: %u tris, %.1f ms (OpenMesh not found)\n", m.num_faces(), ours);
#endif
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
