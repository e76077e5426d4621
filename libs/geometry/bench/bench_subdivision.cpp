// Subdivision against OpenSubdiv 3.5's Far (issue 7): one level on ~1M-face meshes (a
// 1000x1000-quad torus with Catmull-Clark, a 708x708x2-triangle torus with Loop) and three
// levels of Catmull-Clark on a 25,600-quad torus, also with infinite and semi-sharp creases
// (the same sharpness given to Far's TopologyDescriptor). OpenSubdiv's time is its uniform topology
// refinement plus the primvar interpolation of the positions (what `subdivide` does);
// the best of 3 runs each (--runs N), wall and process CPU time. OpenSubdiv's Far is
// single-threaded; ours uses all cores unless --threads 1.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/geometry/subdivision.hpp"

#ifdef CGPIPE_HAVE_OPENSUBDIV
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>
#endif

using cgpipe::geometry::SubdivisionScheme;
using cgpipe::mesh::IndexedMesh;

namespace {

double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

// CPU time of the whole process (all threads): on a shared machine the wall time of a
// single-threaded run includes waiting for a core; this does not.
double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Time {
  double wall = 1e300, cpu = 1e300;
};

Time best_of(int runs, const std::function<void()>& f) {
  Time best;
  for (int r = 0; r < runs; ++r) {
    double t0 = now_ms(), c0 = cpu_ms();
    f();
    best.wall = std::min(best.wall, now_ms() - t0);
    best.cpu = std::min(best.cpu, cpu_ms() - c0);
  }
  return best;
}

IndexedMesh torus(int n, int m, bool triangles) {
  IndexedMesh t;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      double u = 2 * std::numbers::pi * i / n, v = 2 * std::numbers::pi * j / m;
      t.add_vertex({float((2 + std::cos(v)) * std::cos(u)), float((2 + std::cos(v)) * std::sin(u)), float(std::sin(v))});
    }
  auto id = [&](int i, int j) { return uint32_t(((j + m) % m) * n + (i + n) % n); };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      if (triangles) {
        t.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        t.add_face({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        t.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  return t;
}

#ifdef CGPIPE_HAVE_OPENSUBDIV
struct OsdVertex {
  float p[3];
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const OsdVertex& s, float w) {
    p[0] += w * s.p[0];
    p[1] += w * s.p[1];
    p[2] += w * s.p[2];
  }
};

void osd_refine(const IndexedMesh& m, SubdivisionScheme scheme, int levels,
                const std::vector<cgpipe::geometry::SubdivisionCrease>& creases) {
  using namespace OpenSubdiv;
  std::vector<int> sizes(m.num_faces()), indices(m.face_vertices.begin(), m.face_vertices.end());
  for (uint32_t f = 0; f < m.num_faces(); ++f) sizes[f] = int(m.face_size(cgpipe::mesh::FaceHandle(f)));
  Far::TopologyDescriptor desc;
  desc.numVertices = int(m.num_vertices());
  desc.numFaces = int(m.num_faces());
  desc.numVertsPerFace = sizes.data();
  desc.vertIndicesPerFace = indices.data();
  std::vector<int> pairs;
  std::vector<float> weights;
  for (const auto& c : creases) {
    pairs.push_back(int(c.v0));
    pairs.push_back(int(c.v1));
    weights.push_back(c.sharpness);
  }
  desc.numCreases = int(creases.size());
  desc.creaseVertexIndexPairs = pairs.data();
  desc.creaseWeights = weights.data();
  Sdc::Options opts;
  opts.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  Sdc::SchemeType type = scheme == SubdivisionScheme::Loop ? Sdc::SCHEME_LOOP : Sdc::SCHEME_CATMARK;
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(type, opts)));
  refiner->RefineUniform(Far::TopologyRefiner::UniformOptions(levels));
  std::vector<OsdVertex> cur(m.num_vertices());
  for (uint32_t v = 0; v < m.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) cur[v].p[k] = m.positions[v][k];
  Far::PrimvarRefiner primvar(*refiner);
  for (int l = 1; l <= levels; ++l) {
    std::vector<OsdVertex> next(refiner->GetLevel(l).GetNumVertices());
    OsdVertex* src = cur.data();
    OsdVertex* dst = next.data();
    primvar.Interpolate(l, src, dst);
    cur = std::move(next);
  }
}
#endif

bool g_ours_only = false;  // --ours-only: skip OpenSubdiv (for profiling)
int g_runs = 3;
std::string g_only;  // --only TEXT: only the cases whose name contains TEXT

void run(const char* name, const IndexedMesh& m, SubdivisionScheme s, int levels,
         const std::vector<cgpipe::geometry::SubdivisionCrease>& creases = {}) {
  if (!g_only.empty() && std::string(name).find(g_only) == std::string::npos) return;
  uint32_t faces = 0;
  Time ours = best_of(g_runs, [&] { 
    cgpipe::geometry::SubdivideOptions opt{.scheme = s, .levels = levels};
    opt.creases = creases;
    faces = cgpipe::geometry::subdivide(m, opt).num_faces();
   });
  std::printf("%-34s faces %8u -> %9u  ours %7.1f ms (cpu %7.1f)", name, m.num_faces(), faces, ours.wall, ours.cpu);
#ifdef CGPIPE_HAVE_OPENSUBDIV
  if (g_ours_only) {
    std::printf("\n");
    return;
  }
  Time osd = best_of(g_runs, [&] { osd_refine(m, s, levels, creases); });
  std::printf("  opensubdiv %7.1f ms (cpu %7.1f)  wall %.2fx  cpu %.2fx", osd.wall, osd.cpu, osd.wall / ours.wall,
              osd.cpu / ours.cpu);
#endif
  std::printf("\n");
}

}  // namespace

// Options: --ours-only (profiling), --threads N (0 = all cores, the default), --runs N,
// --only TEXT.
int main(int argc, char** argv) {
  int threads = 0;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--ours-only") g_ours_only = true;
    else if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (a == "--runs" && i + 1 < argc) g_runs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--only" && i + 1 < argc) g_only = argv[++i];
  }
  cgpipe::ThreadLimit limit(threads);
  std::printf("threads %d, best of %d runs\n", cgpipe::thread_count(), g_runs);
  run("catmull-clark 1 level, torus quads", torus(1000, 1000, false), SubdivisionScheme::CatmullClark, 1);
  run("loop 1 level, torus triangles", torus(708, 708, true), SubdivisionScheme::Loop, 1);
  run("catmull-clark 3 levels, 25600 quads", torus(160, 160, false), SubdivisionScheme::CatmullClark, 3);
  run("butterfly 1 level, torus triangles", torus(708, 708, true), SubdivisionScheme::Butterfly, 1);
  // Creases: every 8th ring of the 25,600-quad torus infinitely sharp, every 8th meridian of
  // sharpness 1.5 (semi-sharp for two levels).
  std::vector<cgpipe::geometry::SubdivisionCrease> creases;
  for (uint32_t j = 0; j < 160; j += 8)
    for (uint32_t i = 0; i < 160; ++i) {
      creases.push_back({j * 160 + i, j * 160 + (i + 1) % 160, cgpipe::geometry::kInfiniteSharpness});
      creases.push_back({i * 160 + j, ((i + 1) % 160) * 160 + j, 1.5f});
    }
  run("cc 3 levels, 25600 quads, creases", torus(160, 160, false), SubdivisionScheme::CatmullClark, 3, creases);
  return 0;
}
