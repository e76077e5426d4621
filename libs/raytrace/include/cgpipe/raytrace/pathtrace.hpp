// A unidirectional path tracer (Kajiya, "The Rendering Equation", SIGGRAPH 1986) with
// next-event estimation and multiple importance sampling by the power heuristic (Veach and
// Guibas, "Optimally Combining Sampling Techniques for Monte Carlo Rendering", SIGGRAPH 1995;
// Veach's thesis ch. 9) and Russian roulette (Arvo and Kirk 1990), for SPEC.md section 3's
// `render.renderer = "pathtrace"`: `spp` samples per pixel, area lights from emissive objects.
//
// The BSDF of a scene::Material is the sum of its lobes, unscaled, as the Whitted sum is:
//   kd·tex/π (Lambert)  +  ks·(s+2)/(2π)·max(r·wi, 0)^s (normalized Phong, Lafortune and
//   Willems 1994; r = mirror of wo)  +  reflect·δ(mirror)  +  transmit·(F δ(mirror) +
//   (1−F) δ(refraction)) with the exact unpolarized dielectric Fresnel F of `ior`.
// One lobe is picked per bounce with probability ∝ its weight (mean of kd·tex, mean of ks,
// reflect, transmit) and divided by that probability, so the estimator stays unbiased. The
// diffuse and glossy lobes form one non-delta BSDF (sampled as their mixture) that NEE and
// MIS see. ka and ambient lights are ignored (ambient light is not physical); emission ke is
// two-sided radiance (as the SPEC adds ke whatever the facing).
//
// Lights: emissive mesh triangles (sampled by area), analytic spheres and boxes (uniform by
// area in object space, the density carried to the world by Nanson's formula) are sampled in
// NEE; emissive planes, cylinders, tori and CSG objects are found by BSDF sampling only
// (still unbiased: their MIS weight is 1).
// Point, spot and directional lights are delta lights in NEE with radiant intensity π·Ld,
// times SPEC's att and spot factors: then a Lambertian surface gets kd·Ld·cosθ·att·spot,
// exactly Whitted's diffuse term. Escaped rays see scene.environment, else image.background
// (not importance-sampled). Refraction carries radiance without the 1/η² factor (it cancels
// for closed dielectrics, the only kind the SPEC's non-nested media allow).
#pragma once

#include <cstdint>
#include <functional>

#include "cgpipe/raytrace/trace_scene.hpp"
#include "cgpipe/raytrace/whitted.hpp"  // RenderResult, RayStats
#include "cgpipe/scene/scene.hpp"

namespace cgpipe {
class Progress;
}

namespace cgpipe::raytrace {

// Which estimators of direct light from area emitters are used (tests compare them; MIS is
// the renderer's). Delta lights always use NEE.
enum class LightSampling { Mis, NeeOnly, BsdfOnly };

struct PathtraceOptions {
  int spp = 64;        // samples per pixel, >= 1
  int max_depth = 5;   // scattering events after the first hit (0 = direct lighting only)
  int rr_depth = 3;    // Russian roulette from this bounce on
  LightSampling light_sampling = LightSampling::Mis;
  // Pixel samples: a jittered sqrt(spp)^2 grid when spp is a square, else N-rooks (one
  // sample per row and column stratum of an spp x spp grid); false: every sample through
  // the pixel center (tests).
  bool jitter = true;
  uint64_t seed = 1;
  int tile_size = 16;
  Progress* progress = nullptr;  // advanced once per tile

  static PathtraceOptions from_settings(const scene::RenderSettings& r);
};

// Linear HDR radiance in `color` (the mean of spp samples); AOVs of the pixel center ray as
// render_whitted's. stats: primary = camera rays, shadow = NEE rays, reflected / refracted =
// bounce rays, max_depth_reached = deepest bounce.
RenderResult render_pathtrace(const TraceScene& ts, const scene::Scene& s, const PathtraceOptions& opt);
RenderResult render_pathtrace(const scene::Scene& s, const PathtraceOptions& opt);

// Progressive output: opt.spp samples in `passes` rounds (1 <= passes <= spp) of spp/passes
// (the first spp % passes rounds one more), each with its own pixel stratification and
// Pcg32 streams (pass 0's are render_pathtrace's, so passes = 1 is exactly it). After each
// round on_pass(running mean of all samples so far, samples per pixel so far). AOVs and
// opt.progress: per round (the progress bar advances tiles x passes times).
RenderResult render_pathtrace_progressive(const TraceScene& ts, const scene::Scene& s, const PathtraceOptions& opt,
                                          int passes, const std::function<void(const ImageF&, int)>& on_pass);

}  // namespace cgpipe::raytrace
