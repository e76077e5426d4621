// Sampling and reduction for mesh_distance. Samples are generated per fixed chunk from
// rng.split(chunk), queried in parallel and reduced in chunk order, so the result does not
// depend on the thread count.
#include "cgpipe/geometry/mesh_distance.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/rng.hpp"

namespace cgpipe::geometry {

namespace {
constexpr int64_t kChunk = 4096;

std::vector<uint32_t> fan_triangles(const mesh::IndexedMesh& m) {
  std::vector<uint32_t> tris;
  tris.reserve(size_t(m.num_corners()) * 3);
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    auto vs = m.face(mesh::FaceHandle(f));
    for (size_t i = 1; i + 1 < vs.size(); ++i) {
      tris.push_back(vs[0]);
      tris.push_back(vs[i]);
      tris.push_back(vs[i + 1]);
    }
  }
  return tris;
}
}  // namespace

AabbTree build_aabb_tree(const mesh::IndexedMesh& m) {
  std::vector<uint32_t> tris = fan_triangles(m);
  return AabbTree(m.positions, tris);
}

OneSidedDistance one_sided_distance(const mesh::IndexedMesh& from, const AabbTree& to,
                                    const MeshDistanceOptions& opt) {
  if (to.num_triangles() == 0) fail("mesh distance: the other mesh has no triangles");
  std::vector<uint32_t> tris = fan_triangles(from);
  uint32_t nt = uint32_t(tris.size() / 3);
  if (nt == 0) fail("mesh distance: the mesh has no triangles");
  std::vector<double> cdf(nt);
  double total = 0;
  for (uint32_t t = 0; t < nt; ++t) {
    glm::dvec3 a(from.positions[tris[3 * t]]), b(from.positions[tris[3 * t + 1]]),
        c(from.positions[tris[3 * t + 2]]);
    total += 0.5 * glm::length(glm::cross(b - a, c - a));
    cdf[t] = total;
  }
  // Referenced vertices (each once).
  std::vector<uint32_t> verts;
  if (opt.include_vertices) {
    std::vector<uint8_t> used(from.num_vertices(), 0);
    for (uint32_t v : tris) used[v] = 1;
    for (uint32_t v = 0; v < from.num_vertices(); ++v)
      if (used[v]) verts.push_back(v);
  }
  int64_t area_samples = total > 0 ? int64_t(opt.samples) : 0;
  int64_t n = area_samples + int64_t(verts.size());
  int64_t chunks = (n + kChunk - 1) / kChunk;
  struct Partial {
    double max = 0, sum = 0, sum2 = 0;
  };
  std::vector<Partial> part{size_t(chunks), Partial{}};
  Pcg32 base(opt.seed, 0x6d657368);
  parallel_for(chunks, 1, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c) {
      Pcg32 rng = base.split(uint64_t(c));
      Partial p;
      int64_t end = std::min(n, (c + 1) * kChunk);
      for (int64_t i = c * kChunk; i < end; ++i) {
        glm::dvec3 x;
        if (i < area_samples) {
          double u = rng.uniform_double() * total;
          uint32_t t = uint32_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
          t = std::min(t, nt - 1);
          glm::dvec3 a(from.positions[tris[3 * t]]), b(from.positions[tris[3 * t + 1]]),
              cc(from.positions[tris[3 * t + 2]]);
          double r1 = std::sqrt(rng.uniform_double()), r2 = rng.uniform_double();
          x = (1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * cc;
        } else {
          x = glm::dvec3(from.positions[verts[size_t(i - area_samples)]]);
        }
        double d = std::sqrt(to.closest_point(x).distance2);
        p.max = std::max(p.max, d);
        p.sum += d;
        p.sum2 += d * d;
      }
      part[size_t(c)] = p;
    }
  });
  OneSidedDistance r;
  double sum = 0, sum2 = 0;
  for (const Partial& p : part) {
    r.max = std::max(r.max, p.max);
    sum += p.sum;
    sum2 += p.sum2;
  }
  r.samples = uint64_t(n);
  if (n > 0) {
    r.mean = sum / double(n);
    r.rms = std::sqrt(sum2 / double(n));
  }
  return r;
}

MeshDistance mesh_distance(const mesh::IndexedMesh& a, const mesh::IndexedMesh& b,
                           const MeshDistanceOptions& opt) {
  AabbTree ta = build_aabb_tree(a), tb = build_aabb_tree(b);
  if (ta.num_triangles() == 0 || tb.num_triangles() == 0)
    fail("mesh distance: both meshes need triangles");
  MeshDistance d;
  d.a_to_b = one_sided_distance(a, tb, opt);
  MeshDistanceOptions ob = opt;
  ob.seed = opt.seed + 0x9e3779b97f4a7c15ull;
  d.b_to_a = one_sided_distance(b, ta, ob);
  d.hausdorff = std::max(d.a_to_b.max, d.b_to_a.max);
  double n = double(d.a_to_b.samples + d.b_to_a.samples);
  d.rms = n > 0 ? std::sqrt((d.a_to_b.rms * d.a_to_b.rms * double(d.a_to_b.samples) +
                             d.b_to_a.rms * d.b_to_a.rms * double(d.b_to_a.samples)) / n)
                : 0;
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const glm::vec3& p : a.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  d.diagonal = a.positions.empty() ? 0.0 : glm::length(glm::dvec3(hi) - glm::dvec3(lo));
  return d;
}

}  // namespace cgpipe::geometry
