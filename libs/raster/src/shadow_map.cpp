// The `map` shadow technique (shadows.hpp): depth maps drawn from each shadowing light
// (Williams 1978, "Casting curved shadows on curved surfaces"), read with percentage-closer
// filtering (Reeves, Salesin, Cook 1987) and a receiver-plane depth bias (Isidoro 2006,
// "Shadow Mapping: GPU-based Tips and Techniques", GDC; Akenine-Möller et al., "Real-Time
// Rendering" 4th ed., section 7.4-7.5). The occluder side of the bias is glPolygonOffset in
// the map itself (render_depth); the receiver side extrapolates the shading point's depth
// along its tangent plane to every PCF tap, so a tap several texels away is compared with
// the receiver's own depth there and wide kernels on sloped surfaces stay free of acne.
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "cgpipe/core/camera.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/transform3d.hpp"
#include "cgpipe/raster/shadows.hpp"
#include "cgpipe/scene/texture.hpp"

namespace cgpipe::raster {

namespace {

// All maps together hold at most this many texels (2 GiB of floats); beyond it every map's
// size is halved until they fit (32 point lights at 2048² would need 3.2 GB).
constexpr uint64_t kMaxTotalTexels = uint64_t(1) << 29;
// Perspective maps: near >= far · kMinNearRatio, so a light inside the scene's bounds still
// keeps ~1e-4 · far depth resolution at the far plane in float window depth.
constexpr double kMinNearRatio = 1e-3;
// The receiver plane's tilt allowance (shading normals are off their facets by a few degrees
// on tessellated surfaces) and its steepest slope (85°; edge-on planes extrapolate nothing).
constexpr double kTanNormalSlack = 0.10510423526567647;  // tan 6°
constexpr double kMaxSlope2 = 130.64609564386;  // tan² 85°
// Spots wider than this half-angle get a cube (a single perspective map would stretch).
constexpr double kMaxSpotHalfAngleDeg = 60.0;

struct Bounds {
  glm::dvec3 lo{std::numeric_limits<double>::infinity()};
  glm::dvec3 hi{-std::numeric_limits<double>::infinity()};
  bool empty() const { return !(lo.x <= hi.x); }
  void add(glm::dvec3 p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  std::array<glm::dvec3, 8> corners() const {
    std::array<glm::dvec3, 8> c;
    for (int i = 0; i < 8; ++i) c[size_t(i)] = {i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z};
    return c;
  }
};

// World-space bounds of every finite vertex the depth pass can draw.
Bounds scene_bounds(const RasterScene& scene) {
  Bounds b;
  for (const RasterMesh& m : scene.meshes) {
    if (m.indices.empty()) continue;
    const glm::mat4& w = m.world_from_object;
    for (const glm::vec3& p : m.positions) {
      glm::vec4 q = w * glm::vec4(p, 1.0f);
      if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && q.w > 0 && std::isfinite(q.w))) continue;
      b.add(glm::dvec3(q) / double(q.w));
    }
  }
  return b;
}

// The world axis least aligned with d: an up vector look_at accepts.
glm::vec3 up_for(glm::vec3 d) {
  glm::vec3 a = glm::abs(d);
  if (a.x <= a.y && a.x <= a.z) return {1, 0, 0};
  if (a.y <= a.z) return {0, 1, 0};
  return {0, 0, 1};
}

glm::mat4 from_rows(const double r[4][4]) {
  glm::mat4 m;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m[j][i] = float(r[i][j]);
  return m;
}

// Directional light: an orthographic box around the scene seen along the light, clipped
// sideways to the part of the camera's view volume the light sees.
glm::mat4 directional_clip(const LightSource& light, const Bounds& b, const glm::mat4& camera_clip_from_world,
                           int size, int pcf) {
  const glm::dvec3 center = 0.5 * (b.lo + b.hi);
  const glm::vec3 dir = light.direction;
  const glm::mat4 view = look_at(glm::vec3(center) - dir, glm::vec3(center), up_for(dir));
  const glm::dmat4 dview(view);
  Bounds s;  // the scene's corners in light view space
  for (const glm::dvec3& c : b.corners()) s.add(glm::dvec3(dview * glm::dvec4(c, 1.0)));
  double x0 = s.lo.x, x1 = s.hi.x, y0 = s.lo.y, y1 = s.hi.y;
  // The camera's frustum corners (NDC cube through the inverse) in light view space.
  if (xform3d::is_invertible(camera_clip_from_world)) {
    const glm::dmat4 inv(xform3d::inverse(camera_clip_from_world));
    Bounds f;
    bool ok = true;
    for (int i = 0; i < 8; ++i) {
      glm::dvec4 q = inv * glm::dvec4(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1, 1);
      if (!(q.w > 0) || !std::isfinite(q.x + q.y + q.z + q.w)) {
        ok = false;
        break;
      }
      f.add(glm::dvec3(dview * glm::dvec4(glm::dvec3(q) / q.w, 1.0)));
    }
    // A camera that sees none of the scene sees no shadow either; keep the scene's box then.
    if (ok && std::max(x0, f.lo.x) < std::min(x1, f.hi.x) && std::max(y0, f.lo.y) < std::min(y1, f.hi.y)) {
      x0 = std::max(x0, f.lo.x);
      x1 = std::min(x1, f.hi.x);
      y0 = std::max(y0, f.lo.y);
      y1 = std::min(y1, f.hi.y);
    }
  }
  const double diag = glm::length(b.hi - b.lo);
  const double scale = std::max({diag, glm::length(center), 1e-30});
  const double tiny = 1e-6 * scale;  // keeps every extent above float rounding
  // Sideways: PCF taps at the edge of the camera's view still land on texels of the map.
  const double taps = double(pcf / 2 + 2) / double(size);
  const double px = std::max(x1 - x0, tiny) * taps + tiny, py = std::max(y1 - y0, tiny) * taps + tiny;
  x0 -= px, x1 += px, y0 -= py, y1 += py;
  // Depth: the whole scene, so every caster between the light and a receiver is drawn;
  // the margin keeps the surfaces on the bounds themselves off the near and far planes.
  const double near = -s.hi.z, far = -s.lo.z;
  const double pz = 0.01 * (far - near) + 1e-4 * diag + tiny;
  return glm::mat4(orthographic(float(x0), float(x1), float(y0), float(y1), float(near - pz), float(far + pz))) * view;
}

// Perspective near/far for a light at `pos`: from the distance to the scene's box (0 inside
// it) to its farthest corner, with margins. The planes are at depths along the view axis, and
// a point at distance d seen at angle a off the axis has depth d cos a: `min_cos` is the cos
// of the widest angle in the frustum (its corner rays), so the nearest point is not clipped.
std::pair<double, double> near_far(glm::dvec3 pos, const Bounds& b, double min_cos) {
  double far = 0;
  for (const glm::dvec3& c : b.corners()) far = std::max(far, glm::length(c - pos));
  const glm::dvec3 nearest = glm::clamp(pos, b.lo, b.hi);
  double near = glm::length(nearest - pos) * min_cos;
  const double scale = std::max({glm::length(b.hi - b.lo), glm::length(pos), 1e-30});
  far = far * 1.01 + 1e-6 * scale;
  near = std::max(near * 0.99, far * kMinNearRatio);
  return {near, far};
}

glm::mat4 spot_clip(const LightSource& light, const Bounds& b, int size, int pcf) {
  const double half = std::acos(std::clamp(double(light.cos_cutoff), -1.0, 1.0));
  // Half a degree beyond the cone, and room for the PCF taps at its rim.
  const double tan_half = std::tan(half + 0.5 * std::numbers::pi / 180.0) * (1.0 + 2.0 * double(pcf / 2 + 2) / double(size));
  const double fov_deg = 2.0 * std::atan(tan_half) * 180.0 / std::numbers::pi;
  auto [near, far] = near_far(glm::dvec3(light.position), b, 1.0 / std::sqrt(1.0 + 2.0 * tan_half * tan_half));
  const glm::mat4 view = look_at(light.position, light.position + light.direction, up_for(light.direction));
  return perspective(float(fov_deg), 1.0f, float(near), float(far)) * view;
}

// The six 90° faces of a cube around `pos` in CubeFace order, oriented as OpenGL's cube map
// table 8.19 (scene::cube_face): for r = p - pos the face's clip x, y, w are its (sc, tc, |ma|),
// so window (x, y) / size is exactly the (s, t) cube_face gives, t = 0 at row 0.
std::array<glm::mat4, 6> cube_clips(glm::dvec3 pos, const Bounds& b) {
  // Rows (in r) of sc, tc and ma per face.
  static constexpr int kRows[6][3][3] = {
      {{0, 0, -1}, {0, -1, 0}, {1, 0, 0}},   // +x: sc = -rz, tc = -ry, ma = rx
      {{0, 0, 1}, {0, -1, 0}, {-1, 0, 0}},   // -x: sc = +rz, tc = -ry
      {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}},     // +y: sc = +rx, tc = +rz
      {{1, 0, 0}, {0, 0, -1}, {0, -1, 0}},   // -y: sc = +rx, tc = -rz
      {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}},    // +z: sc = +rx, tc = -ry
      {{-1, 0, 0}, {0, -1, 0}, {0, 0, -1}},  // -z: sc = -rx, tc = -ry
  };
  auto [n, f] = near_far(pos, b, 1.0 / std::sqrt(3.0));  // a face's corner ray (1, 1, 1)
  // z_ndc = (f + n) / (f - n) - 2 f n / ((f - n) w): gluPerspective's depth with w = distance along the axis.
  const double za = (f + n) / (f - n), zb = -2.0 * f * n / (f - n);
  std::array<glm::mat4, 6> out;
  for (int k = 0; k < 6; ++k) {
    double r[4][4];
    auto row = [&](int i, const int* v, double mul, double add) {
      glm::dvec3 a(v[0], v[1], v[2]);
      for (int j = 0; j < 3; ++j) r[i][j] = mul * a[j];
      r[i][3] = -mul * glm::dot(a, pos) + add;
    };
    row(0, kRows[k][0], 1, 0);
    row(1, kRows[k][1], 1, 0);
    row(2, kRows[k][2], za, zb);
    row(3, kRows[k][2], 1, 0);
    out[size_t(k)] = from_rows(r);
  }
  return out;
}

bool wants_cube(const LightSource& l) {
  if (l.type == LightType::Point) return true;
  // cos_cutoff <= -1: no cone; a cutoff of exactly 60° (cos rounded in float) keeps one map.
  return !(double(l.cos_cutoff) >= std::cos((kMaxSpotHalfAngleDeg + 1e-4) * std::numbers::pi / 180.0));
}

}  // namespace

ShadowMaps ShadowMaps::build(const RasterScene& scene, const glm::mat4& camera_clip_from_world,
                             const scene::ShadowMapSettings& settings) {
  if (settings.size < 16 || settings.size > 16384) fail("render.shadow_map.size must be in 16..16384 (got {})", settings.size);
  if (settings.pcf < 1 || settings.pcf > 15 || settings.pcf % 2 == 0)
    fail("render.shadow_map.pcf must be odd, 1..15 (got {})", settings.pcf);
  if (!(settings.bias >= 0 && std::isfinite(settings.bias)))
    fail("render.shadow_map.bias must be finite and >= 0 (got {})", settings.bias);
  if (!(settings.slope_bias >= 0 && std::isfinite(settings.slope_bias)))
    fail("render.shadow_map.slope_bias must be finite and >= 0 (got {})", settings.slope_bias);

  ShadowMaps out;
  out.pcf_ = settings.pcf;
  out.map_of_light_.assign(scene.lights.size(), -1);
  const std::vector<int> lights = shadow_lights(scene);
  const Bounds bounds = scene_bounds(scene);
  if (lights.empty() || bounds.empty()) return out;  // nothing casts: every point is lit

  uint64_t faces = 0;
  for (int li : lights) faces += wants_cube(scene.lights[size_t(li)]) ? 6 : 1;
  int size = settings.size;
  while (size > 16 && faces * uint64_t(size) * uint64_t(size) > kMaxTotalTexels) size /= 2;

  const DepthPassOptions opt{.cull_backfaces = false,
                             .cull_frontfaces = false,
                             .offset_factor = settings.slope_bias,
                             .offset_units = settings.bias,
                             .want_object = false};
  for (int li : lights) {
    const LightSource& l = scene.lights[size_t(li)];
    const bool aimed = l.type != LightType::Point, placed = l.type != LightType::Directional;
    auto finite = [](glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
    if ((aimed && !(finite(l.direction) && glm::length(l.direction) > 0)) || (placed && !finite(l.position)))
      fail("shadow map: light {} needs a finite position and a non-zero direction", li);
    LightShadowMap m;
    m.light = li;
    std::vector<glm::mat4> clips;
    if (l.type == LightType::Directional) {
      clips.push_back(directional_clip(l, bounds, camera_clip_from_world, size, settings.pcf));
    } else if (!wants_cube(l)) {
      clips.push_back(spot_clip(l, bounds, size, settings.pcf));
    } else {
      for (const glm::mat4& c : cube_clips(glm::dvec3(l.position), bounds)) clips.push_back(c);
    }
    for (const glm::mat4& c : clips) {  // sequential: render_depth is tile-parallel already
      ShadowMapFace face;
      face.clip_from_world = c;
      face.depth = render_depth(scene, c, size, size, opt);
      m.faces.push_back(std::move(face));
    }
    out.map_of_light_[size_t(li)] = int(out.maps_.size());
    out.origin_.push_back(l.position);
    out.maps_.push_back(std::move(m));
  }
  out.prepare_faces();
  return out;
}

namespace {

// The rows of the Jacobian of world -> window at a point of NDC (nx, ny, nz) and clip w =
// 1 / inv_w: (W/2, H/2, 1/2) · (M_i - ndc_i M_w) / w.
struct Jacobian {
  glm::dvec3 jx, jy, jz;
};
Jacobian window_jacobian(const glm::mat4& m, double nx, double ny, double nz, double inv_w, double W, double H) {
  const glm::dvec3 mw(m[0][3], m[1][3], m[2][3]);
  return {(glm::dvec3(m[0][0], m[1][0], m[2][0]) - nx * mw) * (0.5 * W * inv_w),
          (glm::dvec3(m[0][1], m[1][1], m[2][1]) - ny * mw) * (0.5 * H * inv_w),
          (glm::dvec3(m[0][2], m[1][2], m[2][2]) - nz * mw) * (0.5 * inv_w)};
}

// s = |dz along the light ray| / (texel size across it) = |det J| / |jx × jy|^1.5 (the
// depth change of a 45° surface per texel), from cxy = jx × jy, and 1 / s, from one division.
struct DepthStep {
  double s45, inv_s45;
};
DepthStep depth_step_45(const Jacobian& j, const glm::dvec3& cxy) {
  const double area = glm::length(cxy), a15 = area * std::sqrt(area), det = std::fabs(glm::dot(j.jz, cxy));
  const double t = 1.0 / (det * a15);
  return {det * det * t, a15 * a15 * t};
}

// The face scene::cube_face picks for r (its comparisons, without its divisions).
int cube_face_index(glm::vec3 r) {
  const float ax = std::fabs(r.x), ay = std::fabs(r.y), az = std::fabs(r.z);
  int face;
  float ma;
  if (ax >= ay && ax >= az) ma = ax, face = r.x >= 0 ? 0 : 1;
  else if (ay >= az) ma = ay, face = r.y >= 0 ? 2 : 3;
  else ma = az, face = r.z >= 0 ? 4 : 5;
  return ma > 0.0f && std::isfinite(ma) ? face : 0;
}

// The PCF taps: the number of (2R+1)² (R < 0: 2r+1 at run time) taps around texel (ix, iy)
// where the receiver, at depth z at (x, y), extrapolated along the slopes (gx, gy) and
// lowered by slack per texel of tap distance, is <= the stored depth. A tap whose depth
// before the slack term is <= the stored one is lit without its distance: the slack only
// lowers it (fl(u - s) <= u for s >= 0), so the result is the same as computing it.
template <int R, bool kClamp>
int pcf_lit(const DepthImage& d, int ix, int iy, int r, double x, double y, double z, double gx, double gy, double slack) {
  if constexpr (R >= 0) r = R;
  const int w = d.width, h = d.height;
  const float* depth = d.depth.data();
  int lit = 0;
  for (int ty = iy - r; ty <= iy + r; ++ty) {
    const int cy = kClamp ? std::clamp(ty, 0, h - 1) : ty;
    const float* row = depth + size_t(cy) * size_t(w);
    // The receiver's depth at the tap's texel center (its own center: clamped taps repeat
    // the edge texel, compared at the edge texel's center).
    const double oy = double(cy) + 0.5 - y, zy = z + gy * oy;
    for (int tx = ix - r; tx <= ix + r; ++tx) {
      const int cx = kClamp ? std::clamp(tx, 0, w - 1) : tx;
      const double ox = double(cx) + 0.5 - x;
      const double u = zy + gx * ox, stored = double(row[cx]);
      if (u <= stored) {
        ++lit;
        continue;
      }
      lit += u - slack * std::sqrt(ox * ox + oy * oy) <= stored ? 1 : 0;
    }
  }
  return lit;
}

}  // namespace

void ShadowMaps::prepare_faces() {
  face_const_.clear();
  face_base_.clear();
  for (const LightShadowMap& map : maps_) {
    face_base_.push_back(face_const_.size());
    for (const ShadowMapFace& f : map.faces) {
      const glm::mat4& m = f.clip_from_world;
      FaceConst fc;
      // Clip w = 1 exactly for every finite point: visibility's inv_w is 1 and ndc · M_w = 0,
      // so these are the values it would compute, bit for bit.
      fc.affine = m[0][3] == 0.0f && m[1][3] == 0.0f && m[2][3] == 0.0f && m[3][3] == 1.0f;
      if (fc.affine) {
        const Jacobian j = window_jacobian(m, 0, 0, 0, 1.0, f.depth.width, f.depth.height);
        fc.cof_x = glm::cross(j.jy, j.jz);
        fc.cof_y = glm::cross(j.jz, j.jx);
        fc.cof_z = glm::cross(j.jx, j.jy);
        const DepthStep st = depth_step_45(j, fc.cof_z);
        fc.s45 = st.s45, fc.inv_s45 = st.inv_s45;
      }
      face_const_.push_back(fc);
    }
  }
}

float ShadowMaps::visibility(int light, glm::vec3 p, glm::vec3 n) const {
  if (light < 0 || size_t(light) >= map_of_light_.size()) return 1.0f;
  const int mi = map_of_light_[size_t(light)];
  if (mi < 0) return 1.0f;
  if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) return 1.0f;
  const LightShadowMap& map = maps_[size_t(mi)];
  const size_t fi = map.faces.size() == 6 ? size_t(cube_face_index(p - origin_[size_t(mi)])) : 0;
  const ShadowMapFace* face = &map.faces[fi];
  const FaceConst& fc = face_const_[face_base_[size_t(mi)] + fi];
  const DepthImage& d = face->depth;
  const glm::mat4& m = face->clip_from_world;

  // Clip coordinates in double: the lookup should not add rounding the map does not have.
  const glm::dvec3 q(p);
  double c[4];
  for (int i = 0; i < 4; ++i) c[i] = double(m[0][i]) * q.x + double(m[1][i]) * q.y + double(m[2][i]) * q.z + double(m[3][i]);
  if (!(c[3] > 0)) return 1.0f;  // behind the light
  const double inv_w = 1.0 / c[3];
  const double nx = c[0] * inv_w, ny = c[1] * inv_w, nz = c[2] * inv_w;
  const double W = d.width, H = d.height;
  const double x = (nx + 1.0) * 0.5 * W, y = (ny + 1.0) * 0.5 * H, z = nz * 0.5 + 0.5;
  if (!(x >= 0 && x <= W && y >= 0 && y <= H)) return 1.0f;  // outside the map (or NaN)
  if (z > 1.0) return 1.0f;                                  // beyond the far plane

  // Receiver plane: the window-space plane through (x, y, z) that the tangent plane (normal
  // n) maps to; its normal is J^-T n for the Jacobian J of world -> window at p (rows jx, jy,
  // jz). J^-T ∝ the rows' pairwise cross products, constant over an orthographic face.
  glm::dvec3 cof_x, cof_y, cof_z;
  double s45, inv_s45;
  if (fc.affine) {
    cof_x = fc.cof_x, cof_y = fc.cof_y, cof_z = fc.cof_z, s45 = fc.s45, inv_s45 = fc.inv_s45;
  } else {
    const Jacobian j = window_jacobian(m, nx, ny, nz, inv_w, W, H);
    cof_x = glm::cross(j.jy, j.jz), cof_y = glm::cross(j.jz, j.jx), cof_z = glm::cross(j.jx, j.jy);
    const DepthStep st = depth_step_45(j, cof_z);
    s45 = st.s45, inv_s45 = st.inv_s45;
  }
  const glm::dvec3 dn(n);
  const double Nx = glm::dot(cof_x, dn), Ny = glm::dot(cof_y, dn), inv_nz = -1.0 / glm::dot(cof_z, dn);
  double gx = Nx * inv_nz, gy = Ny * inv_nz;  // dz/dx, dz/dy in window depth per texel
  if (!(std::isfinite(gx) && std::isfinite(gy))) gx = gy = 0;  // no usable normal, or edge-on
  // n is a shading normal, interpolated across facets it is not perpendicular to: allow the
  // surface kNormalSlack of tilt, i.e. d(depth) = tan(slack) (1 + slope²) s per texel of tap
  // distance, with s the depth change of a 45° surface per texel (slope = |g| / s, capped at
  // 85°).
  double slack = 0;
  if (std::isfinite(s45) && s45 > 0) {
    double slope2 = (gx * gx + gy * gy) * (inv_s45 * inv_s45);
    if (slope2 > kMaxSlope2) {
      const double shrink = std::sqrt(kMaxSlope2 / slope2);
      gx *= shrink, gy *= shrink, slope2 = kMaxSlope2;
    }
    slack = kTanNormalSlack * s45 * (1.0 + slope2);
  } else {
    gx = gy = 0;
  }

  const int w = d.width, h = d.height;
  const int ix = std::min(int(x), w - 1), iy = std::min(int(y), h - 1);
  const int r = pcf_ / 2;
  const bool inside = ix >= r && iy >= r && ix + r < w && iy + r < h;
  int lit;
  if (r == 1 && inside) lit = pcf_lit<1, false>(d, ix, iy, r, x, y, z, gx, gy, slack);
  else if (inside) lit = pcf_lit<-1, false>(d, ix, iy, r, x, y, z, gx, gy, slack);
  else lit = pcf_lit<-1, true>(d, ix, iy, r, x, y, z, gx, gy, slack);
  return float(lit) / float((2 * r + 1) * (2 * r + 1));
}

ImageF ShadowMaps::debug_image() const {
  if (maps_.empty()) return {};
  const std::vector<ShadowMapFace>& faces = maps_[0].faces;
  const int n = int(faces.size()), s = faces[0].depth.width;
  // Six 16384² faces do not fit one image: shrink by the smallest integer factor that
  // does, each output texel the nearest (minimum) depth of its block.
  int k = 1;
  auto out_size = [&](int f) { return (s + f - 1) / f; };
  while (int64_t(n) * out_size(k) > kMaxImageDim || int64_t(n) * out_size(k) * out_size(k) > kMaxImagePixels) ++k;
  const int os = out_size(k);
  ImageF img(n * os, os, 1, 1.0f);
  const bool cube = n == 6;  // faces as cube-map files hold them: t = 0 on the top row
  for (int f = 0; f < n; ++f) {
    const DepthImage& d = faces[size_t(f)].depth;
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x) {
        float& o = img.at(f * os + x / k, cube ? os - 1 - y / k : y / k);
        o = std::min(o, d.at(x, y));
      }
  }
  return img;
}

}  // namespace cgpipe::raster
