// Decimation against the peers on ~1M-triangle meshes (issue 7): a refined bunny (midpoint
// subdivision + Laplacian smoothing, standing in for Loop) and an irregular noisy closed
// sphere, at 10% and 1%: ours (qem, vertex-removal), meshoptimizer's meshopt_simplify and
// OpenMesh's Decimater with ModQuadric (pass --openmesh: it takes ~30 s per case). One line per
// method per case: time (simplification only), Hausdorff, mean and RMS from mesh_distance
// (relative to the input's bounding-box diagonal), manifold flag, flipped faces (FlipCheck),
// and ratios
// against ours (qem). qemseq: ours in the sequential order (SimplifyOptions::sequential, the
// reference the default passes are compared with; not run by default).
// Filters: --case bunny|noisy, --ratio R, --methods qem,qemseq,vr,meshopt,openmesh,
// --samples N (mesh_distance samples per side), --repeat N (best of N timings), --small (a
// quarter of the size: 235k and 328k triangles, for profiling), --threads N (0: all cores),
// --meshopt-huge-pages (meshoptimizer allocates through core's allocate_array, as ours does:
// large blocks on transparent huge pages; by default it uses malloc, as it ships).
// Times are wall and process CPU time (all threads) of the simplification alone.
#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <string>

#include "cgpipe/core/default_init.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/geometry/aabb_tree.hpp"
#include "cgpipe/geometry/mesh_distance.hpp"
#include "cgpipe/geometry/simplify.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/topology.hpp"

#ifdef CGPIPE_HAVE_MESHOPTIMIZER
#include <meshoptimizer.h>
#endif
#ifdef CGPIPE_HAVE_OPENMESH
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#endif

using namespace cgpipe;
using mesh::IndexedMesh;

namespace {

double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

double cpu_ms() {  // CPU time of the whole process (every thread)
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

// Wall and CPU time of one run.
struct Timing {
  double wall = 0, cpu = 0;
};

IndexedMesh midpoint_subdivide(const IndexedMesh& m) {
  IndexedMesh o;
  o.positions = m.positions;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
  auto midpoint = [&](uint32_t a, uint32_t b) {
    auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    o.positions.push_back(0.5f * (m.positions[a] + m.positions[b]));
    return mid[key] = uint32_t(o.positions.size() - 1);
  };
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    auto v = m.face(mesh::FaceHandle(f));
    uint32_t a = v[0], b = v[1], c = v[2];
    uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    o.add_face({a, ab, ca});
    o.add_face({b, bc, ab});
    o.add_face({c, ca, bc});
    o.add_face({ab, bc, ca});
  }
  return o;
}

void smooth(IndexedMesh& m, int iterations) {
  std::vector<glm::vec3> sum(m.num_vertices());
  std::vector<float> cnt(m.num_vertices());
  for (int it = 0; it < iterations; ++it) {
    std::fill(sum.begin(), sum.end(), glm::vec3(0));
    std::fill(cnt.begin(), cnt.end(), 0.0f);
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
      auto v = m.face(mesh::FaceHandle(f));
      for (int k = 0; k < 3; ++k) {
        sum[v[k]] += m.positions[v[(k + 1) % 3]] + m.positions[v[(k + 2) % 3]];
        cnt[v[k]] += 2;
      }
    }
    for (uint32_t i = 0; i < m.num_vertices(); ++i)
      if (cnt[i] > 0) m.positions[i] = 0.5f * m.positions[i] + 0.5f * sum[i] / cnt[i];
  }
}

IndexedMesh noisy_sphere(int levels, uint64_t seed) {
  IndexedMesh m;
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  m.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  uint32_t f[] = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2,
                  10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4,
                  11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  for (int i = 0; i < 60; i += 3) m.add_face({f[i], f[i + 1], f[i + 2]});
  for (int l = 0; l < levels; ++l) m = midpoint_subdivide(m);
  Pcg32 rng(seed);
  for (auto& p : m.positions) {
    glm::vec3 j(rng.uniform_float() - 0.5f, rng.uniform_float() - 0.5f, rng.uniform_float() - 0.5f);
    p = glm::normalize(glm::normalize(p) + 0.004f * j);  // irregular triangles
    p *= 1.0f + 0.01f * (2 * rng.uniform_float() - 1);   // radial noise
  }
  return m;
}

struct Row {
  std::string method;
  uint32_t faces = 0;
  double ms = 0, cpu_ms = 0, hausdorff = 0, mean = 0, rms = 0;
  bool manifold = false;
  uint32_t flipped = 0;
  uint64_t hash = 0;  // FNV-1a of the output's positions and faces (bit-identity across builds)
};

uint64_t mesh_hash(const IndexedMesh& m) {
  uint64_t h = 1469598103934665603ull;
  auto add = [&](const void* data, size_t bytes) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  add(m.positions.data(), m.positions.size() * sizeof(glm::vec3));
  add(m.face_vertices.data(), m.face_vertices.size() * sizeof(uint32_t));
  return h;
}

struct Config {
  std::string only_case, methods = "qem,vr,meshopt";
  double only_ratio = 0;
  uint32_t samples = 1000000;
  int repeat = 1;
  bool wants(const char* m) const {
    return ("," + methods + ",").find(std::string(",") + m + ",") != std::string::npos;
  }
};

// Output faces facing against the input surface: the face normal turns by more than 90
// degrees from the input's smooth normal field (area-weighted vertex normals interpolated at
// the closest input point of the face's centroid), the check of the decimation tests
// (test_simplify.cpp, which also explains why not per-face normals). The noisy sphere's input
// disagrees with its own field on part of its faces; that count is printed for reference.
struct FlipCheck {
  const geometry::AabbTree& tree;
  const IndexedMesh& in;
  std::vector<glm::dvec3> vertex_normal;
  FlipCheck(const geometry::AabbTree& t, const IndexedMesh& m) : tree(t), in(m) {
    vertex_normal.assign(in.num_vertices(), glm::dvec3(0.0));
    for (uint32_t f = 0; f < in.num_faces(); ++f) {
      auto v = in.face(mesh::FaceHandle(f));
      glm::dvec3 a(in.positions[v[0]]), b(in.positions[v[1]]), c(in.positions[v[2]]);
      glm::dvec3 n = glm::cross(b - a, c - a);
      for (int k = 0; k < 3; ++k) vertex_normal[v[k]] += n;
    }
    for (glm::dvec3& n : vertex_normal)
      if (double len = glm::length(n); len > 0) n /= len;
  }
  uint32_t count(const IndexedMesh& out) const {
    uint32_t flipped = 0;
    for (uint32_t f = 0; f < out.num_faces(); ++f) {
      auto v = out.face(mesh::FaceHandle(f));
      glm::dvec3 a(out.positions[v[0]]), b(out.positions[v[1]]), c(out.positions[v[2]]);
      geometry::ClosestPoint cp = tree.closest_point((a + b + c) / 3.0);
      auto w = in.face(mesh::FaceHandle(cp.triangle));
      glm::dvec3 p(in.positions[w[0]]), q(in.positions[w[1]]), r(in.positions[w[2]]);
      glm::dvec3 area = glm::cross(q - p, r - p);
      double area2 = glm::dot(area, area);
      if (!(area2 > 0)) continue;
      double l0 = glm::dot(glm::cross(q - cp.point, r - cp.point), area) / area2;
      double l1 = glm::dot(glm::cross(r - cp.point, p - cp.point), area) / area2;
      glm::dvec3 smooth = l0 * vertex_normal[w[0]] + l1 * vertex_normal[w[1]] +
                          (1 - l0 - l1) * vertex_normal[w[2]];
      if (glm::dot(glm::cross(b - a, c - a), smooth) <= 0) ++flipped;
    }
    return flipped;
  }
};

Row measure(const std::string& method, const IndexedMesh& in, const FlipCheck& flips,
            const IndexedMesh& out, Timing t, const Config& cfg) {
  geometry::MeshDistance d = geometry::mesh_distance(in, out, {.samples = cfg.samples});
  mesh::MeshInfo info = mesh::mesh_info(out);
  double n = double(d.a_to_b.samples + d.b_to_a.samples);
  double mean = n > 0 ? (d.a_to_b.mean * double(d.a_to_b.samples) + d.b_to_a.mean * double(d.b_to_a.samples)) / n : 0;
  return {method, out.num_faces(), t.wall, t.cpu, d.hausdorff_relative(), d.diagonal > 0 ? mean / d.diagonal : 0,
          d.rms_relative(), info.manifold && info.degenerate_faces == 0, flips.count(out),
          mesh_hash(out)};
}

// Best of cfg.repeat runs of `run` (wall and CPU time each the least of the runs').
template <class F>
Timing best_of(const Config& cfg, F&& run) {
  Timing best{1e300, 1e300};
  for (int i = 0; i < std::max(1, cfg.repeat); ++i) {
    double w0 = now_ms(), c0 = cpu_ms();
    run();
    double c1 = cpu_ms(), w1 = now_ms();
    best.wall = std::min(best.wall, w1 - w0);
    best.cpu = std::min(best.cpu, c1 - c0);
  }
  return best;
}

void run_case(const char* name, const IndexedMesh& in, double ratio, bool openmesh, const Config& cfg) {
  uint32_t target = uint32_t(std::lround(ratio * in.num_faces()));
  geometry::AabbTree tree = geometry::build_aabb_tree(in);
  FlipCheck flips(tree, in);
  std::vector<Row> rows;
  struct Ours {
    const char* key;
    const char* label;
    geometry::SimplifyMethod method;
    bool sequential;
  };
  const Ours variants[] = {{"qem", "qem", geometry::SimplifyMethod::Qem, false},
                           {"qemseq", "qem-sequential", geometry::SimplifyMethod::Qem, true},
                           {"vr", "vertex-removal", geometry::SimplifyMethod::VertexRemoval, false}};
  for (const Ours& o : variants) {
    if (!cfg.wants(o.key)) continue;
    geometry::SimplifyResult r;
    Timing ms = best_of(cfg, [&] {
      r = geometry::simplify(in, {.target_faces = target, .method = o.method,
                                  .sequential = o.sequential});
    });
    rows.push_back(measure(o.label, in, flips, r.mesh, ms, cfg));
  }
#ifdef CGPIPE_HAVE_MESHOPTIMIZER
  if (cfg.wants("meshopt")) {
    std::vector<unsigned> idx(in.face_vertices.begin(), in.face_vertices.end()), dst(idx.size());
    size_t n = 0;
    Timing ms = best_of(cfg, [&] {
      n = meshopt_simplify(dst.data(), idx.data(), idx.size(), &in.positions[0].x,
                           in.positions.size(), sizeof(glm::vec3), size_t(target) * 3, 1e9f, 0,
                           nullptr);
    });
    IndexedMesh out;
    out.positions = in.positions;
    for (size_t i = 0; i < n; i += 3) out.add_face({dst[i], dst[i + 1], dst[i + 2]});
    mesh::remove_unreferenced_vertices(out);
    rows.push_back(measure("meshoptimizer", in, flips, out, ms, cfg));
  }
#endif
#ifdef CGPIPE_HAVE_OPENMESH
  if (openmesh && cfg.wants("openmesh")) {
    using Om = OpenMesh::TriMesh_ArrayKernelT<>;
    Om om;
    std::vector<Om::VertexHandle> vh;
    for (auto& p : in.positions) vh.push_back(om.add_vertex(Om::Point(p.x, p.y, p.z)));
    for (uint32_t f = 0; f < in.num_faces(); ++f) {
      auto v = in.face(mesh::FaceHandle(f));
      om.add_face(vh[v[0]], vh[v[1]], vh[v[2]]);
    }
    double t0 = now_ms(), c0 = cpu_ms();
    OpenMesh::Decimater::DecimaterT<Om> dec(om);
    OpenMesh::Decimater::ModQuadricT<Om>::Handle hq;
    dec.add(hq);
    dec.module(hq).unset_max_err();
    dec.initialize();
    dec.decimate_to_faces(0, target);
    om.garbage_collection();
    Timing t{now_ms() - t0, cpu_ms() - c0};
    IndexedMesh out;
    for (auto v : om.vertices()) {
      auto p = om.point(v);
      out.positions.push_back({p[0], p[1], p[2]});
    }
    for (auto f : om.faces()) {
      std::vector<uint32_t> fv;
      for (auto v : om.fv_range(f)) fv.push_back(uint32_t(v.idx()));
      out.add_face(fv);
    }
    rows.push_back(measure("openmesh", in, flips, out, t, cfg));
  }
#endif
  (void)openmesh;
  if (rows.empty()) return;
  std::printf("%s %.0f%%: input faces against the input's own smooth normal field: %u\n", name,
              100 * ratio, flips.count(in));
  const Row& ours = rows[0];
  for (const Row& r : rows)
    std::printf("%s %.0f%%: %-15s %u -> %u tris, %8.1f ms (CPU %8.1f ms), Hausdorff %.4g%%, mean %.4g%%, RMS %.5g%% "
                "of diagonal, %s, %u flipped (vs %s: %.2fx the time, %.2fx the CPU, %.2fx the Hausdorff, "
                "%.2fx the RMS) hash %016llx\n",
                name, 100 * ratio, r.method.c_str(), in.num_faces(), r.faces, r.ms, r.cpu_ms,
                100 * r.hausdorff, 100 * r.mean, 100 * r.rms, r.manifold ? "manifold" : "NOT manifold",
                r.flipped, ours.method.c_str(), r.ms / ours.ms, r.cpu_ms / ours.cpu_ms, r.hausdorff / ours.hausdorff, r.rms / ours.rms,
                (unsigned long long)r.hash);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  bool openmesh = false, small = false, meshopt_huge_pages = false;
  int threads = 0;
  Config cfg;
  for (int i = 1; i < argc; ++i) {
    auto arg = [&](const char* flag) { return std::strcmp(argv[i], flag) == 0 && i + 1 < argc; };
    if (std::strcmp(argv[i], "--openmesh") == 0) openmesh = true;
    else if (std::strcmp(argv[i], "--meshopt-huge-pages") == 0) meshopt_huge_pages = true;
    else if (std::strcmp(argv[i], "--small") == 0) small = true;
    else if (arg("--case")) cfg.only_case = argv[++i];
    else if (arg("--ratio")) cfg.only_ratio = std::atof(argv[++i]);
    else if (arg("--methods")) cfg.methods = argv[++i];
    else if (arg("--samples")) cfg.samples = uint32_t(std::atol(argv[++i]));
    else if (arg("--repeat")) cfg.repeat = std::atoi(argv[++i]);
    else if (arg("--threads")) threads = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  if (openmesh) cfg.methods += ",openmesh";
  if (meshopt_huge_pages) {
#ifdef CGPIPE_HAVE_MESHOPTIMIZER
    meshopt_setAllocator([](size_t bytes) { return cgpipe::allocate_array(bytes, 16); },
                         [](void* p) { cgpipe::free_array(p); });
#else
    std::fprintf(stderr, "--meshopt-huge-pages: built without meshoptimizer\n");
    return 2;
#endif
  }
  ThreadLimit limit(threads);
  IndexedMesh bunny = mesh::read_mesh(std::string(CGPIPE_DATA_DIR) + "/bunny.obj");
  for (int l = 0; l < (small ? 3 : 4); ++l) {
    bunny = midpoint_subdivide(bunny);
    smooth(bunny, 2);
  }
  IndexedMesh noisy = noisy_sphere(small ? 7 : 8, 42);
  std::printf("refined bunny: %u triangles; noisy sphere: %u triangles; %d threads\n",
              bunny.num_faces(), noisy.num_faces(), thread_count());
  for (double ratio : {0.1, 0.01}) {
    if (cfg.only_ratio > 0 && std::abs(ratio - cfg.only_ratio) > 1e-9) continue;
    if (cfg.only_case.empty() || cfg.only_case == "bunny") run_case("bunny", bunny, ratio, openmesh, cfg);
    if (cfg.only_case.empty() || cfg.only_case == "noisy") run_case("noisy", noisy, ratio, openmesh, cfg);
  }
  return 0;
}
