// The path tracer against independent definitions: furnace tests (closed emissive diffuse
// enclosures converge to the geometric series Le·Σ a^k, to Le/(1−a) without a depth cap;
// lossless mirror and glass in a uniform environment return it exactly), NEE-only, BSDF-only
// and MIS agree in the mean, the Cornell box's error falls as 1/sqrt(spp), a Lambertian plane
// under delta lights equals Whitted and kd·Ld·cosθ·att, and the image does not depend on the
// thread count. Tolerances are k standard errors estimated from the samples themselves.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/raytrace/pathtrace.hpp"
#include "cgpipe/raytrace/whitted.hpp"
#include "cgpipe/scene/primitives.hpp"
#include "test_scene_helpers.hpp"

namespace cgpipe::raytrace {
namespace {

struct Stats {
  double mean = 0, se = 0;  // over values that are i.i.d. estimates of one quantity
};

Stats stats_of(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= double(v.size());
  double var = 0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  var /= double(v.size() - 1);
  s.se = std::sqrt(var / double(v.size()));
  return s;
}

// Channel c of every pixel (each pixel of a furnace image estimates the same radiance).
std::vector<double> channel(const ImageF& img, int c) {
  std::vector<double> v;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) v.push_back(img.at(x, y, c));
  return v;
}

// A camera inside a closed enclosure whose every surface has albedo a and emission Le.
scene::Scene enclosure(const std::string& objects) {
  return testing::scene_from_json(R"({
    "image": {"width": 8, "height": 8, "background": [0, 0, 0]},
    "camera": {"eye": [0.1, 0.2, 0.05], "target": [0.3, -0.4, -1], "fov_y": 70},
    "materials": {"wall": {"kd": [0.5, 0.3, 0.7], "emission": [0.3, 0.2, 0.1]}},
    "objects": [)" + objects + "]}");
}

void expect_furnace(const scene::Scene& s, int max_depth, int spp, LightSampling ls);

void expect_furnace(const scene::Scene& s, int max_depth, int spp) {
  // Each strategy alone is unbiased: NEE-only shows an error in the light-sampling density,
  // BSDF-only one in the BSDF's, MIS one in the weights.
  for (LightSampling ls : {LightSampling::Mis, LightSampling::NeeOnly, LightSampling::BsdfOnly})
    expect_furnace(s, max_depth, spp, ls);
}

void expect_furnace(const scene::Scene& s, int max_depth, int spp, LightSampling ls) {
  PathtraceOptions opt;
  opt.spp = spp;
  opt.max_depth = max_depth;
  opt.light_sampling = ls;
  const RenderResult r = render_pathtrace(s, opt);
  const glm::vec3 a(0.5f, 0.3f, 0.7f), le(0.3f, 0.2f, 0.1f);
  for (int c = 0; c < 3; ++c) {
    // Paths see the emission of vertices 0..max_depth+1: Le·(1 + a + ... + a^(max_depth+1)).
    double expected = 0, ak = 1;
    for (int k = 0; k <= max_depth + 1; ++k, ak *= a[c]) expected += le[c] * ak;
    const Stats st = stats_of(channel(r.color, c));
    EXPECT_NEAR(st.mean, expected, 4 * st.se + 1e-4)
        << "channel " << c << " depth " << max_depth << " strategy " << int(ls);
    EXPECT_GT(st.se, 0.0);
    // And the estimate is not hopelessly noisy (NEE alone is, near the box's edges).
    EXPECT_LT(st.se, (ls == LightSampling::Mis ? 0.02 : 0.06) * expected);
  }
}

TEST(Pathtrace, FurnaceMeshBoxConvergesToGeometricSeries) {
  scene::Scene s = enclosure("");
  scene::Object box;
  box.kind = scene::ObjectKind::Mesh;
  box.mesh = scene::tessellate(scene::Box{glm::vec3(-1), glm::vec3(1)}, 16);  // 2x2 quads per face
  box.material = s.find_material("wall");
  s.objects.push_back(box);
  // Depth 64: a^66 < 1e-10 of the series, so this is Le / (1 - a).
  expect_furnace(s, 64, 64);
  expect_furnace(s, 2, 64);  // truncated: Le (1 + a + a^2 + a^3)
}

TEST(Pathtrace, FurnaceAnalyticEllipsoidAndBox) {
  // A sphere scaled non-uniformly: light sampling's object-to-world density (Nanson) matters.
  expect_furnace(enclosure(R"({"sphere": {"radius": 1.5}, "material": "wall",
                               "transform": [{"rotate": {"axis": [1, 1, 0], "angle": 30}}, {"scale": [1.4, 1, 0.7]}]})"),
                 64, 64);
  expect_furnace(enclosure(R"({"box": {"min": [-1, -0.5, -2], "max": [1.5, 1, 1]}, "material": "wall",
                               "transform": [{"rotate": {"axis": [0, 1, 0], "angle": 20}}, {"scale": [1, 1.3, 1]}]})"),
                 3, 64);
}

TEST(Pathtrace, LosslessMirrorAndGlassReturnTheEnvironment) {
  // kd = 0, reflect = 1 or transmit = 1: every path ends in the uniform background with
  // throughput exactly 1 (Fresnel picks reflection or refraction, both lossless).
  scene::Scene s = testing::scene_from_json(R"({
    "image": {"width": 12, "height": 8, "background": [0.7, 0.5, 0.3]},
    "camera": {"eye": [0, 0, 4], "target": [0, 0, 0], "fov_y": 50},
    "materials": {"glass": {"kd": [0, 0, 0], "transmit": 1, "ior": 1.5},
                  "mirror": {"kd": [0, 0, 0], "reflect": 1}},
    "objects": [{"sphere": {"center": [-0.8, 0, 0], "radius": 0.8}, "material": "glass"},
                {"box": {"min": [0.2, -0.6, -0.6], "max": [1.4, 0.6, 0.6]}, "material": "glass"},
                {"sphere": {"center": [0, 1.2, -1], "radius": 0.6}, "material": "mirror"}]})");
  PathtraceOptions opt;
  opt.spp = 16;
  opt.max_depth = 64;
  const RenderResult r = render_pathtrace(s, opt);
  int refracted_pixels = 0;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 12; ++x)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.color.at(x, y, c), s.image.background[c], 2e-5) << x << "," << y;
  EXPECT_GT(r.stats.refracted, 0u);
  EXPECT_GT(r.stats.reflected, 0u);
  (void)refracted_pixels;
}

TEST(Pathtrace, DiffuseAndGlossyLobesReflectTheirAlbedoUnderAUniformSky) {
  // Seen head-on (orthographic, straight down) under a sky of radiance 1, a Lambertian lobe
  // reflects kd and the normalized Phong lobe ks: ks (s+2)/2π ∫ cos^s θ cos θ dω = ks when the
  // lobe is centred on the normal (none of it below the horizon).
  for (const char* mat : {R"({"kd": [0.6, 0.6, 0.6]})", R"({"kd": [0, 0, 0], "ks": [0.7, 0.7, 0.7], "shininess": 10})",
                          R"({"kd": [0.2, 0.2, 0.2], "ks": [0.5, 0.5, 0.5], "shininess": 40})",
                          R"({"kd": [0, 0, 0], "ks": [0.5, 0.5, 0.5], "shininess": 0})"}) {
    const scene::Scene s = testing::scene_from_json(std::string(R"({
      "image": {"width": 8, "height": 8, "background": [1, 1, 1]},
      "camera": {"projection": "orthographic", "ortho_height": 0.5, "eye": [0, 2, 0], "target": [0, 0, 0],
                 "up": [0, 0, -1]},
      "materials": {"m": )") + mat + R"(},
      "objects": [{"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "m"}]})");
    PathtraceOptions opt;
    opt.spp = 64;
    const RenderResult r = render_pathtrace(s, opt);
    const Stats st = stats_of(channel(r.color, 0));
    const scene::Material& m = s.materials[size_t(s.find_material("m"))];
    EXPECT_NEAR(st.mean, m.kd.r + m.ks.r, 4 * st.se + 1e-5) << mat;
  }
}

TEST(Pathtrace, DielectricReflectsTheFresnelFraction) {
  // An orthographic camera looks at a glass half-space under a white sky; what refracts in is
  // absorbed by a black body inside. The mean is the unpolarized Fresnel reflectance, computed
  // here from Snell's law and the s/p amplitude coefficients (Hecht, Optics, 4.4).
  for (double deg : {0.0, 45.0, 75.0}) {
    const double th = deg * 3.14159265358979323846 / 180, n2 = 1.5;
    const double ci = std::cos(th), st = std::sin(th) / n2, ct = std::sqrt(1 - st * st);
    const double rs = (ci - n2 * ct) / (ci + n2 * ct), rp = (n2 * ci - ct) / (n2 * ci + ct);
    const double F = 0.5 * (rs * rs + rp * rp);
    scene::Scene s = testing::scene_from_json(R"({
      "image": {"width": 4, "height": 4, "background": [1, 1, 1]},
      "camera": {"projection": "orthographic", "ortho_height": 0.1, "eye": [0, 3, 0], "target": [0, 0, 0],
                 "up": [0, 0, -1]},
      "materials": {"glass": {"kd": [0, 0, 0], "transmit": 1, "ior": 1.5}, "black": {"kd": [0, 0, 0]}},
      "objects": [{"box": {"min": [-10, -10, -10], "max": [10, 0, 10]}, "material": "glass"},
                  {"box": {"min": [-9, -9, -9], "max": [9, -1, 9]}, "material": "black"}]})");
    s.camera.eye = glm::vec3(0, 3 * std::cos(th), 3 * std::sin(th));
    s.camera.up = glm::vec3(0, std::sin(th), -std::cos(th));
    PathtraceOptions opt;
    opt.spp = 1024;
    opt.max_depth = 4;
    const RenderResult r = render_pathtrace(s, opt);
    double mean = 0;
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) mean += r.color.at(x, y, 1) / 16.0;
    const double se = std::sqrt(F * (1 - F) / (16.0 * 1024));  // a Bernoulli(F) choice per sample
    EXPECT_NEAR(mean, F, 4 * se + 1e-6) << deg << " degrees";
  }
}

// A floor (`floor_json`: a diffuse, glossy or partly mirror material) lit by the emitters
// `lamps_json` and, when `mesh_lamp`, an emissive mesh box (triangles); the camera sees
// only the floor.
scene::Scene direct_light_scene(const std::string& floor_json, const std::string& lamps_json, bool mesh_lamp) {
  scene::Scene s = testing::scene_from_json(R"({
    "image": {"width": 8, "height": 8, "background": [0, 0, 0]},
    "camera": {"eye": [0, 0.3, 1.5], "target": [0, 0, 0.8], "fov_y": 40},
    "materials": {"floor": )" + floor_json + R"(,
                  "lamp": {"kd": [0, 0, 0], "emission": [4, 3.5, 3]}},
    "objects": [{"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor"})" + lamps_json + "]}");
  if (!mesh_lamp) return s;
  scene::Object box;
  box.kind = scene::ObjectKind::Mesh;
  box.mesh = scene::tessellate(scene::Box{glm::vec3(0.3f, 0.4f, -0.8f), glm::vec3(0.8f, 0.5f, -0.3f)}, 8);
  box.material = s.find_material("lamp");
  s.objects.push_back(box);
  return s;
}

void expect_strategies_agree(const std::string& floor_json, const std::string& lamps_json, bool mesh_lamp) {
  const scene::Scene s = direct_light_scene(floor_json, lamps_json, mesh_lamp);
  const TraceScene ts(s);
  // Per strategy: the image mean of 12 independent renders (different seeds) of direct light.
  auto run = [&](LightSampling ls) {
    std::vector<double> means;
    for (uint64_t seed = 1; seed <= 12; ++seed) {
      PathtraceOptions opt;
      opt.spp = 128;
      opt.max_depth = 0;
      opt.light_sampling = ls;
      opt.seed = seed * 7919 + uint64_t(ls);
      const RenderResult r = render_pathtrace(ts, s, opt);
      double sum = 0;
      for (float v : r.color.values()) sum += v;
      means.push_back(sum / double(r.color.values().size()));
    }
    return stats_of(means);
  };
  const Stats mis = run(LightSampling::Mis), nee = run(LightSampling::NeeOnly), bsdf = run(LightSampling::BsdfOnly);
  SCOPED_TRACE(floor_json);
  EXPECT_GT(mis.mean, 0.01);
  EXPECT_LT(mis.se, 0.02 * mis.mean);
  EXPECT_NEAR(nee.mean, mis.mean, 4 * std::hypot(nee.se, mis.se));
  EXPECT_NEAR(bsdf.mean, mis.mean, 4 * std::hypot(bsdf.se, mis.se));
  EXPECT_NEAR(bsdf.mean, nee.mean, 4 * std::hypot(bsdf.se, nee.se));
  // MIS is never much worse than the better of the two.
  EXPECT_LT(mis.se, 1.5 * std::min(nee.se, bsdf.se));
}

TEST(Pathtrace, NeeBsdfAndMisAgree) {
  // An ellipsoid (a rotated, non-uniformly scaled sphere) and a rotated analytic box.
  const std::string ellipsoid = R"(, {"sphere": {"center": [0, 0, 0], "radius": 0.25}, "material": "lamp",
      "transform": [{"translate": [-0.5, 0.5, -0.6]}, {"rotate": {"axis": [0, 0, 1], "angle": 40}},
                    {"scale": [2, 0.6, 1]}]})";
  const std::string box = R"(, {"box": {"min": [-0.3, -0.05, -0.2], "max": [0.3, 0.05, 0.2]}, "material": "lamp",
      "transform": [{"translate": [0.2, 0.6, -0.5]}, {"rotate": {"axis": [1, 0, 1], "angle": 30}}]})";
  expect_strategies_agree(R"({"kd": [0.6, 0.5, 0.4]})", "", true);
  expect_strategies_agree(R"({"kd": [0.05, 0.05, 0.05], "ks": [0.8, 0.8, 0.8], "shininess": 6})", ellipsoid, false);
  expect_strategies_agree(R"({"kd": [0.3, 0.3, 0.3], "ks": [0.3, 0.3, 0.3], "shininess": 20, "reflect": 0.3})",
                          box, true);
}

// examples/41-cornell-box/scene.json at a small size.
scene::Scene cornell(int size) {
  scene::Scene s = testing::scene_from_json(R"({
    "image": {"width": 16, "height": 16, "background": [0, 0, 0]},
    "camera": {"eye": [0, 1, 3.9], "target": [0, 1, 0], "fov_y": 38},
    "materials": {"white": {"kd": [0.73, 0.73, 0.73]}, "red": {"kd": [0.65, 0.05, 0.05]},
                  "green": {"kd": [0.12, 0.45, 0.15]},
                  "light": {"kd": [0.78, 0.78, 0.78], "emission": [14, 11, 7]}},
    "objects": [
      {"box": {"min": [-1, -0.05, -1], "max": [1, 0, 1]}, "material": "white"},
      {"box": {"min": [-1, 2, -1], "max": [1, 2.05, 1]}, "material": "white"},
      {"box": {"min": [-1, 0, -1.05], "max": [1, 2, -1]}, "material": "white"},
      {"box": {"min": [-1.05, 0, -1], "max": [-1, 2, 1]}, "material": "red"},
      {"box": {"min": [1, 0, -1], "max": [1.05, 2, 1]}, "material": "green"},
      {"box": {"min": [-0.25, 1.99, -0.25], "max": [0.25, 2, 0.25]}, "material": "light"},
      {"box": {"min": [-0.3, 0, -0.3], "max": [0.3, 0.6, 0.3]}, "material": "white",
       "transform": [{"translate": [0.35, 0, 0.3]}, {"rotate": {"axis": [0, 1, 0], "angle": -17}}]},
      {"box": {"min": [-0.3, 0, -0.3], "max": [0.3, 1.2, 0.3]}, "material": "white",
       "transform": [{"translate": [-0.35, 0, -0.35]}, {"rotate": {"axis": [0, 1, 0], "angle": 20}}]}]})");
  s.image.width = s.image.height = size;
  return s;
}

TEST(Pathtrace, CornellBoxErrorFallsAsInverseSqrtSpp) {
  const scene::Scene s = cornell(10);
  const TraceScene ts(s);
  PathtraceOptions ref_opt;
  ref_opt.spp = 1024;
  ref_opt.max_depth = 3;
  ref_opt.seed = 99;
  // Pixel centers only: then every pixel is a plain Monte Carlo estimate of the transport
  // integral, whose RMSE falls exactly as 1/sqrt(spp). (With the jittered pixel grid the
  // light's edges converge faster, ~spp^-3/4, as stratified sampling of a discontinuity does.)
  ref_opt.jitter = false;
  const ImageF ref = render_pathtrace(ts, s, ref_opt).color;
  std::vector<double> lx, ly;
  for (int spp : {4, 16, 64}) {
    // RMSE over pixels and channels, averaged over 3 seeds to steady the fit.
    double mse = 0;
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      PathtraceOptions opt = ref_opt;
      opt.spp = spp;
      opt.seed = seed;
      const ImageF img = render_pathtrace(ts, s, opt).color;
      for (size_t i = 0; i < img.values().size(); ++i) {
        const double d = double(img.values()[i]) - ref.values()[i];
        mse += d * d;
      }
    }
    mse /= 3.0 * double(ref.values().size());
    lx.push_back(std::log(double(spp)));
    ly.push_back(0.5 * std::log(mse));
  }
  // Least-squares slope of log RMSE against log spp.
  const double mx = (lx[0] + lx[1] + lx[2]) / 3, my = (ly[0] + ly[1] + ly[2]) / 3;
  double sxy = 0, sxx = 0;
  for (int i = 0; i < 3; ++i) sxy += (lx[i] - mx) * (ly[i] - my), sxx += (lx[i] - mx) * (lx[i] - mx);
  const double slope = sxy / sxx;
  EXPECT_NEAR(slope, -0.5, 0.15);
}

TEST(Pathtrace, LambertianPlaneUnderDeltaLightsMatchesWhittedAndAnalytic) {
  const scene::Scene s = testing::scene_from_json(R"({
    "image": {"width": 10, "height": 8, "background": [0, 0, 0]},
    "camera": {"eye": [0, 3, 2], "target": [0, 0, 0], "fov_y": 60},
    "lights": [{"type": "point", "position": [0.3, 2, 0.2], "color": [0.9, 0.8, 0.7], "attenuation": [1, 0.2, 0.1]},
               {"type": "spot", "position": [-1, 1.5, 0], "direction": [0.3, -1, 0], "cutoff": 40, "exponent": 3,
                "color": [0.2, 0.4, 0.3]},
               {"type": "directional", "direction": [-0.2, -1, -0.3], "color": [0.1, 0.1, 0.2]}],
    "materials": {"floor": {"ka": [0, 0, 0], "kd": [0.6, 0.5, 0.4]}},
    "objects": [{"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor"}]})");
  const TraceScene ts(s);
  PathtraceOptions opt;
  opt.spp = 1;
  opt.max_depth = 0;
  opt.jitter = false;  // the pixel center, like Whitted without AA
  const ImageF pt = render_pathtrace(ts, s, opt).color;
  WhittedOptions wo;
  wo.max_depth = 0;
  const ImageF wh = render_whitted(ts, s, wo).color;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 10; ++x) {
      // Analytic: Σ kd·Ld·cosθ·att·spot at the center ray's hit (shadows: nothing occludes).
      Hit hit;
      ASSERT_TRUE(ts.intersect(camera_ray(s.camera, 10, 8, x + 0.5, y + 0.5), 1e30f, hit));
      glm::vec3 expected(0);
      for (const scene::Light& L : s.lights) {
        glm::vec3 l = L.type == scene::LightType::Directional ? -L.direction : L.position - hit.point;
        const float d = glm::length(l);
        l /= d;
        expected += glm::vec3(0.6f, 0.5f, 0.4f) * L.diffuse * std::max(0.0f, l.y) * scene::light_attenuation(L, d) *
                    scene::spot_factor(L, l);
      }
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(pt.at(x, y, c), expected[c], 1e-5f + 1e-5f * expected[c]) << x << "," << y;
        EXPECT_NEAR(pt.at(x, y, c), wh.at(x, y, c), 1e-5f + 1e-5f * expected[c]) << x << "," << y;
      }
    }
}

TEST(Pathtrace, SameImageForOneAndTwoThreads) {
  const scene::Scene s = cornell(20);
  PathtraceOptions opt;
  opt.spp = 5;  // not a square: N-rooks pixel samples
  opt.tile_size = 8;
  ImageF a, b;
  {
    ThreadLimit one(1);
    a = render_pathtrace(s, opt).color;
  }
  {
    ThreadLimit two(2);
    b = render_pathtrace(s, opt).color;
  }
  ASSERT_EQ(a.values().size(), b.values().size());
  for (size_t i = 0; i < a.values().size(); ++i) ASSERT_EQ(a.values()[i], b.values()[i]) << i;
}

TEST(Pathtrace, ProgressivePassesAverageToTheSameEstimate) {
  // One pass is render_pathtrace exactly; three passes of 4 + 3 + 3 samples report 4, 7, 10
  // samples so far and end at the running mean, which estimates the furnace's Le / (1 - a).
  scene::Scene s = enclosure(R"({"sphere": {"radius": 1.5}, "material": "wall"})");
  const TraceScene ts(s);
  PathtraceOptions opt;
  opt.spp = 10;
  opt.max_depth = 64;
  const ImageF one = render_pathtrace(ts, s, opt).color;
  const ImageF one_pass = render_pathtrace_progressive(ts, s, opt, 1, nullptr).color;
  for (size_t i = 0; i < one.values().size(); ++i) ASSERT_EQ(one.values()[i], one_pass.values()[i]);
  std::vector<int> counts;
  ImageF last;
  const RenderResult r = render_pathtrace_progressive(ts, s, opt, 3, [&](const ImageF& img, int n) {
    counts.push_back(n);
    last = img;
  });
  EXPECT_EQ(counts, (std::vector<int>{4, 7, 10}));
  for (size_t i = 0; i < last.values().size(); ++i) ASSERT_EQ(last.values()[i], r.color.values()[i]);
  const Stats st = stats_of(channel(r.color, 0));
  EXPECT_NEAR(st.mean, 0.3 / (1 - 0.5), 4 * st.se + 1e-4);
  EXPECT_THROW(render_pathtrace_progressive(ts, s, opt, 11, nullptr), Error);
}

TEST(Pathtrace, RejectsBadOptions) {
  const scene::Scene s = cornell(4);
  PathtraceOptions opt;
  opt.spp = 0;
  EXPECT_THROW(render_pathtrace(s, opt), Error);
  opt.spp = 1;
  opt.max_depth = -1;
  EXPECT_THROW(render_pathtrace(s, opt), Error);
}

}  // namespace
}  // namespace cgpipe::raytrace
