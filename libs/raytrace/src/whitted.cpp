// The Whitted recursion, tile-parallel rendering with stratified supersampling, the AOVs
// and the ray-tree recorder behind --trace-pixel.
#include "cgpipe/raytrace/whitted.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <bit>
#include <optional>
#include <cmath>
#include <limits>
#include <memory>
#include <new>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/progress.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/raster/lighting.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raytrace/fresnel.hpp"
#include "cgpipe/raytrace/intersect.hpp"

namespace cgpipe::raytrace {

WhittedOptions WhittedOptions::from_settings(const scene::RenderSettings& r) {
  WhittedOptions o;
  o.max_depth = r.max_depth;
  o.min_weight = r.min_weight;
  o.reflection = r.reflection;
  o.aa = r.aa;
  return o;
}

void RayStats::add(const RayStats& o) {
  primary += o.primary;
  shadow += o.shadow;
  reflected += o.reflected;
  refracted += o.refracted;
  max_depth_reached = std::max(max_depth_reached, o.max_depth_reached);
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

enum class RayKind { Primary, Reflected, Refracted };
const char* kind_name(RayKind k) {
  return k == RayKind::Primary ? "primary" : k == RayKind::Reflected ? "reflected" : "refracted";
}

json::Value vec_json(glm::vec3 v) {
  json::Value::Array a;
  for (int i = 0; i < 3; ++i) a.push_back(json::Value(double(v[i])));
  return json::Value(std::move(a));
}

// light_needs_shadow_ray with d = L.position - p and dist = |d| given (positional lights).
bool needs_shadow_ray(const raster::LightSource& L, glm::vec3 d, float dist, glm::vec3 n) {
  // The same float operations as evaluate_lighting's per-light factors, so the same decisions.
  if (L.type == raster::LightType::Ambient) return false;
  glm::vec3 l;
  float att = 1.0f;
  if (L.type == raster::LightType::Directional) {
    l = -L.direction;
  } else {
    l = dist > 0 ? d * (1.0f / dist) : n;
    const float denom = L.attenuation.x + L.attenuation.y * dist + L.attenuation.z * dist * dist;
    att = denom > 0 ? 1.0f / denom : 0.0f;
  }
  if (!std::isfinite(att)) return true;  // inf · 0 is not 0: leave it to the lighting
  if (att == 0.0f) return false;
  if (L.type == raster::LightType::Spot && L.cos_cutoff > -1.0f && !(glm::dot(-l, L.direction) >= L.cos_cutoff))
    return false;
  return !(glm::dot(n, l) <= 0.0f);  // the diffuse term's max(n·l, 0) and the specular's n·l > 0
}

struct FirstHit {
  bool hit = false;
  float depth = kInf;
  glm::vec3 normal{0}, albedo{0};
};

class Tracer {
 public:
  Tracer(const TraceScene& ts, const scene::Scene& s, const WhittedOptions& opt)
      : ts_(ts), s_(s), opt_(opt), lights_(raster::to_light_sources(s.lights)), shadow_(lights_.size(), 1.0f) {
    seen_.reserve(64);
    forward_ = s.camera.forward();
  }

  RayStats stats;

  // Radiance along `ray`; `depth` bounces so far; `rec` (optional) receives the ray tree.
  glm::vec3 trace(const Ray& ray, RayKind kind, int depth, float weight, json::Value* rec, FirstHit* first) {
    count(kind, depth);
    // Storage without Hit's zero-fill (a rep stos per ray): a successful intersect writes
    // every field and a miss reads none. The bytes implicitly create the Hit (C++20).
    alignas(Hit) unsigned char hit_bytes[sizeof(Hit)];
    Hit& hit = *std::launder(reinterpret_cast<Hit*>(hit_bytes));
    const bool found = std::isfinite(ray.direction.x + ray.direction.y + ray.direction.z) &&
                       std::isfinite(ray.origin.x + ray.origin.y + ray.origin.z) && ts_.intersect(ray, kInf, hit);
    if (rec) {
      *rec = json::Value::object();
      rec->set("kind", kind_name(kind));
      rec->set("depth", depth);
      rec->set("origin", vec_json(ray.origin));
      rec->set("direction", vec_json(ray.direction));
      rec->set("weight", double(weight));
    }
    if (!found) {
      glm::vec3 c = s_.environment ? scene::sample_environment(*s_.environment, ray.direction) : s_.image.background;
      if (rec) {
        rec->set("hit", nullptr);
        rec->set("color", vec_json(c));
        rec->set("children", json::Value::Array{});
      }
      return c;
    }
    const scene::Material& m = s_.materials[size_t(hit.material)];
    const glm::vec3 d = ray.direction;
    const bool entering = glm::dot(d, hit.geometric_normal) < 0;
    // Two-sided lighting: the normal facing the incoming ray (after the bump or normal map,
    // which tilts the outward normal).
    const glm::vec3 n_mapped = m.normal_map || m.bump_map ? mapped_normal(m, hit) : hit.shading_normal;
    glm::vec3 n = entering ? n_mapped : -n_mapped;
    glm::vec3 tex(1.0f);
    if (m.kd_map) tex = scene::sample(*m.kd_map, m.sampler, hit.uv);
    if (first) record_first(hit, m, n_mapped, tex, *first);
    // Shadow rays: s_i per light, from the point offset toward the light.
    const glm::vec3 ng_facing = entering ? hit.geometric_normal : -hit.geometric_normal;
    for (size_t i = 0; i < lights_.size(); ++i) {
      const raster::LightSource& L = lights_[i];
      if (L.type == raster::LightType::Ambient) continue;
      glm::vec3 to_light;
      float dist = kInf;
      const bool positional = L.type != raster::LightType::Directional;
      const glm::vec3 dl = positional ? L.position - hit.point : glm::vec3(0);
      const float dl_len = positional ? glm::length(dl) : 0.0f;
      if (!needs_shadow_ray(L, dl, dl_len, n)) {
        shadow_[i] = 0.0f;  // (unused: the light's term is 0 for any factor)
        continue;
      }
      if (!positional) {
        to_light = -L.direction;
      } else {
        dist = dl_len;
        to_light = dist > 0 ? dl / dist : glm::vec3(0, 1, 0);
      }
      ++stats.shadow;
      Ray sr{offset_ray_origin(hit.point, hit.p_error, hit.geometric_normal, to_light), to_light};
      float t_max = std::isinf(dist) ? kInf : glm::length(L.position - sr.origin);
      shadow_[i] = ts_.transmittance(sr, t_max, seen_);
    }
    raster::SurfaceMaterial sm{m.ka, m.kd, m.ks, m.emission, m.shininess};
    raster::LightingInput in{hit.point, n, hit.point - d};  // v = -dir (eye one unit back along the ray)
    const raster::Reflection refl =
        opt_.reflection == scene::Reflection::Phong ? raster::Reflection::Phong : raster::Reflection::BlinnPhong;
    const glm::vec3 local = raster::evaluate_lighting(in, sm, lights_, refl, shadow_).total(tex);
    glm::vec3 color = local;
    // The ray tree's children, only when recording (no JSON values built or destroyed per ray
    // otherwise).
    std::optional<json::Value::Array> children;
    if (rec) children.emplace();
    if (depth < opt_.max_depth) {
      // Child rays leave by the mapped normal while it faces the ray; where a bump tilts it
      // away, by the interpolated one.
      glm::vec3 nc = n;
      float cos_i = -glm::dot(d, nc);
      if (!(cos_i > 0) && n_mapped != hit.shading_normal) {
        nc = entering ? hit.shading_normal : -hit.shading_normal;
        cos_i = -glm::dot(d, nc);
      }
      const glm::vec3 r_dir = glm::normalize(d + 2 * cos_i * nc);
      auto child = [&](RayKind k, glm::vec3 dir, float factor) {
        const float w = weight * factor;
        if (!(factor > 0) || !(w >= opt_.min_weight)) return;
        Ray cr{offset_ray_origin(hit.point, hit.p_error, ng_facing, dir), dir};
        if (!rec) {
          color += factor * trace(cr, k, depth + 1, w, nullptr, nullptr);
          return;
        }
        json::Value sub;
        color += factor * trace(cr, k, depth + 1, w, &sub, nullptr);
        children->push_back(std::move(sub));
      };
      // An environment-mapped material mirrors as the rasterizer's environment map does:
      // weight `reflect`, or 1 when that is 0 (the reflected ray sees the environment where
      // it escapes).
      const float reflect = m.environment && s_.environment && !(m.reflect > 0) ? 1.0f : m.reflect;
      if (m.transmit > 0 && m.fresnel) {
        // Fresnel: transmit splits into transmit·F reflected (one ray with the mirror part)
        // and transmit·(1 - F) refracted; F = 1 at total internal reflection.
        const float eta = entering ? 1.0f / m.ior : m.ior;
        const FresnelReflectance fr = fresnel_reflectance(std::clamp(cos_i, 0.0f, 1.0f), eta);
        const bool tir = fr.total;
        const float F = tir ? 1.0f : fr.unpolarized();
        if (rec) rec->set("fresnel", double(F));
        const size_t before = rec ? children->size() : 0;
        child(RayKind::Reflected, r_dir, reflect + m.transmit * F);
        if (tir) {
          if (rec && children->size() > before) children->back().set("tir", true);
        } else {
          glm::vec3 t_dir = glm::normalize(eta * d + (eta * cos_i - fr.cos_t) * nc);
          child(RayKind::Refracted, t_dir, m.transmit * (1 - F));
        }
      } else {
        child(RayKind::Reflected, r_dir, reflect);
        if (m.transmit > 0) {
          const float eta = entering ? 1.0f / m.ior : m.ior;
          const float sin2_t = eta * eta * std::max(0.0f, 1 - cos_i * cos_i);
          if (sin2_t >= 1) {
            child(RayKind::Reflected, r_dir, m.transmit);  // total internal reflection
            if (rec && !children->empty()) children->back().set("tir", true);
          } else {
            const float cos_t = std::sqrt(1 - sin2_t);
            glm::vec3 t_dir = glm::normalize(eta * d + (eta * cos_i - cos_t) * nc);
            child(RayKind::Refracted, t_dir, m.transmit);
          }
        }
      }
    }
    if (rec) {
      json::Value h = json::Value::object();
      h.set("t", double(hit.t));
      h.set("object", hit.object);
      h.set("point", vec_json(hit.point));
      h.set("normal", vec_json(n));
      rec->set("hit", std::move(h));
      rec->set("local", vec_json(local));
      rec->set("color", vec_json(color));
      rec->set("children", json::Value(std::move(*children)));
    }
    return color;
  }

  // The AOVs of `ray`'s first hit alone (no shading, no shadow rays, not counted): what trace()
  // records in `first` for the same ray.
  void first_hit(const Ray& ray, FirstHit& first) {
    Hit hit;
    if (!(std::isfinite(ray.direction.x + ray.direction.y + ray.direction.z) &&
          std::isfinite(ray.origin.x + ray.origin.y + ray.origin.z) && ts_.intersect(ray, kInf, hit)))
      return;
    const scene::Material& m = s_.materials[size_t(hit.material)];
    glm::vec3 tex(1.0f);
    if (m.kd_map) tex = scene::sample(*m.kd_map, m.sampler, hit.uv);
    record_first(hit, m, mapped_normal(m, hit), tex, first);
  }

 private:
  void record_first(const Hit& hit, const scene::Material& m, glm::vec3 n_mapped, glm::vec3 tex, FirstHit& first) {
    first.hit = true;
    first.depth = glm::dot(hit.point - s_.camera.eye, forward_);
    first.normal = n_mapped;
    first.albedo = m.kd * tex;
  }

  void count(RayKind k, int depth) {
    if (k == RayKind::Primary) ++stats.primary;
    else if (k == RayKind::Reflected) ++stats.reflected;
    else ++stats.refracted;
    stats.max_depth_reached = std::max(stats.max_depth_reached, depth);
  }

  const TraceScene& ts_;
  const scene::Scene& s_;
  const WhittedOptions& opt_;
  std::vector<raster::LightSource> lights_;
  std::vector<float> shadow_;
  std::vector<int> seen_;
  glm::vec3 forward_;
};

}  // namespace

bool light_needs_shadow_ray(const raster::LightSource& L, glm::vec3 p, glm::vec3 n) {
  const bool positional = L.type != raster::LightType::Directional;
  const glm::vec3 d = positional ? L.position - p : glm::vec3(0);
  return needs_shadow_ray(L, d, positional ? glm::length(d) : 0.0f, n);
}

RenderResult render_whitted(const TraceScene& ts, const scene::Scene& s, const WhittedOptions& opt) {
  const int w = s.image.width, h = s.image.height;
  CGPIPE_CHECK(opt.tile_size >= 1);
  RenderResult out;
  out.color.reset_uninitialized(w, h, 3);  // every pixel is written below
  const bool aovs = opt.aovs;
  if (aovs) {
    out.depth.reset(w, h, 1, kInf);
    out.normal.reset(w, h, 3);
    out.albedo.reset(w, h, 3);
  }
  const int tile = opt.tile_size;
  const int tx = (w + tile - 1) / tile, ty = (h + tile - 1) / tile;
  glm::ivec2 grid(1, 1);
  if (opt.aa.method != scene::AaMethod::None && opt.aa.samples > 1) grid = raster::ssaa_grid(opt.aa.samples);
  const Pcg32 root(opt.seed);
  // Sample offsets (i + u) / grid: for power-of-two grids (2x2, 4x4, ...) the same value by a
  // multiplication (1 / grid is exact then).
  const bool pow2 = std::has_single_bit(unsigned(grid.x)) && std::has_single_bit(unsigned(grid.y));
  const double inv_gx = 1.0 / grid.x, inv_gy = 1.0 / grid.y;
  std::vector<RayStats> tile_stats(size_t(tx) * size_t(ty));
  const CameraRays camera_ray(s.camera, w, h);
  parallel_for(int64_t(tx) * ty, 1, [&](int64_t b, int64_t e) {
    Tracer tracer(ts, s, opt);
    for (int64_t t = b; t < e; ++t) {
      tracer.stats = RayStats{};
      const int x0 = int(t % tx) * tile, y0 = int(t / tx) * tile;
      for (int y = y0; y < std::min(h, y0 + tile); ++y)
        for (int x = x0; x < std::min(w, x0 + tile); ++x) {
          glm::vec3 c(0);
          FirstHit first;
          if (grid.x * grid.y == 1) {
            c = tracer.trace(camera_ray(x + 0.5, y + 0.5), RayKind::Primary, 0, 1.0f, nullptr, aovs ? &first : nullptr);
          } else {
            Pcg32 rng = root.split(uint64_t(y) * uint64_t(w) + uint64_t(x));
            for (int j = 0; j < grid.y; ++j)
              for (int i = 0; i < grid.x; ++i) {
                const double ux = i + rng.uniform_double();
                const double uy = j + rng.uniform_double();
                const double sx = x + (pow2 ? ux * inv_gx : ux / grid.x);
                const double sy = y + (pow2 ? uy * inv_gy : uy / grid.y);
                c += tracer.trace(camera_ray(sx, sy), RayKind::Primary, 0, 1.0f, nullptr, nullptr);
              }
            c /= float(grid.x * grid.y);
            // The AOVs are the pixel center's (its first hit only: no extra rays counted or shaded).
            if (aovs) tracer.first_hit(camera_ray(x + 0.5, y + 0.5), first);
          }
          float* px = out.color.pixel(x, y);
          px[0] = c.r, px[1] = c.g, px[2] = c.b;
          if (!aovs) continue;
          out.depth.at(x, y) = first.depth;
          for (int k = 0; k < 3; ++k) {
            out.normal.at(x, y, k) = first.normal[k];
            out.albedo.at(x, y, k) = first.albedo[k];
          }
        }
      tile_stats[size_t(t)] = tracer.stats;
      if (opt.progress) opt.progress->add(1);
    }
  });
  for (const RayStats& st : tile_stats) out.stats.add(st);
  return out;
}

RenderResult render_whitted(const scene::Scene& s, const WhittedOptions& opt) {
  TraceScene ts(s);
  return render_whitted(ts, s, opt);
}

json::Value trace_pixel(const TraceScene& ts, const scene::Scene& s, const WhittedOptions& opt, int x, int y) {
  Tracer tracer(ts, s, opt);
  json::Value tree;
  tracer.trace(camera_ray(s.camera, s.image.width, s.image.height, x + 0.5, y + 0.5), RayKind::Primary, 0, 1.0f,
               &tree, nullptr);
  json::Value out = json::Value::object();
  out.set("pixel", json::Value(json::Value::Array{json::Value(x), json::Value(y)}));
  json::Value st = json::Value::object();
  st.set("primary", int64_t(tracer.stats.primary));
  st.set("shadow", int64_t(tracer.stats.shadow));
  st.set("reflected", int64_t(tracer.stats.reflected));
  st.set("refracted", int64_t(tracer.stats.refracted));
  st.set("max_depth_reached", tracer.stats.max_depth_reached);
  out.set("rays", std::move(st));
  out.set("tree", std::move(tree));
  return out;
}

}  // namespace cgpipe::raytrace
