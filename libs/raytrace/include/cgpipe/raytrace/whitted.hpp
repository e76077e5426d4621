// Whitted's recursive ray tracer (Whitted, "An Improved Illumination Model for Shaded
// Display", CACM 1980) exactly as SPEC.md section 3 states it:
//   color = local + reflect · trace(reflected) + transmit · trace(refracted)
// local = the shared lighting equation (raster/lighting.hpp) with v = -dir and shadow rays.
#pragma once

#include <cstdint>

#include "cgpipe/core/json.hpp"
#include "cgpipe/image/image.hpp"
#include "cgpipe/raytrace/trace_scene.hpp"
#include "cgpipe/scene/scene.hpp"

namespace cgpipe {
class Progress;
}
namespace cgpipe::raster {
struct LightSource;
}

namespace cgpipe::raytrace {

struct WhittedOptions {
  int max_depth = 5;          // bounces (0 = local shading only)
  float min_weight = 0.001f;  // child rays are traced while their weight >= this
  scene::Reflection reflection = scene::Reflection::BlinnPhong;
  // Rays per pixel: 1, or when aa.method is not "none" and samples > 1, a stratified
  // sx x sy grid (raster::ssaa_grid(samples): 4 = 2x2, 8 = 4x2) jittered inside each stratum
  // by a Pcg32 seeded from the pixel index; the box-filtered mean.
  scene::AntiAliasing aa;
  uint64_t seed = 1;
  int tile_size = 16;
  Progress* progress = nullptr;  // advanced once per tile
  // Fill RenderResult's depth, normal and albedo AOVs (with supersampling they cost one more
  // first-hit ray per pixel, through its center); false leaves those images empty.
  bool aovs = true;

  static WhittedOptions from_settings(const scene::RenderSettings& r);
};

struct RayStats {
  uint64_t primary = 0, shadow = 0, reflected = 0, refracted = 0;
  int max_depth_reached = 0;  // deepest bounce traced (0: primary rays only)
  void add(const RayStats& o);
};

struct RenderResult {
  ImageF color;   // linear RGB, row 0 bottom
  ImageF depth;   // 1 channel: eye-space depth along -z of the first surface, +inf on miss
  ImageF normal;  // 3: world shading normal (0 on miss) of the first surface
  ImageF albedo;  // 3: kd after its texture (0 on miss)
  RayStats stats;
};
// AOVs come from the ray through the pixel center.

RenderResult render_whitted(const TraceScene& ts, const scene::Scene& s, const WhittedOptions& opt);

// False when light L adds exactly nothing at point p with (facing) shading normal n whatever
// its shadow factor, by raster::evaluate_lighting's own tests: an ambient light, zero
// attenuation, outside a spot's cone, or n · l <= 0. No shadow ray is traced toward it then
// (--stats counts the rays traced).
bool light_needs_shadow_ray(const raster::LightSource& L, glm::vec3 p, glm::vec3 n);
// Convenience: builds the TraceScene.
RenderResult render_whitted(const scene::Scene& s, const WhittedOptions& opt);

// The ray tree of pixel (x, y)'s center ray as JSON: each ray {kind, origin, direction,
// weight, hit: null | {t, object, point, normal}, local, color, children: [...]}.
json::Value trace_pixel(const TraceScene& ts, const scene::Scene& s, const WhittedOptions& opt, int x, int y);

}  // namespace cgpipe::raytrace
