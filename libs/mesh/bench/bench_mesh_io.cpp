// Load time of a ~1M-triangle mesh (a generated torus) as OBJ, binary PLY and binary STL:
// ours, and assimp's when it was found at configure time (CGPIPE_HAVE_ASSIMP).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "cgpipe/core/file.hpp"
#include "cgpipe/mesh/mesh_io.hpp"

#ifdef CGPIPE_HAVE_ASSIMP
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#endif

namespace {

using namespace cgpipe::mesh;

IndexedMesh big_torus(int n, int m) {
  IndexedMesh t;
  const float tau = 2.0f * std::numbers::pi_v<float>;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      float u = tau * float(i) / float(n), v = tau * float(j) / float(m);
      t.add_vertex({(2 + 0.5f * std::cos(v)) * std::cos(u), (2 + 0.5f * std::cos(v)) * std::sin(u), 0.5f * std::sin(v)});
    }
  auto id = [&](int i, int j) { return uint32_t(((i + n) % n) * m + (j + m) % m); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      t.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      t.add_face({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return t;
}

std::string dir() {
  std::string d = std::filesystem::temp_directory_path().string() + "/cgpipe_bench_mesh";
  std::filesystem::create_directories(d);
  return d;
}

const std::string& path_for(const char* ext) {
  static std::string paths[3];
  static bool made = false;
  if (!made) {
    IndexedMesh m = big_torus(1000, 500);  // 1,000,000 triangles
    paths[0] = dir() + "/torus.obj";
    paths[1] = dir() + "/torus.ply";
    paths[2] = dir() + "/torus.stl";
    write_mesh(paths[0], m);
    write_mesh(paths[1], m, {.binary = true});
    write_mesh(paths[2], m, {.binary = true});
    made = true;
  }
  return paths[ext[0] == 'o' ? 0 : ext[0] == 'p' ? 1 : 2];
}

void ours(benchmark::State& st, const char* ext) {
  const std::string& p = path_for(ext);
  size_t faces = 0;
  for (auto _ : st) {
    IndexedMesh m = read_mesh(p);
    faces = m.num_faces();
    benchmark::DoNotOptimize(m.positions.data());
  }
  st.counters["triangles"] = double(faces);
}

#ifdef CGPIPE_HAVE_ASSIMP
void assimp(benchmark::State& st, const char* ext) {
  const std::string& p = path_for(ext);
  size_t faces = 0;
  for (auto _ : st) {
    Assimp::Importer imp;
    // Like ours: indexed, welded (STL), no other processing.
    const aiScene* s = imp.ReadFile(p, ext[0] == 's' ? aiProcess_JoinIdenticalVertices : 0);
    if (!s) st.SkipWithError(imp.GetErrorString());
    faces = s ? s->mMeshes[0]->mNumFaces : 0;
  }
  st.counters["triangles"] = double(faces);
}
#endif

}  // namespace

BENCHMARK_CAPTURE(ours, obj, "obj")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(ours, ply_binary, "ply")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(ours, stl_binary, "stl")->Unit(benchmark::kMillisecond);
#ifdef CGPIPE_HAVE_ASSIMP
BENCHMARK_CAPTURE(assimp, obj, "obj")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(assimp, ply_binary, "ply")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(assimp, stl_binary, "stl")->Unit(benchmark::kMillisecond);
#endif

BENCHMARK_MAIN();
