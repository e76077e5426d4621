// Fresnel reflectance of a smooth boundary between two dielectrics (the Fresnel equations;
// Born and Wolf, "Principles of Optics", 1.5.2; pbrt-v4 section 9.3): the s- and
// p-polarized reflectances and their mean, the reflectance of unpolarized light.
#pragma once

#include <algorithm>
#include <cmath>

namespace cgpipe::raytrace {

struct FresnelReflectance {
  float rs = 1, rp = 1;  // s- (perpendicular) and p- (parallel) polarized reflectance
  float cos_t = 0;       // cosine of the refracted angle (0 at total internal reflection)
  bool total = true;     // total internal reflection
  float unpolarized() const { return 0.5f * (rs + rp); }
};

// cos_i in [0, 1] on the incident side, eta = n_incident / n_transmitted. Total internal
// reflection (eta · sin θi >= 1) gives rs = rp = 1.
inline FresnelReflectance fresnel_reflectance(float cos_i, float eta) {
  FresnelReflectance f;
  const float sin2_t = eta * eta * std::max(0.0f, 1.0f - cos_i * cos_i);
  if (sin2_t >= 1.0f) return f;
  f.total = false;
  f.cos_t = std::sqrt(1.0f - sin2_t);
  const float s = (eta * cos_i - f.cos_t) / (eta * cos_i + f.cos_t);
  const float p = (cos_i - eta * f.cos_t) / (cos_i + eta * f.cos_t);
  f.rs = s * s;
  f.rp = p * p;
  return f;
}

// The unpolarized reflectance; cos_t receives the refracted cosine (0 at total internal reflection).
inline float fresnel_dielectric(float cos_i, float eta, float& cos_t) {
  const FresnelReflectance f = fresnel_reflectance(cos_i, eta);
  cos_t = f.cos_t;
  return f.unpolarized();
}

}  // namespace cgpipe::raytrace
