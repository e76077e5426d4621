// Garland-Heckbert edge collapse. Flat per-vertex quadric array; every candidate is
// re-evaluated from the current mesh when its turn comes (so validity is never stale) and
// checked for the link condition, the allowed direction (boundary / seam rules) and the normals
// of the faces that move. Two orders: by default passes of independent collapses, tile by tile
// along the mesh (run_batched); with SimplifyOptions::sequential always the cheapest collapse,
// from an addressable min-heap of (cost, edge) keys holding each edge once
// (simplify_edge_queue.hpp). (Lazy key refreshing in the heap -- re-evaluating only popped
// edges -- was measured: 12% fewer instructions but 30% more L1 misses from the extra pops, no
// gain in simulated cycles; not taken.) The quadrics and costs are computed in parallel, each
// written by its own index in a fixed summation order, so the output is the same for any
// thread count. Nothing is allocated per collapse.
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/geometry/quadric.hpp"
#include "simplify_edge_queue.hpp"
#include "simplify_link.hpp"
#include "simplify_support.hpp"

namespace cgpipe::geometry::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The direction half of triangle_ok (simplify.cpp): n (|n|² = n2) is within acos(min_cos) of
// reference, or reference is zero.
inline bool turns_at_most(const glm::dvec3& n, double n2, const glm::dvec3& reference, double min_cos) {
  double r2 = glm::dot(reference, reference);
  if (r2 == 0) return true;
  double d = glm::dot(n, reference);
  return d > 0 && d * d >= min_cos * min_cos * n2 * r2;
}

// What a run of collapses changed in the totals (faces, steps, largest error, deleted
// elements), kept apart so that collapses on disjoint parts of the mesh can run concurrently
// and be added in afterwards.
struct StepTally {
  uint32_t faces_removed = 0, steps = 0;
  double error = 0;
  HalfEdgeMesh::DeletedCounts deleted;
};

struct Candidate {
  HalfedgeHandle h;  // collapse from_vertex(h) into to_vertex(h)
  glm::dvec3 p{0.0};
  Quadric q;
  double cost = 0;
};

class QemDecimator {
 public:
  QemDecimator(DecimationMesh& dm, const SimplifyOptions& opt, PhaseTimer& phases)
      : dm_(dm), m_(dm.mesh), opt_(opt), phases_(phases),
        min_cos_(std::cos(opt.max_normal_change_deg * kPi / 180.0)), link_(m_.vertices_size()),
        link1_(m_.vertices_size()) {}

  SimplifyResult run(uint32_t target);

 private:
  void run_sequential(uint32_t target, SimplifyResult& result);
  void run_batched(uint32_t target, SimplifyResult& result);
  void heap_loop(uint32_t target, SimplifyResult& result);  // the sequential loop on heap_
  // Evaluates edge e against the current mesh and checks the collapse as both orders do: the
  // error bound, the target (the faces it removes), the link condition and the moved faces'
  // normals. On true, c is the collapse, err its error and removed its face count.
  // faces: the face count to check the target against; link: the tags to use.
  bool admissible(mesh::EdgeHandle e, uint32_t target, uint32_t faces, LinkTest& link, Candidate& c,
                  double& err, uint32_t& removed);
  // Performs the checked collapse c (error err, removing `removed` faces); to_vertex(c.h) stays.
  void collapse(const Candidate& c, double err, uint32_t removed, StepTally& tally);
  // After m_.collapse(c.h): the kept vertex v1 takes c's position and quadric; the counts.
  void settle(VertexHandle v1, const Candidate& c, double err, uint32_t removed, StepTally& tally);
  // Adds a tally into the totals and clears it.
  void add(StepTally& tally, SimplifyResult& result);
  glm::dvec3 pos(VertexHandle v) const { return glm::dvec3(m_.position(v)); }
  void init_quadrics();
  void add_constraint(HalfedgeHandle h, FaceHandle f);
  bool can_remove(HalfedgeHandle h) const;  // from_vertex(h) may go into to_vertex(h)
  bool evaluate(mesh::EdgeHandle e, Candidate& c) const;
  bool normals_ok(HalfedgeHandle h, const glm::dvec3& p) const;
  bool normals_ok_around(VertexHandle v, FaceHandle skip0, FaceHandle skip1,
                         const glm::dvec3& p, const glm::dvec3& region) const;
  void carry_attributes(HalfedgeHandle h, const glm::dvec3& p);

  DecimationMesh& dm_;
  HalfEdgeMesh& m_;
  const SimplifyOptions& opt_;
  PhaseTimer& phases_;
  double min_cos_;
  UninitializedArray<Quadric> quadrics_;  // every vertex's written by init_quadrics
  EdgeQueue heap_;
  LinkTest link_;  // the link condition by vertex tags (simplify_link.hpp)
  LinkTest link1_;  // the second side's, while the two sides of a pass run concurrently
  // Keys of the edges re-queued after a collapse; kDrop | edge: the edge leaves the queue (no
  // real key has the cost bits all set: that pattern is a NaN).
  static constexpr uint64_t kDrop = 0xffffffff00000000ull;
  std::vector<uint64_t> requeue_;
};

void QemDecimator::add_constraint(HalfedgeHandle h, FaceHandle f) {
  // The plane through edge h, perpendicular to face f.
  glm::dvec3 a = pos(m_.from_vertex(h)), b = pos(m_.to_vertex(h));
  HalfedgeHandle fh = m_.halfedge(f);
  glm::dvec3 p0 = pos(m_.to_vertex(fh)), p1 = pos(m_.to_vertex(m_.next(fh))),
             p2 = pos(m_.to_vertex(m_.next(m_.next(fh))));
  glm::dvec3 n = area_vector(p0, p1, p2);
  glm::dvec3 m = glm::cross(b - a, n);
  double len = glm::length(m);
  if (!(len > 0)) return;
  m /= len;
  double w = opt_.boundary_weight * glm::dot(b - a, b - a);
  Quadric q = Quadric::from_point_normal(a, m, w);
  q.weight = 0;  // constraints do not count as surface area
  quadrics_[m_.from_vertex(h).idx] += q;
  quadrics_[m_.to_vertex(h).idx] += q;
}

void QemDecimator::init_quadrics() {
  quadrics_.reset(m_.vertices_size());
  // Each face's plane once (unit normal, offset through its first corner, weight its area;
  // weight 0 marks a face without a plane), then each vertex sums the plane quadrics of its
  // faces in its own fan order, so every sum is formed the same way whatever the thread count.
  struct Plane {
    glm::dvec3 n;
    double d, w;
  };
  UninitializedArray<Plane> planes;
  planes.reset(m_.faces_size());
  parallel_for(m_.faces_size(), 8192, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      FaceHandle f{uint32_t(i)};
      Plane& pl = planes[size_t(i)];
      pl.w = 0;
      if (m_.is_deleted(f)) continue;
      glm::dvec3 n = dm_.input_face_area[f.idx];
      double len = glm::length(n);
      if (!(len > 0)) continue;
      glm::dvec3 a = pos(m_.to_vertex(m_.halfedge(f)));
      pl.n = n / len;
      pl.d = -(pl.n.x * a.x + pl.n.y * a.y + pl.n.z * a.z);  // as Quadric::from_point_normal
      pl.w = 0.5 * len;
    }
  });
  parallel_for(m_.vertices_size(), 4096, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      VertexHandle v{uint32_t(i)};
      Quadric sum;  // zero for a deleted or isolated vertex
      if (!m_.is_deleted(v) && !m_.is_isolated(v))
        for (HalfedgeHandle g : m_.outgoing_halfedges(v)) {
          FaceHandle f = m_.face(g);
          if (!f.valid()) continue;
          const Plane& pl = planes[f.idx];
          if (pl.w > 0) sum += Quadric::from_plane(pl.n, pl.d, pl.w);
        }
      quadrics_[v.idx] = sum;
    }
  });
  dm_.input_face_area.reset(0);  // not needed after this
  // The boundary and seam edges' constraint planes: listed in parallel over fixed chunks of
  // the edges, added in edge order (the sums of one loop over the edges).
  constexpr uint32_t kChunk = 1u << 16;
  const uint32_t edges = m_.edges_size(), chunks = (edges + kChunk - 1) / kChunk;
  std::vector<std::vector<HalfedgeHandle>> constrained(chunks);
  parallel_for(chunks, 1, [&](int64_t b, int64_t e) {
    for (int64_t k = b; k < e; ++k)
      for (uint32_t i = uint32_t(k) * kChunk, end = std::min(edges, i + kChunk); i < end; ++i) {
        const mesh::EdgeHandle edge(i);
        if (m_.is_deleted(edge)) continue;
        HalfedgeHandle h0 = HalfEdgeMesh::halfedge(edge, 0), h1 = HalfEdgeMesh::halfedge(edge, 1);
        std::vector<HalfedgeHandle>& out = constrained[size_t(k)];
        if (m_.is_boundary(h0))
          out.push_back(h1);
        else if (m_.is_boundary(h1))
          out.push_back(h0);
        else if (dm_.is_seam_edge(h0))
          out.push_back(h0), out.push_back(h1);
      }
  });
  for (const std::vector<HalfedgeHandle>& list : constrained)
    for (HalfedgeHandle h : list) add_constraint(h, m_.face(h));
}

inline bool QemDecimator::can_remove(HalfedgeHandle h) const {
  VertexKind k0 = dm_.kind[m_.from_vertex(h).idx], k1 = dm_.kind[m_.to_vertex(h).idx];
  switch (k0) {
    case VertexKind::Interior: return true;
    case VertexKind::Boundary:
      return m_.is_boundary(m_.edge(h)) && (k1 == VertexKind::Boundary || k1 == VertexKind::Locked);
    case VertexKind::Seam:
      return (k1 == VertexKind::Seam || k1 == VertexKind::Locked) && dm_.is_seam_edge(h);
    case VertexKind::Locked: return false;
  }
  return false;
}

bool QemDecimator::evaluate(mesh::EdgeHandle e, Candidate& c) const {
  HalfedgeHandle h0 = HalfEdgeMesh::halfedge(e, 0), h1 = HalfEdgeMesh::halfedge(e, 1);
  bool ok0 = can_remove(h0), ok1 = can_remove(h1);  // h0: a -> b removes a
  if (!ok0 && !ok1) return false;
  VertexHandle a = m_.from_vertex(h0), b = m_.to_vertex(h0);
  glm::dvec3 pa = pos(a), pb = pos(b);
  c.q = quadrics_[a.idx] + quadrics_[b.idx];
  // One direction only: the kept end is locked, or on a boundary / seam that the edge leaves
  // (an interior vertex going into it); it stays where it is, so a boundary or seam vertex
  // only ever moves along its own boundary or seam (and its attributes stay exact).
  if (ok0 && !ok1) {
    c.p = pb;
  } else if (ok1 && !ok0) {
    c.p = pa;
  } else {
    glm::dvec3 mid = 0.5 * (pa + pb);
    c.p = minimize(c.q, mid).point;
    double len2 = glm::dot(pb - pa, pb - pa);
    glm::dvec3 d = c.p - mid;
    if (!(glm::dot(d, d) <= 4 * len2)) {
      // Ill-posed far minimum (or NaN): the best of the endpoints and the midpoint.
      double ea = c.q.evaluate(pa), eb = c.q.evaluate(pb), em = c.q.evaluate(mid);
      c.p = em <= ea && em <= eb ? mid : ea <= eb ? pa : pb;
    }
  }
  if (ok0 && ok1)  // keep the endpoint nearer the new position
    c.h = glm::dot(c.p - pa, c.p - pa) < glm::dot(c.p - pb, c.p - pb) ? h1 : h0;
  else
    c.h = ok0 ? h0 : h1;
  c.cost = c.q.evaluate(c.p);
  return true;
}

bool QemDecimator::normals_ok_around(VertexHandle v, FaceHandle skip0, FaceHandle skip1,
                                     const glm::dvec3& p, const glm::dvec3& region) const {
  // The fan walked counter-clockwise (as outgoing_halfedges): the triangle of outgoing g is
  // (v, to_vertex(g), to_vertex(next(g))), and to_vertex(next(g)) is the next outgoing
  // half-edge's to_vertex, so each ring vertex's index, position and region normal are loaded
  // once and carried to the next face (instead of next(g) and its vertex's data read again).
  const glm::dvec3 pv = pos(v);
  const HalfedgeHandle start = m_.halfedge(v);
  HalfedgeHandle g = start;
  glm::dvec3 b = pos(m_.to_vertex(g)), rb(dm_.region_normal[m_.to_vertex(g).idx]);
  do {
    const HalfedgeHandle gn = m_.ccw_rotated(g);
    const VertexHandle vc = m_.to_vertex(gn);
    const glm::dvec3 c = pos(vc), rc(dm_.region_normal[vc.idx]);
    const FaceHandle f = m_.face(g);
    if (f.valid() && f != skip0 && f != skip1) {
      glm::dvec3 n_old = area_vector(pv, b, c);
      // triangle_ok(p, b, c, n_old, min_cos_) and region_ok against the merged region's
      // normal, with the new triangle's normal and area test shared (same arithmetic, done
      // once).
      glm::dvec3 n = area_vector(p, b, c);
      double n2 = glm::dot(n, n);
      double longest = std::max({glm::dot(b - p, b - p), glm::dot(c - b, c - b), glm::dot(p - c, p - c)});
      if (!(n2 > 1e-10 * longest * longest)) return false;
      if (!turns_at_most(n, n2, n_old, min_cos_)) return false;
      if (!region_ok(n, region + rb + rc)) return false;
    }
    g = gn;
    b = c;
    rb = rc;
  } while (g != start);
  return true;
}

bool QemDecimator::normals_ok(HalfedgeHandle h, const glm::dvec3& p) const {
  FaceHandle f0 = m_.face(h), f1 = m_.face(HalfEdgeMesh::twin(h));
  VertexHandle v0 = m_.from_vertex(h), v1 = m_.to_vertex(h);
  glm::dvec3 region = glm::dvec3(dm_.region_normal[v0.idx]) + glm::dvec3(dm_.region_normal[v1.idx]);
  return normals_ok_around(v0, f0, f1, p, region) && normals_ok_around(v1, f0, f1, p, region);
}

void QemDecimator::carry_attributes(HalfedgeHandle h, const glm::dvec3& p) {
  VertexHandle v0 = m_.from_vertex(h), v1 = m_.to_vertex(h);
  glm::dvec3 x0 = pos(v0), x1 = pos(v1);
  double len2 = glm::dot(x0 - x1, x0 - x1);
  float t = len2 > 0 ? float(std::clamp(glm::dot(p - x1, x0 - x1) / len2, 0.0, 1.0)) : 0.0f;
  dm_.lerp_vertex(v1, v0, t);
  if (!dm_.has_corner_attributes()) return;
  // Per side s of the edge: v1's value U_s, v0's value X_s, the new value N_s.
  CornerValue u[2], x[2], n[2];
  int sides = 0;
  HalfedgeHandle o = HalfEdgeMesh::twin(h);
  if (!m_.is_boundary(h)) {
    u[sides] = dm_.corner(h);
    x[sides] = dm_.corner(m_.prev(h));
    ++sides;
  }
  if (!m_.is_boundary(o)) {
    u[sides] = dm_.corner(m_.prev(o));
    x[sides] = dm_.corner(o);
    ++sides;
  }
  for (int s = 0; s < sides; ++s) n[s] = dm_.lerp(u[s], x[s], t);
  auto update = [&](VertexHandle v, const CornerValue* match) {
    for (HalfedgeHandle g : m_.outgoing_halfedges(v)) {
      if (m_.is_boundary(g)) continue;
      HalfedgeHandle corner = m_.prev(g);
      CornerValue cur = dm_.corner(corner);
      for (int s = 0; s < sides; ++s)
        if (dm_.same(cur, match[s])) {
          dm_.set_corner(corner, n[s]);
          break;
        }
    }
  };
  update(v1, u);
  update(v0, x);
}

SimplifyResult QemDecimator::run(uint32_t target) {
  SimplifyResult result;
  init_quadrics();
  phases_.mark("quadrics");
  if (opt_.sequential)
    run_sequential(target, result);
  else
    run_batched(target, result);
  return result;
}

bool QemDecimator::admissible(mesh::EdgeHandle e, uint32_t target, uint32_t faces, LinkTest& link,
                              Candidate& c, double& err, uint32_t& removed) {
  if (!evaluate(e, c)) return false;
  err = c.q.weight > 0 ? std::sqrt(c.cost / c.q.weight) : std::sqrt(c.cost);
  if (!(err <= opt_.max_error)) return false;
  removed = (m_.is_boundary(c.h) ? 0u : 1u) + (m_.is_boundary(HalfEdgeMesh::twin(c.h)) ? 0u : 1u);
  return faces - removed >= target && link.ok(m_, c.h) && normals_ok(c.h, c.p);
}

void QemDecimator::collapse(const Candidate& c, double err, uint32_t removed,
                            StepTally& tally) {
  VertexHandle v1 = m_.to_vertex(c.h);
  dm_.region_normal[v1.idx] += dm_.region_normal[m_.from_vertex(c.h).idx];
  carry_attributes(c.h, c.p);
  m_.collapse(c.h, tally.deleted);
  settle(v1, c, err, removed, tally);
  if (dm_.kinds_follow_rings())
    for (VertexHandle w : m_.vertices(v1)) dm_.classify(w);
}

void QemDecimator::settle(VertexHandle v1, const Candidate& c, double err, uint32_t removed,
                          StepTally& tally) {
  m_.position(v1) = glm::vec3(c.p);
  quadrics_[v1.idx] = c.q;
  tally.faces_removed += removed;
  ++tally.steps;
  tally.error = std::max(tally.error, err);
  dm_.classify(v1);
}

void QemDecimator::add(StepTally& tally, SimplifyResult& result) {
  dm_.faces -= tally.faces_removed;
  result.steps += tally.steps;
  result.error = std::max(result.error, tally.error);
  m_.add_deleted(tally.deleted);
  tally = StepTally{};
}

// Collapses in passes (after meshoptimizer's simplifier, Kapoulkine, which sorts candidate
// collapses and performs a batch of independent ones per pass), with the checks and placement
// of the sequential loop. Every queued edge keeps its current key. A pass takes the cheapest
// kBatchFraction of them (a threshold from a histogram of the keys' top 16 bits: exponent and
// 7 mantissa bits of the cost) and collapses them tile by tile in edge order -- edges are
// numbered along the input's spatial order (spatial_order in simplify.cpp), so a tile of
// 2^kTileShift edges is one neighbourhood -- and in key order within a tile. Each one is
// re-evaluated and checked against the current mesh exactly as a popped edge is, but an edge
// with an end that an earlier collapse of the pass kept is skipped: its cost changed, so it
// waits for the next pass, which first re-evaluates every edge around the pass's kept vertices
// (in parallel, each by its own index). An edge that fails a check leaves the queue until a
// collapse next to it re-queues it, as in the sequential loop. Cost order alone (one sort per
// pass) gives the same error but jumps about the mesh: 3.5x the time of the collapses
// themselves on a 1M-triangle mesh, all cache misses; the tiles keep the error and walk the
// mesh once per pass. Once fewer than kSequentialBelow edges are left (the mesh fits in the
// caches, where the heap costs little, but it runs on one thread while the passes run on two),
// the sequential loop takes over from the current keys, so small meshes and the last steps
// of large ones go exactly in cost order. The passes and
// that switch depend on the mesh alone, not on the target, which only stops them (and, one
// face short of it, leaves only boundary edges, as the sequential loop does): a smaller target
// continues the same sequence (the error is monotone in the target), and the result is the
// same for any thread count.
//
// Within a pass the two halves of the vertex numbering (two halves of the surface) collapse
// concurrently: each takes, in batch order, the candidates whose ends are both safe on its
// side (see `split` below: their collapses touch nothing the other side's do), and then the
// candidates next to the split follow one at a time in batch order. That is the batch order
// but for those few (near the split: 2-3% of the batch entries on the 1M benchmarks), and it
// does not depend on the threads. The order of the safe ones is fixed too (by rank within their
// side, the sides alternating), so the target only stops it: a pass that may reach the target
// runs the two sides concurrently in rounds that cannot reach it (each of n entries removes at
// most 2 faces), the last few entries one at a time. The collapses for a target are thus the
// first ones of the sequence a smaller target runs, and the error stays monotone.
void QemDecimator::run_batched(uint32_t target, SimplifyResult& result) {
  constexpr uint64_t kNone = ~uint64_t(0);
  constexpr double kBatchFraction = 0.2;
  constexpr int kTileShift = 10;  // 1024 edges: ~340 vertices, their quadrics ~30 KB (in L1/L2)
  // Below this many edges the rest goes one collapse at a time (2^16 before: its heap loop was
  // ~75 ms of one thread on the 1M benchmarks at 1%, see DECISIONS).
  constexpr size_t kSequentialBelow = size_t(1) << 14;
  uint32_t edges = m_.edges_size(), vertices = m_.vertices_size();
  UninitializedArray<uint64_t> keys;  // every edge's written by the first evaluation below
  keys.reset(edges);
  ArrayVector<uint8_t> is_dirty(edges, 0);
  // Within one face of the target only a boundary edge (one face) may still go.
  auto last_face = [&] { return dm_.faces - target < 2; };
  auto evaluate_into = [&](const uint32_t* list, int64_t begin, int64_t end) {
    Candidate c;
    bool boundary_only = last_face();
    for (int64_t i = begin; i < end; ++i) {
      mesh::EdgeHandle e(list ? list[i] : uint32_t(i));
      bool ok = !m_.is_deleted(e) && (!boundary_only || m_.is_boundary(e)) && evaluate(e, c);
      keys[e.idx] = ok ? EdgeQueue::key(c.cost, e.idx) : kNone;
      if (list) is_dirty[e.idx] = 0;  // each listed once
    }
  };
  parallel_for(edges, 8192, [&](int64_t b, int64_t e) { evaluate_into(nullptr, b, e); });
  phases_.mark("first costs");
  // The dirty edges, each once. The live list (the edges not deleted, ascending) in kScanParts
  // fixed parts of the edge numbering (the same for any thread count), each compacted in place
  // by each pass's scan: part p's entries are live[parts[p].begin, + parts[p].kept). Each part
  // counts its keys' top 16 bits in its own histogram (counts add up the same in any order)
  // and, after the threshold, lists its batch entries (the first part straight into the
  // batch); the lists are joined in part order, so the batch keeps edge order. Nothing moves
  // across parts: at one thread this costs only the second histogram and the copy.
  std::vector<uint32_t> dirty;
  ArrayVector<uint32_t> kept_at(vertices, 0);
  UninitializedArray<uint32_t> live;
  live.reset(edges);
  parallel_for(edges, 1 << 16, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) live[size_t(i)] = uint32_t(i);
  });
  constexpr int kScanParts = 2;
  constexpr size_t kBins = size_t(1) << 16;
  std::vector<uint32_t> histograms(kScanParts * kBins);
  struct ScanPart {
    size_t begin = 0, kept = 0;
    uint64_t queued = 0;
    std::vector<uint64_t> batch;
  };
  ScanPart parts[kScanParts];
  for (int p = 0; p < kScanParts; ++p) {
    parts[p].begin = size_t(edges) * size_t(p) / kScanParts;
    parts[p].kept = size_t(edges) * size_t(p + 1) / kScanParts - parts[p].begin;
  }
  std::vector<uint64_t> batch;
  dirty.reserve(edges / 8);
  // The two sides: vertex numbers below and from `split` (the numbering follows a Morton
  // curve, so each side is one half of the surface). A vertex is unsafe in a pass when it is an
  // end of an edge across the split, or a neighbour of one: every vertex within two edges of a
  // safe vertex is on its side. A collapse of an edge whose ends are both safe reads and
  // writes only the ends' one-rings and the edges at the ends; those rings stay within the
  // ends' two-rings of the pass's start (a new neighbour is a vertex kept by an earlier
  // collapse of the pass, which was safe), so it touches its own side alone, away from
  // anything the other side's collapses touch, and the two sides run concurrently with the
  // same outcome in any interleaving. The edges across the split are listed (they change only
  // around the vertices kept by the sequential rest of a pass).
  constexpr uint8_t kUnsafe = 2;
  const uint32_t split = vertices / 2;
  auto side_of = [split](VertexHandle v) { return uint8_t(v.idx >= split ? 1 : 0); };
  struct SideWork {
    StepTally tally;
    std::vector<uint32_t> dirty, kept;  // kept: the vertices it kept, if track_kept
    LinkTest* link;
    bool track_kept;
  };
  SideWork work[3] = {{{}, {}, {}, &link_, false}, {{}, {}, {}, &link1_, false}, {{}, {}, {}, &link_, true}};
  ArrayVector<uint32_t> unsafe_at(vertices, 0);
  std::vector<uint32_t> crossing;
  ArrayVector<uint8_t> is_crossing(edges, 0);
  std::vector<uint8_t> batch_side;
  for (uint32_t e = 0; e < edges; ++e) {
    HalfedgeHandle h0 = HalfEdgeMesh::halfedge(mesh::EdgeHandle(e), 0);
    if (!m_.is_deleted(mesh::EdgeHandle(e)) && side_of(m_.from_vertex(h0)) != side_of(m_.to_vertex(h0))) {
      is_crossing[e] = 1;
      crossing.push_back(e);
    }
  }
  // Marks the pass's unsafe vertices (dropping listed edges that are gone or no longer cross),
  // then each batch entry's side, kUnsafe when an end is unsafe.
  auto classify_batch = [&](uint32_t pass) {
    size_t n = 0;
    for (uint32_t ce : crossing) {
      HalfedgeHandle h0 = HalfEdgeMesh::halfedge(mesh::EdgeHandle(ce), 0);
      VertexHandle u = m_.from_vertex(h0), w = m_.to_vertex(h0);
      if (m_.is_deleted(mesh::EdgeHandle(ce)) || side_of(u) == side_of(w)) {
        is_crossing[ce] = 0;
        continue;
      }
      crossing[n++] = ce;
      for (VertexHandle x : {u, w}) {
        unsafe_at[x.idx] = pass;
        for (VertexHandle y : m_.vertices(x)) unsafe_at[y.idx] = pass;
      }
    }
    crossing.resize(n);
    batch_side.resize(batch.size());
    parallel_for(int64_t(batch.size()), 1 << 14, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) {
        HalfedgeHandle h0 = HalfEdgeMesh::halfedge(mesh::EdgeHandle(uint32_t(batch[size_t(i)])), 0);
        VertexHandle u = m_.from_vertex(h0), w = m_.to_vertex(h0);
        batch_side[size_t(i)] =
            unsafe_at[u.idx] == pass || unsafe_at[w.idx] == pass ? kUnsafe : side_of(u);
      }
    });
  };
  // One candidate, checked and collapsed against the current mesh (faces: the count to check
  // the target against).
  auto try_candidate = [&](uint64_t k, uint32_t pass, uint32_t faces, SideWork& w) {
    uint32_t ei = uint32_t(k);
    if (keys[ei] != k) return;  // deleted or dropped by this pass
    mesh::EdgeHandle e(ei);
    HalfedgeHandle h0 = HalfEdgeMesh::halfedge(e, 0);
    if (kept_at[m_.from_vertex(h0).idx] == pass || kept_at[m_.to_vertex(h0).idx] == pass)
      return;  // dirty: re-evaluated for the next pass
    Candidate c;
    double err;
    uint32_t removed;
    const bool ok = admissible(e, target, faces, *w.link, c, err, removed);
    keys[ei] = kNone;
    if (!ok) return;
    HalfedgeHandle o = HalfEdgeMesh::twin(c.h);
    mesh::EdgeHandle sides[4] = {m_.edge(m_.next(c.h)), m_.edge(m_.prev(c.h)),
                                 m_.edge(m_.next(o)), m_.edge(m_.prev(o))};
    VertexHandle v1 = m_.to_vertex(c.h);
    collapse(c, err, removed, w.tally);
    for (mesh::EdgeHandle sd : sides)
      if (m_.is_deleted(sd)) keys[sd.idx] = kNone;
    kept_at[v1.idx] = pass;
    if (w.track_kept) w.kept.push_back(v1.idx);
    for (HalfedgeHandle g : m_.outgoing_halfedges(v1)) {
      uint32_t ge = g.idx >> 1;
      if (!is_dirty[ge]) {  // v1's edges are this side's alone
        is_dirty[ge] = 1;
        w.dirty.push_back(ge);
      }
    }
  };
  for (uint32_t pass = 1; dm_.faces > target; ++pass) {
    parallel_for(int64_t(dirty.size()), 2048,
                 [&](int64_t b, int64_t e) { evaluate_into(dirty.data(), b, e); });
    dirty.clear();
    bool boundary_only = last_face();
    parallel_for(kScanParts, 1, [&](int64_t b, int64_t end) {
      for (int64_t p = b; p < end; ++p) {
        ScanPart& part = parts[p];
        uint32_t* histogram = histograms.data() + size_t(p) * kBins;
        std::fill(histogram, histogram + kBins, 0u);
        uint32_t* list = live.data() + part.begin;
        size_t kept = 0;
        uint64_t queued = 0;
        uint64_t* const key = keys.data();
        for (size_t i = 0, n = part.kept; i < n; ++i) {
          uint32_t e = list[i];
          if (m_.is_deleted(mesh::EdgeHandle(e))) continue;
          list[kept++] = e;
          uint64_t& k = key[e];
          if (boundary_only && !m_.is_boundary(mesh::EdgeHandle(e))) k = kNone;
          if (k == kNone) continue;
          ++histogram[k >> 48];
          ++queued;
        }
        part.kept = kept;
        part.queued = queued;
      }
    });
    uint64_t queued = 0;
    size_t kept = 0;
    for (const ScanPart& part : parts) {
      kept += part.kept;
      queued += part.queued;
    }
    if (queued == 0) break;
    if (kept < kSequentialBelow) {
      heap_.resize(edges);
      for (const ScanPart& part : parts)
        for (size_t i = part.begin; i < part.begin + part.kept; ++i)
          if (keys[live[i]] != kNone) heap_.append(keys[live[i]]);
      heap_.heapify();
      phases_.mark("passes");
      heap_loop(target, result);
      phases_.mark("heap loop");
      return;
    }
    uint64_t want = std::max<uint64_t>(1, uint64_t(kBatchFraction * double(queued))), sum = 0;
    uint32_t top = 0;
    auto bin = [&](uint32_t t) {
      uint64_t n = 0;
      for (int p = 0; p < kScanParts; ++p) n += histograms[size_t(p) * kBins + t];
      return n;
    };
    while ((sum += bin(top)) < want) ++top;
    uint64_t limit = (uint64_t(top) + 1) << 48;
    // The batch in edge order (the live list's), then each tile sorted by key: each chunk of
    // the batch sorts the tiles that start in it (keys are distinct: the same order for any
    // thread count).
    parallel_for(kScanParts, 1, [&](int64_t b, int64_t end) {
      for (int64_t p = b; p < end; ++p) {
        ScanPart& part = parts[p];
        std::vector<uint64_t>& out = p == 0 ? batch : part.batch;  // the first part's in place
        out.clear();
        const uint32_t* list = live.data() + part.begin;
        const uint64_t* const key = keys.data();
        for (size_t i = 0, n = part.kept; i < n; ++i)
          if (key[list[i]] < limit) out.push_back(key[list[i]]);
      }
    });
    size_t at = batch.size(), batch_n = at;
    for (int p = 1; p < kScanParts; ++p) batch_n += parts[p].batch.size();
    batch.resize(batch_n);
    for (int p = 1; p < kScanParts; ++p) {
      std::copy(parts[p].batch.begin(), parts[p].batch.end(), batch.begin() + ptrdiff_t(at));
      at += parts[p].batch.size();
    }
    // Each tile sorted by cost, in parallel over fixed chunks of the batch: a chunk takes the
    // tiles that start in it (the first found in a read-only pass, before any sorting, since a
    // tile may run on into the next chunk).
    constexpr size_t kChunk = size_t(1) << 15;
    auto tile_of = [&](size_t i) { return uint32_t(batch[i]) >> kTileShift; };
    const size_t chunks = (batch.size() + kChunk - 1) / kChunk;
    std::vector<size_t> tile_starts(chunks + 1);  // non-decreasing
    parallel_for(int64_t(chunks), 1, [&](int64_t c0, int64_t c1) {
      for (size_t c = size_t(c0); c < size_t(c1); ++c) {
        size_t i = c * kChunk;
        while (i > 0 && i < batch.size() && tile_of(i) == tile_of(i - 1)) ++i;
        tile_starts[c] = i;
      }
    });
    tile_starts[chunks] = batch.size();
    parallel_for(int64_t(chunks), 1, [&](int64_t c0, int64_t c1) {
      for (size_t c = size_t(c0); c < size_t(c1); ++c)
        for (size_t i = tile_starts[c]; i < tile_starts[c + 1];) {
          size_t j = i + 1;
          while (j < batch.size() && tile_of(j) == tile_of(i)) ++j;
          std::sort(batch.begin() + ptrdiff_t(i), batch.begin() + ptrdiff_t(j));
          i = j;
        }
    });
    // The two sides collapse their safe candidates (first vertex's side), each in batch
    // order; then the rest, in batch order, one at a time.
    classify_batch(pass);
    // The safe candidates go in one fixed order: by rank within their side, side 0 first at
    // each rank (s0[0], s1[0], s0[1], s1[1], ..., then the longer side's rest), stopped at the
    // target. Any n of them, the first n0(n) of side 0 and n1(n) of side 1, remove at most 2n
    // faces, so while 2n <= faces - target none of them meets the target and the two sides run
    // those concurrently (a round); the last few (under kMinRound a round) go one at a time.
    // Each side keeps its place in the batch (cursor) across the rounds.
    size_t cursor[2] = {0, 0}, done[2] = {0, 0};
    auto run_side = [&](uint8_t s, size_t upto, uint32_t faces_start) {
      SideWork& w = work[s];
      size_t i = cursor[s], n = done[s];
      for (; i < batch.size() && n < upto; ++i) {
        if (batch_side[i] != s) continue;
        ++n;
        uint32_t faces_now = faces_start - w.tally.faces_removed;
        if (faces_now <= target) break;  // not reached in a round (see above)
        try_candidate(batch[i], pass, faces_now, w);
      }
      cursor[s] = i;
      done[s] = n;
    };
    auto run_both = [&](size_t upto0, size_t upto1) {
      uint32_t faces_start = dm_.faces;
      parallel_for(2, 1, [&](int64_t b, int64_t e) {
        for (int64_t s = b; s < e; ++s) run_side(uint8_t(s), s == 0 ? upto0 : upto1, faces_start);
      });
      add(work[0].tally, result);
      add(work[1].tally, result);
    };
    constexpr size_t kAll = ~size_t(0);
    if (uint64_t(dm_.faces - target) / 2 >= batch.size()) {
      run_both(kAll, kAll);  // the whole batch cannot reach the target
    } else {
      size_t count[2] = {0, 0};
      for (uint8_t bs : batch_side)
        if (bs != kUnsafe) ++count[bs];
      const size_t total = count[0] + count[1], paired = std::min(count[0], count[1]);
      // The first n entries of the order: n0(n) of side 0, n - n0(n) of side 1.
      auto first_of_side0 = [&](size_t n) {
        if (n <= 2 * paired) return (n + 1) / 2;
        return count[0] > count[1] ? n - count[1] : count[0];
      };
      constexpr size_t kMinRound = 64;
      size_t n = 0;
      while (n < total && dm_.faces > target) {
        size_t fit = (dm_.faces - target) / 2;  // entries that cannot reach the target
        if (fit < kMinRound) {  // the rest one at a time, in the order
          for (; n < total && dm_.faces > target; ++n) {
            uint8_t s = first_of_side0(n + 1) > first_of_side0(n) ? 0 : 1;
            run_side(s, done[s] + 1, dm_.faces);
            add(work[s].tally, result);
          }
          break;
        }
        n = std::min(total, n + fit);
        run_both(first_of_side0(n), n - first_of_side0(n));
      }
    }
    SideWork& rest = work[2];
    for (size_t i = 0; i < batch.size(); ++i) {
      if (batch_side[i] != kUnsafe) continue;
      if (dm_.faces <= target) break;
      try_candidate(batch[i], pass, dm_.faces, rest);
      add(rest.tally, result);
    }
    for (SideWork& w : work) {
      dirty.insert(dirty.end(), w.dirty.begin(), w.dirty.end());
      w.dirty.clear();
    }
    // Edges across the split appear only around the vertices the sequential part kept.
    for (uint32_t v : rest.kept)
      for (HalfedgeHandle g : m_.outgoing_halfedges(VertexHandle(v))) {
        uint32_t ge = g.idx >> 1;
        if (!is_crossing[ge] && side_of(m_.from_vertex(g)) != side_of(m_.to_vertex(g))) {
          is_crossing[ge] = 1;
          crossing.push_back(ge);
        }
      }
    rest.kept.clear();
  }
}

void QemDecimator::run_sequential(uint32_t target, SimplifyResult& result) {
  // Initial costs in parallel (evaluate only reads), queued in edge order.
  uint32_t edges = m_.edges_size();
  ArrayVector<uint64_t> keys(edges, ~uint64_t(0));
  parallel_for(edges, 8192, [&](int64_t begin, int64_t end) {
    Candidate c;
    for (int64_t i = begin; i < end; ++i) {
      mesh::EdgeHandle e{uint32_t(i)};
      if (!m_.is_deleted(e) && evaluate(e, c)) keys[size_t(i)] = EdgeQueue::key(c.cost, e.idx);
    }
  });
  heap_.resize(edges);
  for (uint64_t k : keys)
    if (k != ~uint64_t(0)) heap_.append(k);
  ArrayVector<uint64_t>().swap(keys);
  heap_.heapify();
  heap_loop(target, result);
}

void QemDecimator::heap_loop(uint32_t target, SimplifyResult& result) {
  requeue_.reserve(64);
  while (dm_.faces > target && !heap_.empty()) {
    mesh::EdgeHandle e(heap_.pop());
    if (m_.is_deleted(e)) continue;
    Candidate c;
    double err;
    uint32_t removed;
    if (!admissible(e, target, dm_.faces, link_, c, err, removed)) continue;
    VertexHandle v1 = m_.to_vertex(c.h);
    dm_.region_normal[v1.idx] += dm_.region_normal[m_.from_vertex(c.h).idx];
    carry_attributes(c.h, c.p);
    // The collapse merges one side edge into the other in each triangle next to the edge; the
    // merged-away ones leave the queue.
    HalfedgeHandle o = HalfEdgeMesh::twin(c.h);
    mesh::EdgeHandle sides[4] = {m_.edge(m_.next(c.h)), m_.edge(m_.prev(c.h)), m_.edge(m_.next(o)),
                                 m_.edge(m_.prev(o))};
    for (mesh::EdgeHandle s : sides) heap_.prefetch_slot(s.idx);
    StepTally tally;
    m_.collapse(c.h, tally.deleted);
    for (mesh::EdgeHandle s : sides)
      if (m_.is_deleted(s)) heap_.erase(s.idx);
    settle(v1, c, err, removed, tally);
    add(tally, result);
    bool reclassify = dm_.kinds_follow_rings();
    for (VertexHandle w : m_.vertices(v1)) {
      // The pushes below read each neighbour's quadric (88 bytes, scattered): start the loads.
      const char* qw = reinterpret_cast<const char*>(&quadrics_[w.idx]);
      __builtin_prefetch(qw);
      __builtin_prefetch(qw + 64);
      if (reclassify) dm_.classify(w);
    }
    // Re-queue the edges around v1 in three passes, so that the scattered heap slots they
    // occupy are loaded side by side instead of one dependent miss after another: costs (while
    // their slot indices load), then the slots' prefetch, then the heap updates.
    requeue_.clear();
    for (HalfedgeHandle g : m_.outgoing_halfedges(v1)) {
      mesh::EdgeHandle ge = m_.edge(g);
      heap_.prefetch_slot(ge.idx);
      Candidate gc;
      requeue_.push_back(evaluate(ge, gc) ? EdgeQueue::key(gc.cost, ge.idx) : kDrop | ge.idx);
    }
    for (uint64_t k : requeue_) heap_.prefetch_entry(uint32_t(k));
    for (uint64_t k : requeue_) {
      if ((k & kDrop) == kDrop)
        heap_.erase(uint32_t(k));
      else
        heap_.set(k);
    }
  }
}

}  // namespace

SimplifyResult simplify_qem(DecimationMesh& dm, uint32_t target, const SimplifyOptions& opt,
                            PhaseTimer& phases) {
  QemDecimator d(dm, opt, phases);
  return d.run(target);
}

}  // namespace cgpipe::geometry::detail
