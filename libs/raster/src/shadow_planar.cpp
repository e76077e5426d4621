// Planar projected shadows (Blinn 1988, "Me and my (fake) shadow"; Akenine-Möller et al.,
// "Real-Time Rendering" 4th ed., 7.2): every occluder triangle is flattened onto a receiver
// plane by the projection from the light, then drawn through the camera into a per-pixel
// bit mask with a stencil test (only pixels whose visible surface is that receiver) and no
// depth test. See shadows.hpp.
//
// Only the part of an occluder strictly between the light and the plane may cast: the
// triangles are clipped in world space against the plane's half-space on the light's side
// and, for point and spot lights, against the parallel plane through the light (geometry
// beyond the light would project through the light into a false shadow, with w < 0 after
// the projection; the camera's homogeneous clipper happens to reject such points too, but
// the explicit clip states the rule and keeps projected vertices off w = 0). After both
// clips the projected w is > 0, so the homogeneous clipper sees an ordinary triangle. Coverage uses the pipeline's fixed-point edge functions and top-left
// rule (rasterizer.hpp), so a shadow edge falls on the same pixels as geometry would.
//
// Parallel over chunks of occluder triangles; bits are OR-ed with relaxed atomics, and OR
// is commutative, so the mask is the same for any thread count and schedule.
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>

#include "cgpipe/core/camera.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/raster/homogeneous_clip.hpp"
#include "cgpipe/raster/rasterizer.hpp"
#include "cgpipe/raster/shadows.hpp"

namespace cgpipe::raster {

glm::mat4 planar_shadow_matrix(glm::vec4 plane, glm::vec4 light) {
  // In double: P·L is a difference of products that can cancel when the light is close to
  // the plane, and every entry of M shares it.
  const glm::dvec4 p(plane), l(light);
  const double pl = glm::dot(p, l);
  return glm::mat4(pl * glm::dmat4(1.0) - glm::outerProduct(l, p));  // outerProduct(l, p) = L P^T
}

namespace {

// Same guard band as the pipeline: window coordinates stay inside the fixed-point range.
constexpr float kGuardBandPixels = float(1 << 20);
constexpr int64_t kTrianglesPerTask = 2048;

// Lexicographic order of points, so that an edge is split from the same endpoint whichever
// triangle it belongs to (adjacent triangles get bit-identical new vertices: no cracks).
bool lex_less(const glm::vec3& a, const glm::vec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

float plane_distance(const glm::vec4& plane, const glm::vec3& x) {
  return plane.x * x.x + plane.y * x.y + plane.z * x.z + plane.w;
}

// Sutherland-Hodgman against one plane: keeps the part of the convex polygon where
// dot(plane, (x, 1)) > 0 (strictly: a face lying in the plane casts nothing). out must hold
// n + 1 points.
int clip_to_half_space(const glm::vec3* in, int n, const glm::vec4& plane, glm::vec3* out) {
  int m = 0;
  for (int k = 0; k < n; ++k) {
    const glm::vec3& a = in[k];
    const glm::vec3& b = in[(k + 1) % n];
    const float da = plane_distance(plane, a), db = plane_distance(plane, b);
    const bool ia = da > 0, ib = db > 0;
    if (ia) out[m++] = a;
    if (ia != ib) {
      const bool swap = lex_less(b, a);
      const glm::vec3& p = swap ? b : a;
      const glm::vec3& q = swap ? a : b;
      const float dp = swap ? db : da, dq = swap ? da : db;
      const float t = dp / (dp - dq);  // dp and dq have different signs (or one is 0): no division by 0
      out[m++] = p + t * (q - p);
    }
  }
  return m;
}

struct Receiver {
  uint32_t id = 0;  // RasterMesh::object + 1, as in DepthImage::object
  glm::vec4 plane{0.0f};
  int xmin = 0, ymin = 0, xmax = -1, ymax = -1;  // pixels showing the receiver (inclusive)
};

struct Job {
  uint32_t bit = 0;
  const Receiver* receiver = nullptr;
  glm::mat4 clip_from_world{1.0f};  // the camera's clip_from_world · planar_shadow_matrix
  glm::vec4 near_light{0.0f};       // point lights: > 0 strictly between the plane and the light
  bool point = false;
};

struct Task {
  const Job* job;
  uint32_t mesh;
  uint32_t begin, end;  // triangles
};

}  // namespace

std::vector<uint32_t> planar_shadow_masks(const RasterScene& scene, const glm::mat4& clip_from_world,
                                          const DepthImage& camera_depth) {
  const int width = camera_depth.width, height = camera_depth.height;
  if (width <= 0 || height <= 0) return {};
  const size_t num_pixels = size_t(width) * size_t(height);
  if (camera_depth.object.size() != num_pixels)
    fail("planar shadows: the camera depth image carries no object ids (render_depth with want_object)");
  std::vector<uint32_t> mask(num_pixels, 0u);

  const std::vector<int> lights = shadow_lights(scene);
  if (lights.empty()) return mask;

  // Receivers and the pixels where each is visible (the stencil; its box bounds the raster).
  std::vector<Receiver> receivers;
  for (const RasterMesh& m : scene.meshes) {
    if (!m.is_plane()) continue;
    // One receiver per object (a plane split by material would otherwise be drawn twice).
    bool seen = false;
    for (const Receiver& r : receivers) seen = seen || (r.id == m.object + 1 && r.plane == m.plane);
    if (seen) continue;
    Receiver r;
    r.id = m.object + 1;
    r.plane = m.plane;
    receivers.push_back(r);
  }
  if (receivers.empty()) return mask;
  for (int y = 0; y < height; ++y) {
    const uint32_t* row = &camera_depth.object[size_t(y) * size_t(width)];
    for (int x = 0; x < width; ++x) {
      if (row[x] == 0) continue;
      for (Receiver& r : receivers) {
        if (row[x] != r.id) continue;
        if (r.xmax < r.xmin) {
          r.xmin = r.xmax = x;
          r.ymin = r.ymax = y;
        } else {
          r.xmin = std::min(r.xmin, x);
          r.xmax = std::max(r.xmax, x);
          r.ymin = std::min(r.ymin, y);
          r.ymax = std::max(r.ymax, y);
        }
      }
    }
  }

  // One job per (light, receiver facing that light).
  std::vector<Job> jobs;
  for (size_t i = 0; i < lights.size(); ++i) {
    const LightSource& light = scene.lights[size_t(lights[i])];
    const bool point = light.type != LightType::Directional;  // spots project like point lights
    const glm::vec4 L = point ? glm::vec4(light.position, 1.0f) : glm::vec4(-light.direction, 0.0f);
    for (const Receiver& r : receivers) {
      if (r.xmax < r.xmin) continue;  // not visible: nothing to darken
      // A receiver facing away from the light (the light behind its plane) gets no shadow.
      if (!(glm::dot(r.plane, L) > 0.0f)) continue;
      Job j;
      j.bit = 1u << i;
      j.receiver = &r;
      j.clip_from_world = clip_from_world * planar_shadow_matrix(r.plane, L);
      j.point = point;
      // n·x < n·position: nearer to the plane than the light (the plane through the light
      // parallel to the receiver, facing the receiver).
      const glm::vec3 n(r.plane);
      j.near_light = glm::vec4(-n, glm::dot(n, light.position));
      jobs.push_back(j);
    }
  }
  if (jobs.empty()) return mask;

  // Occluders in world space, once.
  std::vector<uint32_t> occluders;
  for (uint32_t m = 0; m < uint32_t(scene.meshes.size()); ++m)
    if (!scene.meshes[m].is_plane() && scene.meshes[m].num_triangles() > 0) occluders.push_back(m);
  std::vector<std::vector<glm::vec3>> world(scene.meshes.size());
  parallel_for(int64_t(occluders.size()), 1, [&](int64_t b, int64_t e) {
    for (int64_t k = b; k < e; ++k) {
      const RasterMesh& m = scene.meshes[occluders[size_t(k)]];
      std::vector<glm::vec3>& out = world[occluders[size_t(k)]];
      out.resize(m.positions.size());
      for (size_t v = 0; v < m.positions.size(); ++v)
        out[v] = glm::vec3(m.world_from_object * glm::vec4(m.positions[v], 1.0f));
    }
  });

  std::vector<Task> tasks;
  for (const Job& j : jobs)
    for (uint32_t m : occluders)
      for (uint32_t t = 0; t < scene.meshes[m].num_triangles(); t += uint32_t(kTrianglesPerTask))
        tasks.push_back(
            {&j, m, t, std::min<uint32_t>(scene.meshes[m].num_triangles(), t + uint32_t(kTrianglesPerTask))});

  const Viewport viewport{0, 0, float(width), float(height), 0, 1};
  ClipVolume volume;
  volume.guard_x = 1.0f + 2.0f * kGuardBandPixels / float(width);
  volume.guard_y = 1.0f + 2.0f * kGuardBandPixels / float(height);
  const uint32_t* object = camera_depth.object.data();
  uint32_t* out_mask = mask.data();

  parallel_for(int64_t(tasks.size()), 1, [&](int64_t tb, int64_t te) {
    glm::vec3 poly_a[8], poly_b[8];
    ClippedVertex clipped[kMaxClippedVertices];
    for (int64_t ti = tb; ti < te; ++ti) {
      const Task& task = tasks[size_t(ti)];
      const Job& job = *task.job;
      const Receiver& rec = *job.receiver;
      const RasterMesh& mesh = scene.meshes[task.mesh];
      const std::vector<glm::vec3>& pos = world[task.mesh];
      for (uint32_t t = task.begin; t < task.end; ++t) {
        const uint32_t* idx = &mesh.indices[3 * size_t(t)];
        glm::vec3 tri[3];
        bool bad = false;
        for (int k = 0; k < 3; ++k) {
          if (idx[k] >= pos.size()) {
            bad = true;
            break;
          }
          tri[k] = pos[idx[k]];
        }
        if (bad) continue;
        // Quick rejects before clipping: wholly on the far side of the receiver, or (point
        // lights) wholly beyond the light.
        const float d0 = plane_distance(rec.plane, tri[0]), d1 = plane_distance(rec.plane, tri[1]),
                    d2 = plane_distance(rec.plane, tri[2]);
        if (!(d0 > 0) && !(d1 > 0) && !(d2 > 0)) continue;
        int n = clip_to_half_space(tri, 3, rec.plane, poly_a);
        const glm::vec3* poly = poly_a;
        if (job.point && n >= 3) {
          n = clip_to_half_space(poly_a, n, job.near_light, poly_b);
          poly = poly_b;
        }
        if (n < 3) continue;
        glm::vec4 h[8];
        for (int k = 0; k < n; ++k) h[k] = job.clip_from_world * glm::vec4(poly[k], 1.0f);
        // The world polygon is convex and planar and its projection keeps w > 0, so each fan
        // triangle is clipped and drawn on its own; shared edges are split canonically.
        for (int f = 1; f + 1 < n; ++f) {
          const glm::vec4 c[3] = {h[0], h[f], h[f + 1]};
          const int nc = clip_triangle(c, volume, clipped);
          if (nc < 3) continue;
          int32_t wx[kMaxClippedVertices], wy[kMaxClippedVertices];
          for (int v = 0; v < nc; ++v) {
            const glm::vec3 win = window_from_clip(viewport, clipped[v].clip);
            wx[v] = to_fixed(win.x);
            wy[v] = to_fixed(win.y);
          }
          for (int k = 1; k + 1 < nc; ++k) {
            int32_t tx[3] = {wx[0], wx[k], wx[k + 1]}, ty[3] = {wy[0], wy[k], wy[k + 1]};
            const int64_t area2 = signed_area2(tx, ty);
            if (area2 == 0) continue;
            if (area2 < 0) {  // a shadow has no facing: draw both windings
              std::swap(tx[1], tx[2]);
              std::swap(ty[1], ty[2]);
            }
            EdgeSetup e;
            if (!setup_edges(tx, ty, width, height, e)) continue;
            const int x0 = std::max(e.xmin, rec.xmin), x1 = std::min(e.xmax, rec.xmax);
            const int y0 = std::max(e.ymin, rec.ymin), y1 = std::min(e.ymax, rec.ymax);
            for (int y = y0; y <= y1; ++y) {
              const size_t row = size_t(y) * size_t(width);
              for (int xs = x0; xs <= x1; xs += 64) {
                uint64_t bits = edge_row_mask(e, xs, y, std::min(64, x1 - xs + 1));
                while (bits) {
                  const size_t p = row + size_t(xs + std::countr_zero(bits));
                  bits &= bits - 1;
                  if (object[p] != rec.id) continue;  // the stencil test
                  std::atomic_ref<uint32_t> word(out_mask[p]);
                  if (!(word.load(std::memory_order_relaxed) & job.bit))
                    word.fetch_or(job.bit, std::memory_order_relaxed);
                }
              }
            }
          }
        }
      }
    }
  });
  return mask;
}

}  // namespace cgpipe::raster
