// Raster pipeline benchmark (issue 4) against Mesa's llvmpipe through OSMesa: (a) fill: 64
// full-screen depth-tested quads at 1920x1080 drawn back to front and front to back; (b) a
// ~1M-triangle lit Gouraud sphere; (e) the bunny (tests/data/bunny.obj), Gouraud. Each case at
// 2 threads and 1. llvmpipe runs the same triangles, camera and lights with fixed-function
// OpenGL 1.x (glLight/glMaterial, per-vertex lighting, GL_LESS depth test, back faces culled,
// glDrawElements over vertex arrays) in a forked child per thread count, LP_NUM_THREADS set
// before its context is created. Warm-up frames first, then the median of many frames
// (glFinish ends each GL frame). Prints wall-clock and process CPU medians per frame.
//   bench_bench_raster [min_frames (default 15) [case letters, e.g. "ab" [--no-peer]]]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/scene/scene_loader.hpp"
#include "bench_scenes.hpp"

#ifdef CGPIPE_HAVE_OSMESA
#include <GL/osmesa.h>
#endif

namespace {

using namespace cgpipe;

using bench::kHeight;
using bench::kWidth;
constexpr int kWarmup = 3;

struct Case {
  std::string name;
  scene::Scene scene;
};

struct Timing {
  double wall_ms = 0, cpu_ms = 0;
};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Warm-up, then at least min_frames frames and at least ~2 s; medians per frame.
Timing measure(const std::function<void()>& frame, int min_frames) {
  for (int i = 0; i < kWarmup; ++i) frame();
  std::vector<double> wall, cpu;
  const auto start = std::chrono::steady_clock::now();
  while (int(wall.size()) < min_frames || std::chrono::steady_clock::now() - start < std::chrono::seconds(2)) {
    double c0 = cpu_seconds();
    auto t0 = std::chrono::steady_clock::now();
    frame();
    auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(1e3 * (cpu_seconds() - c0));
    wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (wall.size() >= 400) break;
  }
  return {median(wall), median(cpu)};
}

Timing time_ours(const scene::Scene& s, int threads, int min_frames) {
  ThreadLimit limit(threads);
  raster::RasterScene rs(s);
  raster::RasterOptions opt;
  opt.shading = scene::Shading::Gouraud;
  opt.cull_backfaces = true;
  opt.visibility = scene::Visibility::ZBuffer;
  volatile float sink = 0;
  return measure(
      [&] {
        raster::RasterImage img = raster::render_raster(rs, opt, kWidth, kHeight);
        sink = sink + img.color.data()[0];
      },
      min_frames);
}

#ifdef CGPIPE_HAVE_OSMESA
// World-space vertex arrays of one RasterMesh for glDrawElements.
struct GlMesh {
  std::vector<float> positions, normals;
  std::vector<uint32_t> indices;
  raster::SurfaceMaterial material;
};

void set_light(GLenum id, const raster::LightSource& l) {
  glEnable(id);
  const float zero[4] = {0, 0, 0, 1};
  glLightfv(id, GL_AMBIENT, zero);
  float d[4] = {l.diffuse.x, l.diffuse.y, l.diffuse.z, 1}, sp[4] = {l.specular.x, l.specular.y, l.specular.z, 1};
  glLightfv(id, GL_DIFFUSE, d);
  glLightfv(id, GL_SPECULAR, sp);
  if (l.type == raster::LightType::Directional) {
    float p[4] = {-l.direction.x, -l.direction.y, -l.direction.z, 0};
    glLightfv(id, GL_POSITION, p);
  } else {
    float p[4] = {l.position.x, l.position.y, l.position.z, 1};
    glLightfv(id, GL_POSITION, p);
    glLightf(id, GL_CONSTANT_ATTENUATION, l.attenuation.x);
    glLightf(id, GL_LINEAR_ATTENUATION, l.attenuation.y);
    glLightf(id, GL_QUADRATIC_ATTENUATION, l.attenuation.z);
    if (l.type == raster::LightType::Spot) {
      float dir[3] = {l.direction.x, l.direction.y, l.direction.z};
      glLightfv(id, GL_SPOT_DIRECTION, dir);
      glLightf(id, GL_SPOT_CUTOFF, std::acos(std::clamp(l.cos_cutoff, -1.0f, 1.0f)) * 57.29578f);
      glLightf(id, GL_SPOT_EXPONENT, std::min(l.exponent, 128.0f));
    }
  }
}

// One llvmpipe frame series of scene s; runs in the current (child) process.
Timing time_llvmpipe(const scene::Scene& s, int min_frames) {
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!ctx) return {-1, -1};
  std::vector<uint8_t> buffer(size_t(kWidth) * kHeight * 4);
  if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, kWidth, kHeight)) return {-1, -1};
  raster::RasterScene rs(s);
  std::vector<GlMesh> meshes;
  for (const raster::RasterMesh& m : rs.meshes) {
    GlMesh g;
    for (size_t i = 0; i < m.positions.size(); ++i) {
      glm::vec4 w = m.world_from_object * glm::vec4(m.positions[i], 1.0f);
      glm::vec3 n = glm::normalize(m.normal_from_object * m.normals[i]);
      g.positions.insert(g.positions.end(), {w.x / w.w, w.y / w.w, w.z / w.w});
      g.normals.insert(g.normals.end(), {n.x, n.y, n.z});
    }
    g.indices = m.indices;
    const scene::Material& mat = rs.materials[size_t(m.material)];
    g.material = {mat.ka, mat.kd, mat.ks, mat.emission, mat.shininess};
    meshes.push_back(std::move(g));
  }
  glViewport(0, 0, kWidth, kHeight);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixf(glm::value_ptr(rs.camera.clip_from_view(float(kWidth) / float(kHeight))));
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixf(glm::value_ptr(rs.camera.view_from_world()));
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glShadeModel(GL_SMOOTH);
  glEnable(GL_LIGHTING);
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE);
  glm::vec3 la(0);
  int nl = 0;
  for (const raster::LightSource& l : rs.lights) {
    if (l.type == raster::LightType::Ambient) {
      la += l.diffuse;
    } else if (nl < 8) {
      set_light(GLenum(GL_LIGHT0 + nl++), l);  // positions go through the view matrix
    }
  }
  const float ambient[4] = {la.x, la.y, la.z, 1};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  const glm::vec3 bg = rs.image.background;
  glClearColor(bg.r, bg.g, bg.b, 1);
  Timing t = measure(
      [&] {
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        for (const GlMesh& g : meshes) {
          const raster::SurfaceMaterial& m = g.material;
          float ka[4] = {m.ka.x, m.ka.y, m.ka.z, 1}, kd[4] = {m.kd.x, m.kd.y, m.kd.z, 1};
          float ks[4] = {m.ks.x, m.ks.y, m.ks.z, 1}, ke[4] = {m.ke.x, m.ke.y, m.ke.z, 1};
          glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT, ka);
          glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, kd);
          glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, ks);
          glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, ke);
          glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, std::min(m.shininess, 128.0f));
          glVertexPointer(3, GL_FLOAT, 0, g.positions.data());
          glNormalPointer(GL_FLOAT, 0, g.normals.data());
          glDrawElements(GL_TRIANGLES, GLsizei(g.indices.size()), GL_UNSIGNED_INT, g.indices.data());
        }
        glFinish();
      },
      min_frames);
  OSMesaDestroyContext(ctx);
  return t;
}

// Runs every case on llvmpipe with `threads` rasterizer threads in a forked child (llvmpipe
// reads LP_NUM_THREADS once, when its screen is made). Called before our thread pool starts.
std::vector<Timing> llvmpipe_series(const std::vector<Case>& cases, int threads, int min_frames) {
  std::vector<Timing> out(cases.size(), Timing{-1, -1});
  int fd[2];
  if (pipe(fd) != 0) return out;
  std::fflush(stdout);
  pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
    for (const Case& c : cases) {
      Timing t = time_llvmpipe(c.scene, min_frames);
      if (write(fd[1], &t, sizeof t) != ssize_t(sizeof t)) _exit(1);
    }
    _exit(0);
  }
  close(fd[1]);
  for (Timing& t : out)
    if (read(fd[0], &t, sizeof t) != ssize_t(sizeof t)) break;
  close(fd[0]);
  int status = 0;
  if (pid > 0) waitpid(pid, &status, 0);
  return out;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  const int min_frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 15;
  std::vector<Case> cases;
  cases.push_back({"a fill back-to-front", bench::fill_scene(true)});
  cases.push_back({"a fill front-to-back", bench::fill_scene(false)});
  cases.push_back({"b 1M-tri Gouraud", bench::sphere_scene()});
  if (std::filesystem::exists(bench::bunny_path())) cases.push_back({"e bunny Gouraud", bench::bunny_scene()});
  if (argc > 2) {
    const std::string keep = argv[2];
    std::erase_if(cases, [&](const Case& c) { return keep.find(c.name[0]) == std::string::npos; });
  }
  const bool peer_wanted = !(argc > 3 && std::string(argv[3]) == "--no-peer");
  const int thread_counts[2] = {2, 1};
  std::vector<Timing> peer[2];
#ifdef CGPIPE_HAVE_OSMESA
  for (int k = 0; k < 2; ++k)
    peer[k] = peer_wanted ? llvmpipe_series(cases, thread_counts[k], min_frames)
                          : std::vector<Timing>(cases.size(), Timing{-1, -1});
#else
  (void)peer_wanted;
  for (auto& p : peer) p.assign(cases.size(), Timing{-1, -1});
#endif
  std::printf("%dx%d, medians per frame (wall ms / process CPU ms); ratio = ours / llvmpipe\n", kWidth, kHeight);
  std::printf("%-22s %3s %7s %19s %19s %11s %11s\n", "case", "thr", "tris", "ours wall/cpu", "llvmpipe wall/cpu",
              "ratio wall", "ratio cpu");
  for (size_t i = 0; i < cases.size(); ++i) {
    const uint64_t tris = raster::RasterScene(cases[i].scene).num_triangles();
    for (int k = 0; k < 2; ++k) {
      Timing o = time_ours(cases[i].scene, thread_counts[k], min_frames);
      const Timing& p = peer[k][i];
      std::printf("%-22s %3d %7llu %9.1f/%9.1f %9.1f/%9.1f %11.2f %11.2f\n", cases[i].name.c_str(), thread_counts[k],
                  static_cast<unsigned long long>(tris), o.wall_ms, o.cpu_ms, p.wall_ms, p.cpu_ms,
                  p.wall_ms > 0 ? o.wall_ms / p.wall_ms : 0.0, p.cpu_ms > 0 ? o.cpu_ms / p.cpu_ms : 0.0);
      std::fflush(stdout);
    }
  }
  return 0;
}
