// The path tracer of pathtrace.hpp: the emitter list (area-weighted light selection), BSDF
// sampling and evaluation, the path loop with NEE + MIS (power heuristic, β = 2), and
// tile-parallel rendering with a Pcg32 stream per pixel (the image does not depend on the
// thread count).
#include "cgpipe/raytrace/pathtrace.hpp"

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <variant>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/progress.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/raytrace/fresnel.hpp"
#include "cgpipe/raytrace/intersect.hpp"

namespace cgpipe::raytrace {

PathtraceOptions PathtraceOptions::from_settings(const scene::RenderSettings& r) {
  PathtraceOptions o;
  o.spp = r.spp;
  o.max_depth = r.max_depth;
  return o;
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kPi = 3.14159265358979323846f;

float mean3(glm::vec3 c) { return (c.r + c.g + c.b) * (1.0f / 3.0f); }
float max3(glm::vec3 c) { return std::max(c.r, std::max(c.g, c.b)); }
bool finite3(glm::vec3 c) { return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b); }

// Orthonormal basis around unit n (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 2017).
void basis(glm::vec3 n, glm::vec3& t, glm::vec3& b) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float c = n.x * n.y * a;
  t = glm::vec3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
  b = glm::vec3(c, sign + n.y * n.y * a, -n.y);
}

// Direction with cos^k(θ) density about axis: pdf = (k+1)/(2π) cos^k θ (k = 1: Lambert's cos/π).
glm::vec3 sample_cos_power(glm::vec3 axis, float k, float u1, float u2) {
  const float cos_t = k == 1.0f ? std::sqrt(1.0f - u1) : std::pow(1.0f - u1, 1.0f / (k + 1.0f));  // 1 - u1 in (0, 1]
  const float sin_t = std::sqrt(std::max(0.0f, 1.0f - cos_t * cos_t));
  const float phi = 2.0f * kPi * u2;
  glm::vec3 t, b;
  basis(axis, t, b);
  return glm::normalize(sin_t * std::cos(phi) * t + sin_t * std::sin(phi) * b + cos_t * axis);
}

// Area in the world per unit area in object space at a point with world unit normal n_w,
// for x_w = M x_o: Nanson's formula dA_w = det(M) |M^-T n_o| dA_o = det(M) / |M^T n_w| dA_o.
double area_scale(const glm::dmat3& m, glm::dvec3 n_w) {
  return std::abs(glm::determinant(m)) / glm::length(glm::transpose(m) * n_w);
}

// One entry of the light distribution: a world triangle or an analytic sphere / box.
struct Emitter {
  enum Kind { Triangle, Sphere, Box } kind;
  glm::vec3 v0, e1, e2;     // triangle: v0 + b1 e1 + b2 e2 (world)
  glm::vec3 emission;
  int object;
  double object_area = 0;   // analytic: surface area in object space
  glm::dmat4 world_from_object{1.0};
  glm::dmat3 normal_from_object{1.0};
  glm::dmat3 linear{1.0};
  scene::PrimitiveShape shape;
};

struct LightSample {
  glm::vec3 point, normal, emission;
  float pdf_area;  // in the world, including the choice of the emitter
};

class Lights {
 public:
  explicit Lights(const scene::Scene& s)
      : s_(s), analytic_of_object_(s.objects.size(), -1), triangles_of_object_(s.objects.size(), 0) {
    for (size_t oi = 0; oi < s.objects.size(); ++oi) {
      const scene::Object& ob = s.objects[oi];
      if (traced_as_triangles(s, ob)) {
        triangles_of_object_[oi] = 1;
        // The triangles TraceScene traces (displaced ones too), when any of them emits.
        bool emits = mean3(s.materials[size_t(ob.material)].emission) > 0;
        for (int f : ob.mesh.face_materials) emits = emits || (f >= 0 && mean3(s.materials[size_t(f)].emission) > 0);
        if (!emits) continue;
        std::vector<WorldTriangle> tris;
        std::vector<glm::vec4> tangents;
        append_world_triangles(s, int(oi), tris, tangents);
        for (const WorldTriangle& t : tris) {
          const glm::vec3 le = s.materials[size_t(t.material)].emission;
          if (!(mean3(le) > 0)) continue;
          Emitter e{};
          e.kind = Emitter::Triangle;
          e.v0 = t.v[0];
          e.e1 = t.v[1] - t.v[0];
          e.e2 = t.v[2] - t.v[0];
          e.emission = le;
          e.object = int(oi);
          const double area = 0.5 * glm::length(glm::cross(glm::dvec3(e.e1), glm::dvec3(e.e2)));
          if (!(area > 0) || !std::isfinite(area)) continue;
          add(e, area * mean3(le));
        }
        continue;
      }
      const glm::vec3 le = s.materials[size_t(ob.material)].emission;
      if (!(mean3(le) > 0)) continue;
      Emitter e{};
      e.object = int(oi);
      e.emission = le;
      e.world_from_object = glm::dmat4(ob.world_from_object);
      e.linear = glm::dmat3(e.world_from_object);
      e.normal_from_object = glm::inverseTranspose(e.linear);
      e.shape = ob.shape;
      if (const auto* sp = std::get_if<scene::Sphere>(&ob.shape)) {
        e.kind = Emitter::Sphere;
        e.object_area = 4.0 * double(kPi) * double(sp->radius) * sp->radius;
      } else if (const auto* bx = std::get_if<scene::Box>(&ob.shape)) {
        e.kind = Emitter::Box;
        const glm::dvec3 d = glm::dvec3(bx->max) - glm::dvec3(bx->min);
        e.object_area = 2.0 * (d.x * d.y + d.y * d.z + d.z * d.x);
      } else {
        continue;  // planes, cylinders, tori: BSDF sampling only
      }
      // Selection weight ≈ world area · mean emission (any positive weight is unbiased).
      const double scale = std::cbrt(std::abs(glm::determinant(e.linear)));
      const double w = e.object_area * scale * scale * mean3(le);
      if (!(w > 0) || !std::isfinite(w)) continue;
      analytic_of_object_[oi] = int(emitters_.size());
      add(e, w);
    }
    for (double& c : cdf_) c /= total_;
    if (!cdf_.empty()) cdf_.back() = 1.0;
  }

  bool empty() const { return emitters_.empty(); }

  LightSample sample(float u0, float u1, float u2) const {
    const size_t i = std::min(size_t(std::upper_bound(cdf_.begin(), cdf_.end(), double(u0)) - cdf_.begin()),
                              emitters_.size() - 1);
    const Emitter& e = emitters_[i];
    LightSample ls;
    ls.emission = e.emission;
    if (e.kind == Emitter::Triangle) {
      const float su = std::sqrt(u1);
      ls.point = e.v0 + (1.0f - su) * e.e1 + (u2 * su) * e.e2;
      ls.normal = glm::normalize(glm::cross(e.e1, e.e2));
      ls.pdf_area = float(mean3(e.emission) / total_);  // (area·lum / total) / area
      return ls;
    }
    glm::dvec3 p, n;
    if (e.kind == Emitter::Sphere) {
      const auto& sp = std::get<scene::Sphere>(e.shape);
      const double z = 1.0 - 2.0 * u1, r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * double(kPi) * u2;
      n = glm::dvec3(r * std::cos(phi), r * std::sin(phi), z);
      p = glm::dvec3(sp.center) + double(sp.radius) * n;
    } else {
      const auto& bx = std::get<scene::Box>(e.shape);
      const glm::dvec3 lo(bx.min), hi(bx.max), d = hi - lo;
      const double faces[3] = {d.y * d.z, d.z * d.x, d.x * d.y};  // faces normal to x, y, z (two each)
      double pick = double(u1) * (faces[0] + faces[1] + faces[2]);
      int axis = 0;
      while (axis < 2 && pick >= faces[axis]) pick -= faces[axis++];
      const double f = std::clamp(pick / faces[axis], 0.0, 1.0);  // reuse: side in [0, .5), offset
      const bool high = f >= 0.5;
      const double a = high ? 2.0 * f - 1.0 : 2.0 * f;
      const int ax1 = (axis + 1) % 3, ax2 = (axis + 2) % 3;
      p = lo;
      p[axis] = high ? hi[axis] : lo[axis];
      p[ax1] = lo[ax1] + a * d[ax1];
      p[ax2] = lo[ax2] + double(u2) * d[ax2];
      n = glm::dvec3(0);
      n[axis] = high ? 1.0 : -1.0;
    }
    const glm::dvec3 nw = glm::normalize(e.normal_from_object * n);
    ls.point = glm::vec3(glm::dvec3(e.world_from_object * glm::dvec4(p, 1.0)));
    ls.normal = glm::vec3(nw);
    ls.pdf_area = float(weight_[i] / total_ / (e.object_area * area_scale(e.linear, nw)));
    return ls;
  }

  // The area density sample() would give the surface point of `hit` (0: not sampled).
  float pdf_area(const Hit& hit) const {
    if (triangles_of_object_[size_t(hit.object)]) return float(mean3(s_.materials[size_t(hit.material)].emission) / total_);
    const int i = analytic_of_object_[size_t(hit.object)];
    if (i < 0) return 0;
    const Emitter& e = emitters_[size_t(i)];
    return float(weight_[size_t(i)] / total_ /
                 (e.object_area * area_scale(e.linear, glm::dvec3(hit.geometric_normal))));
  }

 private:
  void add(const Emitter& e, double w) {
    emitters_.push_back(e);
    weight_.push_back(w);
    total_ += w;
    cdf_.push_back(total_);
  }

  const scene::Scene& s_;
  std::vector<Emitter> emitters_;
  std::vector<double> weight_, cdf_;
  double total_ = 0;
  std::vector<int> analytic_of_object_;
  std::vector<char> triangles_of_object_;  // traced as triangles (TraceScene's)
};

// The material at a hit, with its lobe weights.
struct Surface {
  glm::vec3 n, ng;  // shading and geometric normals on the side of wo
  glm::vec3 wo;
  glm::vec3 kd, ks;  // kd after its texture
  float shininess;
  float w_d, w_g, w_m, w_t, w_sum;
  float reflect, transmit, ior;
  bool entering;

  float p_nondelta() const { return w_sum > 0 ? (w_d + w_g) / w_sum : 0; }
  glm::vec3 mirror() const { return glm::normalize(2.0f * glm::dot(n, wo) * n - wo); }

  // f(wo, wi)·|n·wi| of the diffuse + glossy lobes, and their mixture sampling pdf.
  glm::vec3 eval(glm::vec3 wi, float& pdf) const {
    pdf = 0;
    const float cos_i = glm::dot(n, wi);
    if (!(cos_i > 0) || !(glm::dot(ng, wi) > 0) || !(w_d + w_g > 0)) return glm::vec3(0);
    const float pd = w_d / (w_d + w_g), pg = 1.0f - pd;
    glm::vec3 f = kd * (1.0f / kPi);
    pdf = pd * cos_i / kPi;
    if (w_g > 0) {
      // Zero outside the lobe's hemisphere (also for shininess 0, where 0^0 would give 1):
      // exactly the directions sample_cos_power generates.
      const float c = glm::dot(mirror(), wi);
      const float lobe = c > 0 ? std::pow(c, shininess) : 0.0f;
      f += ks * ((shininess + 2.0f) / (2.0f * kPi) * lobe);
      pdf += pg * (shininess + 1.0f) / (2.0f * kPi) * lobe;
    }
    return f * cos_i;
  }
};

inline float power_heuristic(float a, float b) {
  const float a2 = a * a, b2 = b * b;
  return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0f;
}

class PathTracer {
 public:
  PathTracer(const TraceScene& ts, const scene::Scene& s, const PathtraceOptions& opt, const Lights& lights)
      : ts_(ts), s_(s), opt_(opt), lights_(lights) {}

  RayStats stats;

  glm::vec3 escaped(glm::vec3 d) const {
    return s_.environment ? scene::sample_environment(*s_.environment, d) : s_.image.background;
  }

  bool occluded(glm::vec3 p, glm::vec3 p_error, glm::vec3 ng, glm::vec3 wi, float dist) {
    ++stats.shadow;
    Ray r{offset_ray_origin(p, p_error, ng, wi), wi};
    Hit h;
    const float t_max = std::isinf(dist) ? kInf : glm::length(p + wi * dist - r.origin) * (1.0f - 1e-3f);
    return ts_.intersect(r, t_max, h);
  }

  glm::vec3 radiance(Ray ray, Pcg32& rng) {
    ++stats.primary;
    glm::vec3 L(0), beta(1);
    bool specular = true;  // the last bounce was a delta lobe (or the camera)
    float q_bsdf = 0;       // density of the last non-delta bounce (times its lobe choice)
    for (int depth = 0;; ++depth) {
      Hit hit;
      if (!ts_.intersect(ray, kInf, hit)) {
        L += beta * escaped(ray.direction);
        break;
      }
      const scene::Material& m = s_.materials[size_t(hit.material)];
      if (m.emission.r > 0 || m.emission.g > 0 || m.emission.b > 0) {
        float w = 1;
        if (!specular) {
          const float pa = lights_.empty() ? 0.0f : lights_.pdf_area(hit);
          if (pa > 0) {
            if (opt_.light_sampling == LightSampling::NeeOnly) w = 0;
            else if (opt_.light_sampling == LightSampling::Mis) {
              const float cos_l = std::abs(glm::dot(hit.geometric_normal, ray.direction));
              const float pdf_l = cos_l > 0 ? pa * hit.t * hit.t / cos_l : kInf;
              w = std::isinf(pdf_l) ? 0.0f : power_heuristic(q_bsdf, pdf_l);
            }
          }
        }
        L += w * beta * m.emission;
      }
      if (depth > opt_.max_depth) break;
      stats.max_depth_reached = std::max(stats.max_depth_reached, depth);

      Surface sf = surface(hit, m, ray.direction);
      if (!(sf.w_sum > 0)) break;
      const float p_nd = sf.p_nondelta();

      // Next-event estimation at non-delta surfaces.
      if (p_nd > 0) {
        for (const scene::Light& light : s_.lights) L += beta * delta_light(light, hit, sf);
        if (!lights_.empty() && opt_.light_sampling != LightSampling::BsdfOnly) {
          const float u0 = rng.uniform_float(), u1 = rng.uniform_float(), u2 = rng.uniform_float();
          const LightSample ls = lights_.sample(u0, u1, u2);
          glm::vec3 wi = ls.point - hit.point;
          const float dist = glm::length(wi);
          if (dist > 0) {
            wi /= dist;
            const float cos_l = std::abs(glm::dot(ls.normal, wi));
            float pdf_s = 0;
            const glm::vec3 fc = sf.eval(wi, pdf_s);
            if (cos_l > 0 && (fc.r > 0 || fc.g > 0 || fc.b > 0) &&
                !occluded(hit.point, hit.p_error, sf.ng, wi, dist)) {
              const float pdf_l = ls.pdf_area * dist * dist / cos_l;
              const float w =
                  opt_.light_sampling == LightSampling::Mis ? power_heuristic(pdf_l, p_nd * pdf_s) : 1.0f;
              const glm::vec3 c = beta * fc * ls.emission * (w / pdf_l);
              if (finite3(c)) L += c;
            }
          }
        }
      }

      // Sample the next direction: choose a lobe by weight.
      float u = rng.uniform_float() * sf.w_sum;
      const float u1 = rng.uniform_float(), u2 = rng.uniform_float();
      glm::vec3 wi;
      bool refracted = false;
      if (u < sf.w_d + sf.w_g) {
        // Reuse u (uniform in [0, w_d + w_g)) to pick diffuse or glossy inside the mixture.
        wi = u < sf.w_d ? sample_cos_power(sf.n, 1.0f, u1, u2) : sample_cos_power(sf.mirror(), sf.shininess, u1, u2);
        float pdf = 0;
        const glm::vec3 fc = sf.eval(wi, pdf);
        if (!(pdf > 0)) break;
        beta *= fc / (p_nd * pdf);
        q_bsdf = p_nd * pdf;
        specular = false;
      } else if (u < sf.w_d + sf.w_g + sf.w_m) {
        wi = sf.mirror();
        if (!(glm::dot(wi, sf.ng) > 0)) break;
        beta *= sf.reflect / (sf.w_m / sf.w_sum);
        specular = true;
      } else {
        const float cos_i = glm::dot(sf.wo, sf.n);
        const float eta = sf.entering ? 1.0f / sf.ior : sf.ior;
        float cos_t = 0;
        const float F = fresnel_dielectric(std::max(cos_i, 0.0f), eta, cos_t);
        if (u1 < F) {
          wi = sf.mirror();
        } else {
          wi = glm::normalize(-eta * sf.wo + (eta * cos_i - cos_t) * sf.n);
          refracted = true;
        }
        beta *= sf.transmit / (sf.w_t / sf.w_sum);
        specular = true;
      }
      if (!finite3(beta) || !(max3(beta) > 0)) break;
      if (refracted) ++stats.refracted;
      else ++stats.reflected;
      // Russian roulette: continue with probability min(1, max β), unbiased by the division.
      if (depth + 1 >= opt_.rr_depth) {
        const float q = std::min(1.0f, max3(beta));
        if (rng.uniform_float() >= q) break;
        beta /= q;
      }
      ray = Ray{offset_ray_origin(hit.point, hit.p_error, sf.ng, wi), wi};
    }
    return L;
  }

 private:
  Surface surface(const Hit& hit, const scene::Material& m, glm::vec3 d) const {
    Surface sf;
    sf.wo = -d;
    sf.entering = glm::dot(d, hit.geometric_normal) < 0;
    sf.ng = sf.entering ? hit.geometric_normal : -hit.geometric_normal;
    const glm::vec3 n = mapped_normal(m, hit);  // after the bump or normal map
    sf.n = sf.entering ? n : -n;
    glm::vec3 tex(1.0f);
    if (m.kd_map) tex = scene::sample(*m.kd_map, m.sampler, hit.uv);
    sf.kd = glm::max(m.kd * tex, glm::vec3(0));
    sf.ks = glm::max(m.ks, glm::vec3(0));
    sf.shininess = std::max(0.0f, m.shininess);
    sf.w_d = mean3(sf.kd);
    sf.w_g = mean3(sf.ks);
    sf.reflect = std::max(0.0f, m.reflect);
    sf.transmit = std::max(0.0f, m.transmit);
    sf.w_m = sf.reflect;
    sf.w_t = sf.transmit;
    sf.ior = m.ior;
    sf.w_sum = sf.w_d + sf.w_g + sf.w_m + sf.w_t;
    return sf;
  }

  // A point, spot or directional light as a delta light: radiant intensity π·Ld (so a
  // Lambertian surface reflects kd·Ld·cosθ·att·spot, Whitted's diffuse term).
  glm::vec3 delta_light(const scene::Light& light, const Hit& hit, const Surface& sf) {
    if (light.type == scene::LightType::Ambient) return glm::vec3(0);
    glm::vec3 wi;
    float dist = kInf;
    if (light.type == scene::LightType::Directional) {
      wi = -light.direction;
    } else {
      wi = light.position - hit.point;
      dist = glm::length(wi);
      if (!(dist > 0)) return glm::vec3(0);
      wi /= dist;
    }
    const float factor = scene::light_attenuation(light, dist) * scene::spot_factor(light, wi);
    if (!(factor > 0)) return glm::vec3(0);
    float pdf = 0;
    const glm::vec3 fc = sf.eval(wi, pdf);
    if (!(fc.r > 0 || fc.g > 0 || fc.b > 0)) return glm::vec3(0);
    if (occluded(hit.point, hit.p_error, sf.ng, wi, dist)) return glm::vec3(0);
    return fc * light.diffuse * (kPi * factor);
  }

  const TraceScene& ts_;
  const scene::Scene& s_;
  const PathtraceOptions& opt_;
  const Lights& lights_;
};

}  // namespace

RenderResult render_pathtrace(const TraceScene& ts, const scene::Scene& s, const PathtraceOptions& opt) {
  const int w = s.image.width, h = s.image.height;
  if (opt.spp < 1) fail("pathtrace: spp must be at least 1 (got {})", opt.spp);
  if (opt.max_depth < 0) fail("pathtrace: max_depth must be >= 0 (got {})", opt.max_depth);
  CGPIPE_CHECK(opt.tile_size >= 1);
  RenderResult out;
  out.color.reset(w, h, 3);
  out.depth.reset(w, h, 1, kInf);
  out.normal.reset(w, h, 3);
  out.albedo.reset(w, h, 3);
  const Lights lights(s);
  const int tile = opt.tile_size;
  const int tx = (w + tile - 1) / tile, ty = (h + tile - 1) / tile;
  const int spp = opt.spp;
  const int root_n = int(std::lround(std::sqrt(double(spp))));
  const bool square = root_n * root_n == spp;
  const Pcg32 root(opt.seed);
  const glm::vec3 forward = s.camera.forward();
  std::vector<RayStats> tile_stats(size_t(tx) * size_t(ty));
  const CameraRays camera_ray(s.camera, w, h);
  parallel_for(int64_t(tx) * ty, 1, [&](int64_t b, int64_t e) {
    PathTracer tracer(ts, s, opt, lights);
    std::vector<int> perm(square ? 0 : size_t(spp));
    for (int64_t t = b; t < e; ++t) {
      tracer.stats = RayStats{};
      const int x0 = int(t % tx) * tile, y0 = int(t / tx) * tile;
      for (int y = y0; y < std::min(h, y0 + tile); ++y)
        for (int x = x0; x < std::min(w, x0 + tile); ++x) {
          Pcg32 rng = root.split(uint64_t(y) * uint64_t(w) + uint64_t(x));
          if (!square) {  // N-rooks: row stratum perm[k] for column stratum k
            std::iota(perm.begin(), perm.end(), 0);
            for (int k = spp - 1; k > 0; --k) std::swap(perm[size_t(k)], perm[size_t(rng.uniform_int(0, k))]);
          }
          glm::dvec3 sum(0);
          for (int k = 0; k < spp; ++k) {
            double sx = 0.5, sy = 0.5;
            if (opt.jitter) {
              const double jx = rng.uniform_double(), jy = rng.uniform_double();
              if (square) sx = ((k % root_n) + jx) / root_n, sy = ((k / root_n) + jy) / root_n;
              else sx = (k + jx) / spp, sy = (perm[size_t(k)] + jy) / spp;
            }
            const glm::vec3 c = tracer.radiance(camera_ray(x + sx, y + sy), rng);
            if (finite3(c)) sum += glm::dvec3(c);
          }
          sum /= double(spp);
          float* px = out.color.pixel(x, y);
          px[0] = float(sum.r), px[1] = float(sum.g), px[2] = float(sum.b);
          // AOVs from the pixel center ray (not counted in the stats).
          Hit hit;
          if (ts.intersect(camera_ray(x + 0.5, y + 0.5), kInf, hit)) {
            const scene::Material& m = s.materials[size_t(hit.material)];
            glm::vec3 tex(1.0f);
            if (m.kd_map) tex = scene::sample(*m.kd_map, m.sampler, hit.uv);
            out.depth.at(x, y) = glm::dot(hit.point - s.camera.eye, forward);
            const glm::vec3 n = mapped_normal(m, hit);
            for (int c = 0; c < 3; ++c) {
              out.normal.at(x, y, c) = n[c];
              out.albedo.at(x, y, c) = (m.kd * tex)[c];
            }
          }
        }
      tile_stats[size_t(t)] = tracer.stats;
      if (opt.progress) opt.progress->add(1);
    }
  });
  for (const RayStats& st : tile_stats) out.stats.add(st);
  return out;
}

RenderResult render_pathtrace_progressive(const TraceScene& ts, const scene::Scene& s, const PathtraceOptions& opt,
                                          int passes, const std::function<void(const ImageF&, int)>& on_pass) {
  if (passes < 1 || passes > opt.spp) fail("pathtrace: passes must be in [1, spp = {}] (got {})", opt.spp, passes);
  RenderResult out;
  std::vector<double> sum;
  int done = 0;
  for (int p = 0; p < passes; ++p) {
    PathtraceOptions po = opt;
    po.spp = opt.spp / passes + (p < opt.spp % passes ? 1 : 0);
    // Pass 0 is render_pathtrace's own stream; later passes get unrelated ones.
    po.seed = p == 0 ? opt.seed : Pcg32(opt.seed).split(uint64_t(p)).next_u64();
    RenderResult r = render_pathtrace(ts, s, po);
    if (p == 0) {
      sum.assign(r.color.values().size(), 0.0);
      out = std::move(r);
    } else {
      out.stats.add(r.stats);
      std::swap(out.color, r.color);  // out.color holds this pass; r.color the old mean (overwritten below)
    }
    done += po.spp;
    float* c = out.color.values().data();
    for (size_t i = 0; i < sum.size(); ++i) {
      sum[i] += double(c[i]) * po.spp;
      c[i] = float(sum[i] / done);
    }
    if (on_pass) on_pass(out.color, done);
  }
  return out;
}

RenderResult render_pathtrace(const scene::Scene& s, const PathtraceOptions& opt) {
  TraceScene ts(s);
  return render_pathtrace(ts, s, opt);
}

}  // namespace cgpipe::raytrace
