// Raster pipeline benchmarks (issue 4): (a) fill: 64 full-screen depth-tested quads at
// 1920x1080 drawn back to front and front to back; (b) a ~1M-triangle Gouraud sphere at
// 1920x1080; (e) the bunny, Gouraud, when tests/data holds it. Thread count from
// --threads-style env CGPIPE_THREADS (default all). The Mesa llvmpipe comparison is not
// built here (see the issue note).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/scene/scene_loader.hpp"

namespace {

using namespace cgpipe;

mesh::IndexedMesh quad(float z) {
  mesh::IndexedMesh m;
  m.positions = {{-50, -50, z}, {50, -50, z}, {50, 50, z}, {-50, 50, z}};
  m.add_face({0, 1, 2});
  m.add_face({0, 2, 3});
  m.normals.binding = mesh::Binding::PerVertex;
  m.normals.values.assign(4, glm::vec3(0, 0, 1));
  return m;
}

scene::Scene fill_scene(bool back_to_front) {
  scene::Scene s;
  s.image.width = 1920;
  s.image.height = 1080;
  s.camera.eye = {0, 0, 1};
  s.camera.target = {0, 0, 0};
  s.lights.push_back({.type = scene::LightType::Directional, .direction = {0, 0, -1}});
  for (int i = 0; i < 64; ++i) {
    scene::Object o;
    o.mesh = quad(back_to_front ? -10.0f + 0.1f * i : -3.7f - 0.1f * i);
    s.objects.push_back(std::move(o));
  }
  return s;
}

void run(benchmark::State& state, const scene::Scene& s, scene::Shading shading) {
  ThreadLimit limit(int(state.range(0)));
  raster::RasterScene rs(s);
  raster::RasterOptions opt;
  opt.shading = shading;
  for (auto _ : state) {
    auto img = raster::render_raster(rs, opt, s.image.width, s.image.height);
    benchmark::DoNotOptimize(img.color.data());
  }
  state.counters["tris"] = double(rs.num_triangles());
}

void BM_FillBackToFront(benchmark::State& st) { run(st, fill_scene(true), scene::Shading::Gouraud); }
void BM_FillFrontToBack(benchmark::State& st) { run(st, fill_scene(false), scene::Shading::Gouraud); }
void BM_MillionTriangleGouraud(benchmark::State& st) {
  static const scene::Scene s = scene::showcase_scene(std::vector<std::string>{
      "image.width=1920", "image.height=1080", "render.shading=gouraud", "render.aa.method=none",
      "objects=[{\"sphere\": {\"radius\": 1.5}, \"tessellation\": 720}]"});
  run(st, s, scene::Shading::Gouraud);
}
void BM_BunnyGouraud(benchmark::State& st) {
  std::string path = std::string(CGPIPE_DATA_DIR) + "/bunny.obj";
  if (!std::filesystem::exists(path)) {
    st.SkipWithError("tests/data/bunny.obj not present");
    return;
  }
  static const scene::Scene s = scene::scene_from_mesh(
      path, std::vector<std::string>{"image.width=1920", "image.height=1080", "render.shading=gouraud"});
  run(st, s, scene::Shading::Gouraud);
}

BENCHMARK(BM_FillBackToFront)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FillFrontToBack)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MillionTriangleGouraud)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BunnyGouraud)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
