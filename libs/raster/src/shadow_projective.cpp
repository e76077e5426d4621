// Projective shadow textures (Segal, Korobkin, van Widenfelt, Foran, Haeberli, "Fast
// shadows and lighting effects using texture mapping", SIGGRAPH 1992; with per-texel object
// ids as in the priority/ID-buffer variant, Hourcade & Nicolas 1985; Akenine-Möller et al.,
// "Real-Time Rendering" 4th ed., 7.2). See shadows.hpp.
//
// Per shadowing light the scene is drawn from the light by render_depth with object ids:
//   directional  one orthographic map, its window fit to the light-space bounds of the
//                non-plane meshes (planes are huge and would waste the texels), its depth
//                range to the bounds of every mesh;
//   spot <= 60°  one perspective map over the cone;
//   point, wider spots: six 90° faces in CubeFace order, selected by the major axis of
//                p - position (scene::cube_face, the cube map's own rule).
// A receiver point is shadowed where the texel it projects to shows another object; there is
// no depth comparison, hence no acne and no bias, but no self-shadowing either.
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cgpipe/core/camera.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/raster/shadows.hpp"
#include "cgpipe/scene/texture.hpp"

namespace cgpipe::raster {

namespace {

struct Bounds {
  glm::vec3 lo{std::numeric_limits<float>::max()};
  glm::vec3 hi{-std::numeric_limits<float>::max()};
  bool empty() const { return !(lo.x <= hi.x); }
  void add(glm::vec3 p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
};

// A unit vector not parallel to d, for look_at's up.
glm::vec3 up_for(glm::vec3 d) {
  const glm::vec3 a = glm::abs(d);
  if (a.x <= a.y && a.x <= a.z) return {1, 0, 0};
  if (a.y <= a.z) return {0, 1, 0};
  return {0, 0, 1};
}

Bounds world_bounds(const RasterScene& scene) {
  Bounds b;
  for (const RasterMesh& m : scene.meshes)
    for (const glm::vec3& p : m.positions) b.add(glm::vec3(m.world_from_object * glm::vec4(p, 1.0f)));
  return b;
}

// Near and far distances of a perspective map from `eye` whose frustum's half-angle (to a
// side) is half_angle: far reaches the farthest corner of the scene's box, near stops short
// of its nearest point by the cosine of the frustum's corner ray (the view-z of a point is
// its distance times the cosine of its angle to the axis).
void near_far(const Bounds& world, glm::vec3 eye, float half_angle_radians, float& near, float& far) {
  float dmax = 0;
  for (int k = 0; k < 8; ++k) {
    glm::vec3 c((k & 1) ? world.hi.x : world.lo.x, (k & 2) ? world.hi.y : world.lo.y,
                (k & 4) ? world.hi.z : world.lo.z);
    dmax = std::max(dmax, glm::length(c - eye));
  }
  const glm::vec3 nearest = glm::clamp(eye, world.lo, world.hi);
  const float dmin = glm::length(nearest - eye);
  const float t = std::tan(half_angle_radians);
  const float cos_corner = 1.0f / std::sqrt(1.0f + 2.0f * t * t);
  far = std::max(dmax * 1.01f, 1e-6f);
  near = std::max(dmin * cos_corner * 0.99f, far * 1e-4f);
}

}  // namespace

ShadowTextures ShadowTextures::build(const RasterScene& scene, const glm::mat4& /*camera_clip_from_world*/,
                                     const scene::ShadowMapSettings& settings) {
  if (settings.size < 1 || settings.size > 16384) fail("shadow texture: size {} outside 1..16384", settings.size);
  ShadowTextures out;
  out.pcf_ = std::clamp(settings.pcf, 1, 15);
  out.map_of_light_.assign(scene.lights.size(), -1);
  Bounds world = world_bounds(scene);
  if (world.empty()) world.add(glm::vec3(0.0f));  // no geometry: maps stay empty, everything lit
  DepthPassOptions opt;
  opt.want_object = true;  // no culling: a texel shows whatever is nearest the light
  int size = settings.size;

  for (int li : shadow_lights(scene)) {
    const LightSource& light = scene.lights[size_t(li)];
    LightShadowMap map;
    map.light = li;
    const glm::vec3 dir = light.direction;
    const bool has_dir = std::isfinite(dir.x) && std::isfinite(dir.y) && std::isfinite(dir.z) && glm::length(dir) > 0;
    if (light.type == LightType::Directional) {
      if (!has_dir) continue;
      const glm::vec3 d = glm::normalize(dir);
      const glm::vec3 center = 0.5f * (world.lo + world.hi);
      const glm::mat4 view = look_at(center, center + d, up_for(d));
      Bounds all, occ;  // every mesh; the non-plane ones
      for (const RasterMesh& m : scene.meshes) {
        const glm::mat4 vm = view * m.world_from_object;
        for (const glm::vec3& p : m.positions) {
          const glm::vec3 q(vm * glm::vec4(p, 1.0f));
          all.add(q);
          if (!m.is_plane()) occ.add(q);
        }
      }
      if (occ.empty()) occ = all;
      if (all.empty()) {
        all.add(glm::vec3(0.0f));
        occ = all;
      }
      // One texel of margin around the window (geometry on the bounds lands inside), and a
      // minimal extent so a flat or point-like scene still gives a valid volume.
      const float ext = std::max({occ.hi.x - occ.lo.x, occ.hi.y - occ.lo.y, all.hi.z - all.lo.z, 1e-6f});
      const float pad_xy = 2.0f * std::max(occ.hi.x - occ.lo.x, occ.hi.y - occ.lo.y) / float(size) + 1e-4f * ext;
      const float pad_z = 1e-3f * ext;
      // View space looks down -z: near/far are distances, i.e. -z.
      const glm::mat4 proj = orthographic(occ.lo.x - pad_xy, occ.hi.x + pad_xy, occ.lo.y - pad_xy, occ.hi.y + pad_xy,
                                          -all.hi.z - pad_z, -all.lo.z + pad_z);
      map.faces.push_back({proj * view, {}});
    } else if (light.type == LightType::Spot && light.cos_cutoff >= 0.5f && has_dir) {
      const glm::vec3 d = glm::normalize(dir);
      const float cutoff = std::acos(std::clamp(light.cos_cutoff, -1.0f, 1.0f));
      // A little wider than the cone so its rim lands inside the map.
      const float half = std::clamp(cutoff * 1.02f + glm::radians(0.5f), glm::radians(0.05f), glm::radians(62.0f));
      float near, far;
      near_far(world, light.position, half, near, far);
      const glm::mat4 view = look_at(light.position, light.position + d, up_for(d));
      map.faces.push_back({perspective(glm::degrees(2.0f * half), 1.0f, near, far) * view, {}});
    } else {
      // Point lights and wide spots: a cube, faces oriented as for rendering a cube map.
      static const glm::vec3 kAxis[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
      static const glm::vec3 kUp[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
      float near, far;
      near_far(world, light.position, glm::radians(45.0f), near, far);
      const glm::mat4 proj = perspective(90.0f, 1.0f, near, far);
      for (int f = 0; f < 6; ++f)
        map.faces.push_back({proj * look_at(light.position, light.position + kAxis[f], kUp[f]), {}});
    }
    out.map_of_light_[size_t(li)] = int(out.maps_.size());
    out.maps_.push_back(std::move(map));
    out.eyes_.push_back(light.position);
  }
  // Bounded memory (8 bytes a texel): should all the faces exceed 2^29 texels, every face is
  // halved in size until they fit (as the shadow maps do).
  size_t faces = 0;
  for (const LightShadowMap& m : out.maps_) faces += m.faces.size();
  while (size > 16 && double(faces) * double(size) * double(size) > double(1u << 29)) size /= 2;
  out.size_ = size;
  for (LightShadowMap& m : out.maps_)
    for (ShadowMapFace& face : m.faces)  // sequential: render_depth is tile-parallel already
      face.depth = render_depth(scene, face.clip_from_world, size, size, opt);
  return out;
}

float ShadowTextures::visibility(int light, glm::vec3 p, uint32_t object) const {
  if (light < 0 || size_t(light) >= map_of_light_.size() || map_of_light_[size_t(light)] < 0) return 1.0f;
  const LightShadowMap& map = maps_[size_t(map_of_light_[size_t(light)])];
  const bool cube = map.faces.size() == 6;
  const ShadowMapFace* f = &map.faces[0];
  if (cube) {
    const glm::vec3 d = p - eyes_[size_t(map_of_light_[size_t(light)])];
    if (!(d.x != 0 || d.y != 0 || d.z != 0)) return 1.0f;  // at the light
    f = &map.faces[size_t(scene::cube_face(d).face)];
  }
  const glm::vec4 c = f->clip_from_world * glm::vec4(p, 1.0f);
  if (!(c.w > 0)) return 1.0f;  // behind the light
  const float fx = (c.x / c.w * 0.5f + 0.5f) * float(size_), fy = (c.y / c.w * 0.5f + 0.5f) * float(size_);
  if (!std::isfinite(fx) || !std::isfinite(fy)) return 1.0f;
  int ix, iy;
  if (cube) {  // p is inside its major-axis face up to rounding
    ix = std::clamp(int(std::floor(std::clamp(fx, -1.0f, float(size_)))), 0, size_ - 1);
    iy = std::clamp(int(std::floor(std::clamp(fy, -1.0f, float(size_)))), 0, size_ - 1);
  } else {
    if (!(fx >= 0 && fx < float(size_) && fy >= 0 && fy < float(size_))) return 1.0f;  // outside the map
    ix = std::min(int(fx), size_ - 1);
    iy = std::min(int(fy), size_ - 1);
  }
  const uint32_t self = object + 1;
  const std::vector<uint32_t>& ids = f->depth.object;
  const int half = pcf_ / 2;
  int lit = 0, taps = 0;
  for (int dy = -half; dy <= half; ++dy) {
    for (int dx = -half; dx <= half; ++dx) {
      int x = ix + dx, y = iy + dy;
      ++taps;
      if (cube) {
        x = std::clamp(x, 0, size_ - 1);
        y = std::clamp(y, 0, size_ - 1);
      } else if (x < 0 || y < 0 || x >= size_ || y >= size_) {
        ++lit;  // off the map: nothing drawn there
        continue;
      }
      const uint32_t id = ids[size_t(y) * size_t(size_) + size_t(x)];
      if (id == 0 || id == self) ++lit;
    }
  }
  return float(lit) / float(taps);
}

}  // namespace cgpipe::raster
