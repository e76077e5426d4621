// The fixed-function lighting equation; see lighting.hpp. Written to follow the OpenGL 2.1
// specification's equation term by term so a reader can check it against SPEC.md.
#include "cgpipe/raster/lighting.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace cgpipe::raster {

namespace {

// Unit vectors are scaled by one reciprocal (within 1 ulp of three divisions: the equation's
// terms move by a few ulps, far below 8-bit output).
// pow(b, e) for b >= 0 with the exponents materials and spots use most taken exactly:
// pow(b, 0) = 1 for every b, pow(b, 1) = b. Integer exponents up to 256 (shininess 24, 80,
// spot exponent 12, ...) by repeated squaring: relative error below (e - 1) ulps, the order
// of the error pow itself inherits from its base (e times the base's), 10^-5 at most.
inline float power(float b, float e) {
  if (e == 0.0f) return 1.0f;
  if (e == 1.0f) return b;
  if (e > 1.0f && e <= 256.0f && e == float(int(e))) {
    unsigned k = unsigned(e);
    float r = 1.0f, x = b;
    for (;;) {
      if (k & 1u) r *= x;
      k >>= 1;
      if (k == 0) return r;
      x *= x;
    }
  }
  return std::pow(b, e);
}

}  // namespace

LightingResult evaluate_lighting(const LightingInput& in, const SurfaceMaterial& m,
                                 std::span<const LightSource> lights, Reflection reflection,
                                 std::span<const float> shadow) {
  LightingResult r;
  r.unmodulated = m.ke;
  const glm::vec3 n = in.normal;
  // The specular term is k·ks·Ls·spec with spec in [0, 1]: zero without ks, so neither it
  // nor the view vector it needs is computed then.
  const bool specular = m.ks != glm::vec3(0.0f);
  glm::vec3 v = n;
  bool have_v = false;
  for (size_t i = 0; i < lights.size(); ++i) {
    const LightSource& L = lights[i];
    if (L.type == LightType::Ambient) {
      r.modulated += m.ka * L.diffuse;
      continue;
    }
    glm::vec3 l;
    float att = 1.0f;
    if (L.type == LightType::Directional) {
      l = -L.direction;
    } else {
      glm::vec3 d = L.position - in.position;
      float dist = glm::length(d);
      l = dist > 0 ? d * (1.0f / dist) : n;
      float denom = L.attenuation.x + L.attenuation.y * dist + L.attenuation.z * dist * dist;
      att = denom > 0 ? 1.0f / denom : 0.0f;
    }
    float spot = 1.0f;
    if (L.type == LightType::Spot && L.cos_cutoff > -1.0f) {  // inside: angle <= cutoff
      float c = glm::dot(-l, L.direction);
      spot = c >= L.cos_cutoff ? power(std::max(c, 0.0f), L.exponent) : 0.0f;
    }
    float s = i < shadow.size() ? shadow[i] : 1.0f;
    float k = att * spot * s;
    if (k == 0.0f) continue;
    float ndotl = glm::dot(n, l);
    r.modulated += k * m.kd * L.diffuse * std::max(ndotl, 0.0f);
    if (ndotl > 0.0f && specular && L.specular != glm::vec3(0.0f)) {
      if (!have_v) {  // v = normalize(eye - position), once for all lights
        v = in.eye - in.position;
        const float vlen = glm::length(v);
        v = vlen > 0 ? v * (1.0f / vlen) : n;
        have_v = true;
      }
      float base;
      if (reflection == Reflection::BlinnPhong) {
        glm::vec3 h = l + v;
        float hl = glm::length(h);
        h = hl > 0 ? h * (1.0f / hl) : n;
        base = std::max(glm::dot(n, h), 0.0f);
      } else {
        glm::vec3 refl = 2.0f * ndotl * n - l;  // reflect(-l, n)
        base = std::max(glm::dot(refl, v), 0.0f);
      }
      float spec = power(base, m.shininess);  // pow(0, 0) = 1
      r.unmodulated += k * m.ks * L.specular * spec;
    }
  }
  return r;
}

LightSource to_light_source(const scene::Light& light) {
  LightSource s;
  switch (light.type) {
    case scene::LightType::Ambient: s.type = LightType::Ambient; break;
    case scene::LightType::Point: s.type = LightType::Point; break;
    case scene::LightType::Directional: s.type = LightType::Directional; break;
    case scene::LightType::Spot: s.type = LightType::Spot; break;
  }
  s.position = light.position;
  s.direction = light.direction;
  s.diffuse = light.type == scene::LightType::Ambient ? light.ambient : light.diffuse;
  s.specular = light.specular;
  s.attenuation = light.attenuation;
  s.cos_cutoff = light.has_cone() ? std::cos(light.cutoff * 0.017453292519943295f) : -1.0f;
  // A cutoff of exactly 90 gives cos = 6e-8, not 0; the cone is then the half space.
  if (light.has_cone() && light.cutoff == 90.0f) s.cos_cutoff = 0.0f;
  s.exponent = light.exponent;
  return s;
}

std::vector<LightSource> to_light_sources(std::span<const scene::Light> lights) {
  std::vector<LightSource> out;
  out.reserve(lights.size());
  for (const auto& l : lights) out.push_back(to_light_source(l));
  return out;
}

}  // namespace cgpipe::raster
