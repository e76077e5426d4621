// Subdivision against OpenSubdiv 3.5's Far (issue 7): one level on ~1M-face meshes (a
// 1000x1000-quad torus with Catmull-Clark, a 708x708x2-triangle torus with Loop) and three
// levels of Catmull-Clark on a 25,600-quad torus. OpenSubdiv's time is its uniform topology
// refinement plus the primvar interpolation of the positions (what `subdivide` does);
// the best of 3 runs each.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numbers>
#include <vector>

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

double best_of(int runs, const std::function<void()>& f) {
  double best = 1e300;
  for (int r = 0; r < runs; ++r) {
    double t0 = now_ms();
    f();
    best = std::min(best, now_ms() - t0);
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

void osd_refine(const IndexedMesh& m, SubdivisionScheme scheme, int levels) {
  using namespace OpenSubdiv;
  std::vector<int> sizes(m.num_faces()), indices(m.face_vertices.begin(), m.face_vertices.end());
  for (uint32_t f = 0; f < m.num_faces(); ++f) sizes[f] = int(m.face_size(cgpipe::mesh::FaceHandle(f)));
  Far::TopologyDescriptor desc;
  desc.numVertices = int(m.num_vertices());
  desc.numFaces = int(m.num_faces());
  desc.numVertsPerFace = sizes.data();
  desc.vertIndicesPerFace = indices.data();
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

void run(const char* name, const IndexedMesh& m, SubdivisionScheme s, int levels) {
  uint32_t faces = 0;
  double ours = best_of(3, [&] { faces = cgpipe::geometry::subdivide(m, {.scheme = s, .levels = levels}).num_faces(); });
  std::printf("%-34s faces %8u -> %9u  ours %8.1f ms", name, m.num_faces(), faces, ours);
#ifdef CGPIPE_HAVE_OPENSUBDIV
  double osd = best_of(3, [&] { osd_refine(m, s, levels); });
  std::printf("  opensubdiv %8.1f ms  (%.2fx)", osd, osd / ours);
#endif
  std::printf("\n");
}

}  // namespace

int main() {
  run("catmull-clark 1 level, torus quads", torus(1000, 1000, false), SubdivisionScheme::CatmullClark, 1);
  run("loop 1 level, torus triangles", torus(708, 708, true), SubdivisionScheme::Loop, 1);
  run("catmull-clark 3 levels, 25600 quads", torus(160, 160, false), SubdivisionScheme::CatmullClark, 3);
  run("butterfly 1 level, torus triangles", torus(708, 708, true), SubdivisionScheme::Butterfly, 1);
  return 0;
}
