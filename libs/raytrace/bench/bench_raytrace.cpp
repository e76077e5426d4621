// Ray tracing throughput: BVH build time and primary / shadow Mrays/s at 1920x1080 on the
// bunny and on a ~1M-triangle mesh, 1 and 2 threads, against Embree 3 (when found) tracing
// the same rays in the same run (rtcIntersect1 / rtcOccluded1 single rays, rtcIntersect4 for
// 2x2 pixel packets), with the hit agreement printed next to the speed; Embree's rtcBuildBVH
// against build_bvh on the same boxes with the SAH cost of both trees. Best of 3 runs each,
// wall and process CPU time (the machine is shared: CPU time is the fairer comparison).
// Arguments: [--case bunny|sphere-1M] [--threads N] [--no-builder] [--build-only] (the
// builds alone: the builders on the same boxes and TraceScene, best of 7 runs, no rays)
// [--no-embree] (with --build-only: build_bvh alone, for profiling) [--reps N] (best of N)
// [--interleaved] (single-ray primary rays alone, the two tracers alternating band by band;
// no builder rows).
#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstring>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <new>
#include <string>
#include <vector>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/raytrace/trace_scene.hpp"
#include "cgpipe/scene/primitives.hpp"
#include "cgpipe/scene/scene_loader.hpp"

static_assert(offsetof(cgpipe::raytrace::Hit, tangent) + sizeof(glm::vec4) - offsetof(cgpipe::raytrace::Hit, point) ==
              18 * sizeof(float));  // the fields compared by memcmp below

#ifdef CGPIPE_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

using namespace cgpipe;
using namespace cgpipe::raytrace;

namespace {

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kW = 1920, kH = 1080;
constexpr int kReps = 3;  // the machine is shared: the best of kReps runs

double cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

struct Ms {
  double wall = 0, cpu = 0;  // best of kReps each
};

int g_reps = kReps;

template <class F>
Ms best_of(F&& f) {
  Ms best{1e300, 1e300};
  for (int i = 0; i < g_reps; ++i) {
    const double t0 = now_ms(), c0 = cpu_ms();
    f();
    best.wall = std::min(best.wall, now_ms() - t0);
    best.cpu = std::min(best.cpu, cpu_ms() - c0);
  }
  return best;
}

struct Case {
  std::string name;
  scene::Scene scene;
  glm::vec3 light;
};

struct Timing {
  double build_ms = 0;
  Ms primary_ms, shadow_ms, packet_ms;
  int64_t packet_differ = 0;  // packet hits that differ from the single-ray ones (t, or any Hit field)
  int64_t hits = 0, shadow_rays = 0, occluded = 0;
  std::vector<float> t;  // per primary ray (inf = miss)
};

// The SAH cost of a binary tree in one formula for both builders: traversal 1 per interior
// node, 1 per block of 4 primitives in a leaf, weighted by area / root area.
constexpr int kBlock = 4;
double half_area(glm::vec3 lo, glm::vec3 hi) {
  const glm::dvec3 d = glm::dvec3(hi) - glm::dvec3(lo);
  return d.x * d.y + d.y * d.z + d.z * d.x;
}
double blocks(uint32_t n) { return double((n + kBlock - 1) / kBlock); }

double sah_cost(const Bvh& b) {
  double cost = 0;
  for (const BvhNode& n : b.nodes) cost += half_area(n.min, n.max) * (n.leaf() ? blocks(n.count) : 1.0);
  return cost / half_area(b.nodes[0].min, b.nodes[0].max);
}

std::vector<Bbox3f> triangle_boxes(const Case& c) {
  std::vector<Bbox3f> boxes;
  for (const scene::Object& o : c.scene.objects) {
    const mesh::IndexedMesh& m = o.mesh;
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
      auto fv = m.face(mesh::FaceHandle(f));
      for (size_t j = 1; j + 1 < fv.size(); ++j) {
        Bbox3f b;
        for (uint32_t v : {fv[0], fv[j], fv[j + 1]}) b.expand(glm::vec3(o.world_from_object * glm::vec4(m.positions[v], 1.0f)));
        boxes.push_back(b);
      }
    }
  }
  return boxes;
}

struct BuildOnly {
  double ms = 0, cpu = 0, sah = 0;
  uint64_t hash = 0;  // FNV-1a of the tree's nodes and order (ours): equal trees, equal hashes
};

uint64_t fnv1a(const void* p, size_t n, uint64_t h = 14695981039346656037ull) {
  for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ull;
  return h;
}

BuildOnly build_cgpipe(const std::vector<Bbox3f>& boxes) {
  BuildOnly r;
  Bvh b;
  const Ms t = best_of([&] { b = build_bvh(boxes); });
  r.ms = t.wall, r.cpu = t.cpu;
  r.sah = sah_cost(b);
  r.hash = fnv1a(b.order.data(), b.order.size() * sizeof(uint32_t), fnv1a(b.nodes.data(), b.nodes.size() * sizeof(BvhNode)));
  return r;
}

// Single-ray primary rays of image rows [row0, row1), `grain` rows a task: t[pixel] = the
// nearest hit's distance (left as it was on a miss).
void cgpipe_primary(const TraceScene& ts, const std::vector<Ray>& rays, int64_t row0, int64_t row1, int64_t grain,
                    std::vector<float>& t) {
  parallel_for(row1 - row0, grain, [&](int64_t a, int64_t b) {
    for (int64_t i = (row0 + a) * kW; i < (row0 + b) * kW; ++i) {
      Hit h;
      if (ts.intersect(rays[size_t(i)], kInf, h)) t[size_t(i)] = h.t;
    }
  });
}

Timing run_cgpipe(const Case& c, const std::vector<Ray>& rays) {
  Timing r;
  double t0 = now_ms();
  TraceScene ts(c.scene);
  r.build_ms = now_ms() - t0;
  r.t.assign(rays.size(), kInf);
  std::vector<Ray> shadow(rays.size());
  std::vector<float> shadow_tmax(rays.size(), -1);
  r.primary_ms = best_of([&] { cgpipe_primary(ts, rays, 0, kH, 8, r.t); });
  // Primary rays again as 2x2 pixel packets (intersect4).
  std::vector<float> t4(rays.size(), kInf);
  r.packet_ms = best_of([&] {
    parallel_for(kH / 2, 4, [&](int64_t y0, int64_t y1) {
      for (int64_t y = 2 * y0; y < 2 * y1; y += 2)
        for (int64_t x = 0; x < kW; x += 2) {
          const size_t idx[4] = {size_t(y * kW + x), size_t(y * kW + x + 1), size_t((y + 1) * kW + x),
                                 size_t((y + 1) * kW + x + 1)};
          const Ray q[4] = {rays[idx[0]], rays[idx[1]], rays[idx[2]], rays[idx[3]]};
          Hit h[4];
          bool f[4];
          ts.intersect4(q, kInf, h, f);
          for (int k = 0; k < 4; ++k) t4[idx[k]] = f[k] ? h[k].t : kInf;
        }
    });
  });
  for (size_t i = 0; i < rays.size(); ++i) r.packet_differ += !(t4[i] == r.t[i]);
  // Untimed: every Hit field of the packets, bit for bit against the single rays' (rays whose t
  // already differs are counted once).
  std::vector<int64_t> field_differ(size_t(kH / 2), 0);
  parallel_for(kH / 2, 4, [&](int64_t y0, int64_t y1) {
    for (int64_t y = 2 * y0; y < 2 * y1; y += 2)
      for (int64_t x = 0; x < kW; x += 2) {
        const size_t idx[4] = {size_t(y * kW + x), size_t(y * kW + x + 1), size_t((y + 1) * kW + x),
                               size_t((y + 1) * kW + x + 1)};
        const Ray q[4] = {rays[idx[0]], rays[idx[1]], rays[idx[2]], rays[idx[3]]};
        Hit h[4];
        bool f[4];
        ts.intersect4(q, kInf, h, f);
        for (int k = 0; k < 4; ++k) {
          Hit s;
          const bool fs = ts.intersect(q[k], kInf, s);
          if (fs != f[k] || !fs || !(h[k].t == s.t)) continue;  // (misses and t counted above)
          const bool same = h[k].object == s.object && h[k].material == s.material &&
                            !std::memcmp(&h[k].point, &s.point, sizeof(float) * 18);  // point .. tangent
          field_differ[size_t(y / 2)] += !same;
        }
      }
  });
  for (int64_t d : field_differ) r.packet_differ += d;
  for (size_t i = 0; i < rays.size(); ++i) {
    if (!std::isfinite(r.t[i])) continue;
    ++r.hits;
    glm::vec3 p = rays[i].origin + r.t[i] * rays[i].direction;
    glm::vec3 d = c.light - p;
    float len = glm::length(d);
    // Offset by a relative epsilon so both tracers see the same rays.
    glm::vec3 o = p + 1e-4f * len * (-rays[i].direction);
    shadow[i] = {o, glm::normalize(c.light - o)};
    shadow_tmax[i] = glm::length(c.light - o);
  }
  std::vector<uint8_t> occ(rays.size(), 0);
  r.shadow_ms = best_of([&] {
    parallel_for(kH, 8, [&](int64_t y0, int64_t y1) {
      std::vector<int> seen;
      seen.reserve(16);
      for (int64_t i = y0 * kW; i < y1 * kW; ++i)
        if (shadow_tmax[size_t(i)] > 0)
          occ[size_t(i)] = ts.transmittance(shadow[size_t(i)], shadow_tmax[size_t(i)], seen) == 0;
    });
  });
  for (size_t i = 0; i < rays.size(); ++i) r.occluded += occ[i], r.shadow_rays += shadow_tmax[i] > 0;
  return r;
}

#ifdef CGPIPE_HAVE_EMBREE
// The case's meshes as Embree triangle geometries (world-space vertices, fans), committed at
// medium quality: the scene build both timings of Embree's side measure.
RTCScene embree_scene(RTCDevice dev, const Case& c) {
  RTCScene sc = rtcNewScene(dev);
  rtcSetSceneBuildQuality(sc, RTC_BUILD_QUALITY_MEDIUM);
  for (const scene::Object& o : c.scene.objects) {
    const mesh::IndexedMesh& m = o.mesh;
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* v = (float*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.num_vertices());
    for (uint32_t i = 0; i < m.num_vertices(); ++i) {
      glm::vec3 p = glm::vec3(o.world_from_object * glm::vec4(m.positions[i], 1.0f));
      v[3 * i] = p.x, v[3 * i + 1] = p.y, v[3 * i + 2] = p.z;
    }
    uint32_t ntri = 0;
    for (uint32_t f = 0; f < m.num_faces(); ++f) ntri += m.face_size(mesh::FaceHandle(f)) - 2;
    unsigned* idx = (unsigned*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), ntri);
    size_t k = 0;
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
      auto fv = m.face(mesh::FaceHandle(f));
      for (size_t j = 1; j + 1 < fv.size(); ++j) idx[k++] = fv[0], idx[k++] = fv[j], idx[k++] = fv[j + 1];
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(sc, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(sc);
  return sc;
}

// cgpipe_primary with rtcIntersect1.
void embree_primary(RTCScene sc, const std::vector<Ray>& rays, int64_t row0, int64_t row1, int64_t grain,
                    std::vector<float>& t) {
  parallel_for(row1 - row0, grain, [&](int64_t a, int64_t b) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int64_t i = (row0 + a) * kW; i < (row0 + b) * kW; ++i) {
      const Ray& ray = rays[size_t(i)];
      RTCRayHit rh{};
      rh.ray.org_x = ray.origin.x, rh.ray.org_y = ray.origin.y, rh.ray.org_z = ray.origin.z;
      rh.ray.dir_x = ray.direction.x, rh.ray.dir_y = ray.direction.y, rh.ray.dir_z = ray.direction.z;
      rh.ray.tnear = 0, rh.ray.tfar = kInf, rh.ray.mask = ~0u;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(sc, &ctx, &rh);
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) t[size_t(i)] = rh.ray.tfar;
    }
  });
}

Timing run_embree(const Case& c, const std::vector<Ray>& rays, int threads, const Timing& ours) {
  Timing r;
  std::string cfg = "threads=" + std::to_string(threads);
  RTCDevice dev = rtcNewDevice(cfg.c_str());
  double t0 = now_ms();
  RTCScene sc = embree_scene(dev, c);
  r.build_ms = now_ms() - t0;
  r.t.assign(rays.size(), kInf);
  r.primary_ms = best_of([&] { embree_primary(sc, rays, 0, kH, 8, r.t); });
  r.packet_ms = best_of([&] {
    parallel_for(kH / 2, 4, [&](int64_t y0, int64_t y1) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      const int valid[4] = {-1, -1, -1, -1};
      for (int64_t y = 2 * y0; y < 2 * y1; y += 2)
        for (int64_t x = 0; x < kW; x += 2) {
          const size_t idx[4] = {size_t(y * kW + x), size_t(y * kW + x + 1), size_t((y + 1) * kW + x),
                                 size_t((y + 1) * kW + x + 1)};
          RTCRayHit4 rh;
          for (int k = 0; k < 4; ++k) {
            const Ray& ray = rays[idx[k]];
            rh.ray.org_x[k] = ray.origin.x, rh.ray.org_y[k] = ray.origin.y, rh.ray.org_z[k] = ray.origin.z;
            rh.ray.dir_x[k] = ray.direction.x, rh.ray.dir_y[k] = ray.direction.y, rh.ray.dir_z[k] = ray.direction.z;
            rh.ray.tnear[k] = 0, rh.ray.tfar[k] = kInf, rh.ray.mask[k] = ~0u, rh.ray.time[k] = 0, rh.ray.flags[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
          }
          rtcIntersect4(valid, sc, &ctx, &rh);
          for (int k = 0; k < 4; ++k)
            if (rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) r.t[idx[k]] = rh.ray.tfar[k];
        }
    });
  });
  std::vector<uint8_t> occ(rays.size(), 0);
  r.shadow_ms = best_of([&] {
  parallel_for(kH, 8, [&](int64_t y0, int64_t y1) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int64_t i = y0 * kW; i < y1 * kW; ++i) {
      if (!std::isfinite(ours.t[size_t(i)])) continue;  // the same shadow rays as ours
      const Ray& ray = rays[size_t(i)];
      glm::vec3 p = ray.origin + ours.t[size_t(i)] * ray.direction;
      float len = glm::length(c.light - p);
      glm::vec3 o = p + 1e-4f * len * (-ray.direction), d = glm::normalize(c.light - o);
      RTCRay sr{};
      sr.org_x = o.x, sr.org_y = o.y, sr.org_z = o.z, sr.dir_x = d.x, sr.dir_y = d.y, sr.dir_z = d.z;
      sr.tnear = 0, sr.tfar = glm::length(c.light - o), sr.mask = ~0u;
      rtcOccluded1(sc, &ctx, &sr);
      occ[size_t(i)] = sr.tfar < 0;
    }
  });
  });
  for (size_t i = 0; i < rays.size(); ++i) r.hits += std::isfinite(r.t[i]), r.occluded += occ[i];
  rtcReleaseScene(sc);
  rtcReleaseDevice(dev);
  return r;
}

// Embree's own binned SAH builder (rtcBuildBVH, the one behind its scenes) on the same boxes
// with the same settings (binary, leaves <= 4, blocks of 4, traversal = intersection = 1),
// into nodes whose SAH cost is computed with our formula.
struct ENode {
  bool leaf = false;
  uint32_t count = 0;
  RTCBounds cb[2]{};
  ENode* kids[2]{};
  glm::vec3 lo{0}, hi{0};  // leaves
};

double enode_cost(const ENode* n, glm::vec3 lo, glm::vec3 hi) {
  if (n->leaf) return half_area(n->lo, n->hi) * blocks(n->count);
  double c = half_area(lo, hi);
  for (int i = 0; i < 2; ++i)
    if (n->kids[i])
      c += enode_cost(n->kids[i], {n->cb[i].lower_x, n->cb[i].lower_y, n->cb[i].lower_z},
                      {n->cb[i].upper_x, n->cb[i].upper_y, n->cb[i].upper_z});
  return c;
}

BuildOnly build_embree(const std::vector<Bbox3f>& boxes, int threads) {
  std::string cfg = "threads=" + std::to_string(threads);
  RTCDevice dev = rtcNewDevice(cfg.c_str());
  RTCBVH bvh = rtcNewBVH(dev);
  std::vector<RTCBuildPrimitive> prims(boxes.size());
  BuildOnly r;
  ENode* root = nullptr;
  const Ms t = best_of([&] {
    for (size_t i = 0; i < boxes.size(); ++i)
      prims[i] = {boxes[i].min.x, boxes[i].min.y, boxes[i].min.z, 0, boxes[i].max.x, boxes[i].max.y, boxes[i].max.z,
                  unsigned(i)};
    RTCBuildArguments a = rtcDefaultBuildArguments();
    a.byteSize = sizeof(a);
    a.buildQuality = RTC_BUILD_QUALITY_MEDIUM;
    a.maxBranchingFactor = 2;
    a.maxDepth = 64;
    a.sahBlockSize = kBlock;
    a.minLeafSize = 1;
    a.maxLeafSize = unsigned(BvhOptions{}.max_leaf_size);
    a.traversalCost = 1;
    a.intersectionCost = 1;
    a.bvh = bvh;
    a.primitives = prims.data();
    a.primitiveCount = prims.size();
    a.primitiveArrayCapacity = prims.size();
    a.createNode = [](RTCThreadLocalAllocator al, unsigned, void*) -> void* {
      return new (rtcThreadLocalAlloc(al, sizeof(ENode), 16)) ENode;
    };
    a.setNodeChildren = [](void* n, void** kids, unsigned count, void*) {
      for (unsigned i = 0; i < count && i < 2; ++i) static_cast<ENode*>(n)->kids[i] = static_cast<ENode*>(kids[i]);
    };
    a.setNodeBounds = [](void* n, const RTCBounds** b, unsigned count, void*) {
      for (unsigned i = 0; i < count && i < 2; ++i) static_cast<ENode*>(n)->cb[i] = *b[i];
    };
    a.createLeaf = [](RTCThreadLocalAllocator al, const RTCBuildPrimitive* p, size_t n, void*) -> void* {
      ENode* e = new (rtcThreadLocalAlloc(al, sizeof(ENode), 16)) ENode;
      e->leaf = true;
      e->count = uint32_t(n);
      Bbox3f b;
      for (size_t i = 0; i < n; ++i) {
        b.expand(glm::vec3(p[i].lower_x, p[i].lower_y, p[i].lower_z));
        b.expand(glm::vec3(p[i].upper_x, p[i].upper_y, p[i].upper_z));
      }
      e->lo = b.min, e->hi = b.max;
      return e;
    };
    root = static_cast<ENode*>(rtcBuildBVH(&a));
  });
  r.ms = t.wall, r.cpu = t.cpu;
  Bbox3f all;
  for (const Bbox3f& b : boxes) all.expand(b);
  r.sah = enode_cost(root, all.min, all.max) / half_area(all.min, all.max);
  rtcReleaseBVH(bvh);
  rtcReleaseDevice(dev);
  return r;
}

// --interleaved: single-ray primary rays, the two tracers alternating band by band (24 rows,
// ~5 ms: the reps of one tracer, then the other's, each warm in its own data as in the
// whole-image runs) so both see the same machine; per band the best of the reps, summed, in
// wall time (a band is ~5 ms: the process CPU time of a second thread still running lags by
// up to a scheduler tick). On a shared VM whose speed drifts between the phases above this is
// the steadier ratio.
void interleaved_primary(const Case& c, const std::vector<Ray>& rays, int threads) {
  const TraceScene ts(c.scene);
  const std::string cfg = "threads=" + std::to_string(threads);
  RTCDevice dev = rtcNewDevice(cfg.c_str());
  RTCScene sc = embree_scene(dev, c);
  constexpr int kBand = 24;
  std::vector<float> ours(rays.size(), kInf), theirs(rays.size(), kInf);
  double sum_ours = 0, sum_theirs = 0;
  for (int y0 = 0; y0 < kH; y0 += kBand) {
    const int y1 = std::min(kH, y0 + kBand);
    double best_ours = 1e300, best_theirs = 1e300;
    for (int rep = 0; rep < g_reps; ++rep) {
      const double t0 = now_ms();
      cgpipe_primary(ts, rays, y0, y1, 1, ours);
      best_ours = std::min(best_ours, now_ms() - t0);
    }
    for (int rep = 0; rep < g_reps; ++rep) {
      const double t0 = now_ms();
      embree_primary(sc, rays, y0, y1, 1, theirs);
      best_theirs = std::min(best_theirs, now_ms() - t0);
    }
    sum_ours += best_ours, sum_theirs += best_theirs;
  }
  int64_t differ = 0;
  for (size_t i = 0; i < rays.size(); ++i)
    differ += std::isfinite(ours[i]) != std::isfinite(theirs[i]) ||
              (std::isfinite(ours[i]) && std::abs(ours[i] - theirs[i]) > 1e-4f * ours[i]);
  const double mr = double(rays.size()) / 1e3;
  std::printf("%s, %d thread(s), interleaved primary (wall time, best of %d per %d-row band): cgpipe %.2f, Embree %.2f "
              "Mrays/s | cgpipe/Embree speed %.3fx | %lld hits differ\n",
              c.name.c_str(), threads, g_reps, kBand, mr / sum_ours, mr / sum_theirs, sum_theirs / sum_ours,
              (long long)differ);
  rtcReleaseScene(sc);
  rtcReleaseDevice(dev);
}

// Embree's whole scene build (embree_scene: buffers filled and committed, as run_embree)
// for --build-only, best of g_reps like TraceScene's.
Ms build_embree_scene(const Case& c, int threads) {
  std::string cfg = "threads=" + std::to_string(threads);
  RTCDevice dev = rtcNewDevice(cfg.c_str());
  const Ms t = best_of([&] { rtcReleaseScene(embree_scene(dev, c)); });
  rtcReleaseDevice(dev);
  return t;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  std::string only;          // --case NAME: that case only
  int only_threads = 0;      // --threads N: that count only
  bool builder = true;       // --no-builder: skip the builder-only comparison
  bool build_only = false;   // --build-only: the builds alone (no rays)
  bool embree = true;        // --no-embree (with --build-only): build_bvh alone
  int reps = 0;              // --reps N: best of N runs (else 3, 7 with --build-only)
  bool interleave = false;   // --interleaved: the primary rays alone, the tracers alternating
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--case") && i + 1 < argc) only = argv[++i];
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) only_threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-builder")) builder = false;
    else if (!std::strcmp(argv[i], "--build-only")) build_only = true, g_reps = 7;
    else if (!std::strcmp(argv[i], "--no-embree")) embree = false;
    else if (!std::strcmp(argv[i], "--interleaved")) interleave = true;
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: %s [--case bunny|sphere-1M] [--threads N] [--no-builder] [--build-only] [--no-embree] [--reps N] [--interleaved]\n", argv[0]);
      return 2;
    }
  }
  if (interleave && build_only) {
    std::fprintf(stderr, "%s: --interleaved traces rays; it does not combine with --build-only\n", argv[0]);
    return 2;
  }
  if (interleave) builder = false;  // the primary rays alone
  if (!embree && !build_only) {
    std::fprintf(stderr, "%s: --no-embree needs --build-only (the ray comparisons print Embree's side)\n", argv[0]);
    return 2;
  }
  if (reps) g_reps = reps;
  std::vector<Case> cases;
  if (only.empty() || only == "bunny") {
    scene::Scene s = scene::scene_from_mesh(std::string(CGPIPE_DATA_DIR) + "/bunny.obj");
    glm::vec3 l = s.lights.size() > 1 ? s.lights[1].position : s.camera.eye + glm::vec3(1, 2, 0);
    if (s.lights.size() > 1 && !s.lights[1].is_positional()) l = s.camera.eye + glm::vec3(1, 3, 1);
    cases.push_back({"bunny", std::move(s), l});
  }
  if (only.empty() || only == "sphere-1M") {
    scene::Scene s;
    scene::Object o;
    o.mesh = scene::tessellate(scene::Sphere{{0, 0, 0}, 1.0f}, 1000);  // ~1M triangles
    s.objects.push_back(std::move(o));
    scene::Object floor;
    floor.mesh = scene::tessellate(scene::Box{{-4, -1.5f, -4}, {4, -1, 4}}, 8);
    s.objects.push_back(std::move(floor));
    s.camera.eye = {0.6f, 0.8f, 3.2f};
    s.camera.target = {0, 0, 0};
    cases.push_back({"sphere-1M", std::move(s), {3, 5, 2}});
  }
  for (Case& c : cases) {
    c.scene.image.width = kW;
    c.scene.image.height = kH;
    std::vector<Ray> rays(size_t(kW) * kH);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) rays[size_t(y) * kW + x] = camera_ray(c.scene.camera, kW, kH, x + 0.5, y + 0.5);
    size_t tris = 0;
    for (const auto& o : c.scene.objects) tris += o.mesh.num_faces();
    for (int threads : {1, 2}) {
      if (only_threads && threads != only_threads) continue;
      ThreadLimit limit(threads);
      if (builder) {
        const std::vector<Bbox3f> boxes = triangle_boxes(c);
        const BuildOnly bo = build_cgpipe(boxes);
        std::printf("%s, %d thread(s), builder only (%zu boxes): cgpipe build_bvh %.3f ms (%.2f Mprims/s, cpu %.3f ms), SAH %.2f "
                    "(tree %016llx)",
                    c.name.c_str(), threads, boxes.size(), bo.ms, double(boxes.size()) / bo.ms / 1e3, bo.cpu, bo.sah,
                    (unsigned long long)bo.hash);
#ifdef CGPIPE_HAVE_EMBREE
        if (build_only && !embree) {
          std::printf("\n");
          continue;
        }
        const BuildOnly be = build_embree(boxes, threads);
        std::printf(" | Embree rtcBuildBVH %.3f ms (cpu %.3f ms), SAH %.2f | cgpipe/Embree speed %.2fx (cpu %.2fx) at %.3fx the SAH cost\n",
                    be.ms, be.cpu, be.sah, be.ms / bo.ms, be.cpu / bo.cpu, bo.sah / be.sah);
#else
        std::printf("\n");
#endif
      }
      if (interleave) {
#ifdef CGPIPE_HAVE_EMBREE
        interleaved_primary(c, rays, threads);
#else
        std::printf("%s: --interleaved needs Embree (not found)\n", c.name.c_str());
#endif
        continue;
      }
      if (build_only) {
        const Ms ts = best_of([&] { TraceScene t(c.scene); });
        std::printf("%s (%zu tris), %d thread(s): TraceScene build %.1f ms (cpu %.1f ms)", c.name.c_str(), tris, threads,
                    ts.wall, ts.cpu);
#ifdef CGPIPE_HAVE_EMBREE
        const Ms es = build_embree_scene(c, threads);
        std::printf(" | Embree scene build %.1f ms (cpu %.1f ms) | cgpipe/Embree speed %.2fx (cpu %.2fx)", es.wall, es.cpu,
                    es.wall / ts.wall, es.cpu / ts.cpu);
#endif
        std::printf("\n");
        continue;
      }
      Timing ours = run_cgpipe(c, rays);
      const double mr = double(rays.size()) / 1e3, ms = double(ours.shadow_rays) / 1e3;
      std::printf("%s (%zu tris), %d thread(s): cgpipe build %.1f ms (%.2f Mprims/s), primary %.2f Mrays/s, 2x2 packets "
                  "%.2f Mrays/s (%lld hits differ from single rays), shadow %.2f Mrays/s",
                  c.name.c_str(), tris, threads, ours.build_ms, tris / ours.build_ms / 1e3, mr / ours.primary_ms.wall,
                  mr / ours.packet_ms.wall, (long long)ours.packet_differ, ms / ours.shadow_ms.wall);
#ifdef CGPIPE_HAVE_EMBREE
      Timing em = run_embree(c, rays, threads, ours);
      int64_t differ = 0, occ_differ = 0;
      for (size_t i = 0; i < rays.size(); ++i)
        differ += std::isfinite(ours.t[i]) != std::isfinite(em.t[i]) ||
                  (std::isfinite(ours.t[i]) && std::abs(ours.t[i] - em.t[i]) > 1e-4f * ours.t[i]);
      occ_differ = std::abs(ours.occluded - em.occluded);
      std::printf(" | Embree build %.1f ms, primary %.2f, 2x2 packets %.2f, shadow %.2f Mrays/s | ratios (cgpipe/Embree "
                  "speed): build %.2fx, primary %.2fx, packets %.2fx, shadow %.2fx | CPU-time ratios: primary %.2fx, "
                  "packets %.2fx, shadow %.2fx | %lld primary hits differ, occluded %lld vs %lld (diff %lld)\n",
                  em.build_ms, mr / em.primary_ms.wall, mr / em.packet_ms.wall, ms / em.shadow_ms.wall,
                  em.build_ms / ours.build_ms, em.primary_ms.wall / ours.primary_ms.wall,
                  em.packet_ms.wall / ours.packet_ms.wall, em.shadow_ms.wall / ours.shadow_ms.wall,
                  em.primary_ms.cpu / ours.primary_ms.cpu, em.packet_ms.cpu / ours.packet_ms.cpu,
                  em.shadow_ms.cpu / ours.shadow_ms.cpu, (long long)differ, (long long)ours.occluded,
                  (long long)em.occluded, (long long)occ_differ);
#else
      std::printf(" (Embree not found)\n");
#endif
    }
  }
  return 0;
}
