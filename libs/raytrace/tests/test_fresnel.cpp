// Fresnel reflectance (fresnel.hpp) against the Fresnel equations in their angle form
// (Rs = sin²(θi−θt)/sin²(θi+θt), Rp = tan²(θi−θt)/tan²(θi+θt), θt from Snell's law, in
// double), normal incidence ((n1−n2)/(n1+n2))², Brewster's angle (Rp = 0) and total internal
// reflection; Whitted's ray tree with "fresnel": true weights the reflected ray
// reflect + transmit·F and the refracted one transmit·(1 − F); the loader's key.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>

#include "cgpipe/core/error.hpp"
#include "cgpipe/raytrace/fresnel.hpp"
#include "cgpipe/raytrace/whitted.hpp"
#include "test_scene_helpers.hpp"

namespace cgpipe::raytrace {
namespace {

using testing::scene_from_json;

struct AngleForm {
  double rs, rp;
};
AngleForm angle_form(double theta_i, double n1, double n2) {
  if (theta_i == 0) {
    const double r = (n1 - n2) / (n1 + n2);
    return {r * r, r * r};
  }
  const double theta_t = std::asin(n1 / n2 * std::sin(theta_i));
  const double sm = std::sin(theta_i - theta_t), sp = std::sin(theta_i + theta_t);
  const double tm = std::tan(theta_i - theta_t), tp = std::tan(theta_i + theta_t);
  return {sm * sm / (sp * sp), tm * tm / (tp * tp)};
}

TEST(Fresnel, MatchesTheAngleFormOfTheFresnelEquations) {
  for (auto [n1, n2] : {std::pair{1.0, 1.5}, {1.5, 1.0}, {1.0, 2.4}, {1.33, 1.0}}) {
    const double critical = n1 > n2 ? std::asin(n2 / n1) : M_PI / 2;
    for (int k = 0; k < 90; ++k) {
      const double theta = k * M_PI / 180;
      const FresnelReflectance f = fresnel_reflectance(float(std::cos(theta)), float(n1 / n2));
      if (theta >= critical - 1e-6) {
        if (theta > critical + 1e-6) {
          EXPECT_TRUE(f.total) << n1 << "->" << n2 << " at " << k;
          EXPECT_EQ(f.unpolarized(), 1.0f);
        }
        continue;
      }
      const AngleForm want = angle_form(theta, n1, n2);
      EXPECT_FALSE(f.total);
      // Float arithmetic: 1e-6 absolute, looser near the critical angle where dθt/dθi blows up.
      const double tol = 2e-6 + 1e-7 / std::max(1e-3, std::cos(std::asin(std::min(1.0, n1 / n2 * std::sin(theta)))));
      EXPECT_NEAR(f.rs, want.rs, tol) << n1 << "->" << n2 << " at " << k << " degrees";
      EXPECT_NEAR(f.rp, want.rp, tol) << n1 << "->" << n2 << " at " << k << " degrees";
      EXPECT_NEAR(f.cos_t, std::sqrt(1 - std::pow(n1 / n2 * std::sin(theta), 2)), 1e-6);
    }
    // Normal incidence and Brewster's angle, tan θB = n2 / n1, where p-polarized light is
    // transmitted completely.
    const FresnelReflectance f0 = fresnel_reflectance(1.0f, float(n1 / n2));
    const double r0 = std::pow((n1 - n2) / (n1 + n2), 2);
    EXPECT_NEAR(f0.unpolarized(), r0, 1e-7);
    const double brewster = std::atan(n2 / n1);
    const FresnelReflectance fb = fresnel_reflectance(float(std::cos(brewster)), float(n1 / n2));
    EXPECT_NEAR(fb.rp, 0.0, 1e-7);
    EXPECT_NEAR(fb.rs, angle_form(brewster, n1, n2).rs, 2e-6);
  }
  EXPECT_NEAR(fresnel_reflectance(1.0f, 1.0f / 1.5f).unpolarized(), 0.04, 1e-7);
  float cos_t = -1;
  EXPECT_EQ(fresnel_dielectric(0.2f, 1.5f, cos_t), 1.0f);  // sin θt = 1.5 · 0.98 > 1
  EXPECT_EQ(cos_t, 0.0f);
}

const json::Value& child(const json::Value& ray, size_t i) { return ray.find("children")->as_array().at(i); }
size_t num_children(const json::Value& ray) { return ray.find("children")->as_array().size(); }
double weight(const json::Value& ray) { return ray.find("weight")->as_number(); }

TEST(Fresnel, WhittedWeightsReflectedAndRefractedRaysByF) {
  // A glass slab turned 30 degrees about y under an orthographic ray along -z.
  for (bool fresnel : {true, false}) {
    scene::Scene s = scene_from_json(std::string(R"({
      "image": {"width": 1, "height": 1},
      "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "projection": "orthographic", "ortho_height": 1},
      "render": {"max_depth": 3, "min_weight": 0},
      "materials": {"glass": {"kd": [0, 0, 0], "ka": [0, 0, 0], "reflect": 0.05, "transmit": 0.9, "ior": 1.5,
                              "fresnel": )") + (fresnel ? "true" : "false") + R"(}},
      "objects": [{"box": {"min": [-3, -3, -0.25], "max": [3, 3, 0.25]}, "material": "glass",
                   "transform": [{"rotate": {"axis": [0, 1, 0], "angle": 30}}]}]})");
    TraceScene ts(s);
    const json::Value res = trace_pixel(ts, s, WhittedOptions::from_settings(s.render), 0, 0);
    const json::Value& tree = *res.find("tree");
    const AngleForm af = angle_form(30 * M_PI / 180, 1.0, 1.5);
    const double F = fresnel ? 0.5 * (af.rs + af.rp) : 0.0;
    const double reflected = fresnel ? 0.05 + 0.9 * F : 0.05, refracted = fresnel ? 0.9 * (1 - F) : 0.9;
    ASSERT_EQ(num_children(tree), 2u);
    EXPECT_EQ(child(tree, 0).find("kind")->as_string(), "reflected");
    EXPECT_NEAR(weight(child(tree, 0)), reflected, 1e-6);
    const json::Value& inside = child(tree, 1);
    EXPECT_EQ(inside.find("kind")->as_string(), "refracted");
    EXPECT_NEAR(weight(inside), refracted, 1e-6);
    if (fresnel) {
      EXPECT_NEAR(tree.find("fresnel")->as_number(), F, 1e-6);
    } else {
      EXPECT_EQ(tree.find("fresnel"), nullptr);
    }
    // At the back face, from inside at θt: the same F (Stokes reciprocity), weights multiply.
    ASSERT_EQ(num_children(inside), 2u);
    EXPECT_NEAR(weight(child(inside, 0)), refracted * reflected, 1e-6);
    EXPECT_NEAR(weight(child(inside, 1)), refracted * refracted, 1e-6);
    if (fresnel) {
      EXPECT_NEAR(inside.find("fresnel")->as_number(), F, 1e-6);
    }
    // The refracted direction is Snell's either way.
    const auto& d = child(inside, 1).find("direction")->as_array();
    EXPECT_NEAR(d[2].as_number(), -1.0, 1e-6);
  }
}

TEST(Fresnel, NormalIncidenceAndTotalInternalReflection) {
  // Normal incidence on glass: F = 0.04.
  scene::Scene s = scene_from_json(R"({
    "image": {"width": 1, "height": 1},
    "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "projection": "orthographic", "ortho_height": 1},
    "render": {"max_depth": 1, "min_weight": 0},
    "materials": {"glass": {"transmit": 1, "ior": 1.5, "fresnel": true}},
    "objects": [{"box": {"min": [-3, -3, -0.25], "max": [3, 3, 0.25]}, "material": "glass"}]})");
  TraceScene ts(s);
  json::Value tree = *trace_pixel(ts, s, WhittedOptions::from_settings(s.render), 0, 0).find("tree");
  ASSERT_EQ(num_children(tree), 2u);
  EXPECT_NEAR(weight(child(tree, 0)), 0.04, 1e-7);
  EXPECT_NEAR(weight(child(tree, 1)), 0.96, 1e-7);
  // From inside glass at 60 degrees (beyond the critical 41.8): one reflected ray carrying
  // all of transmit, no refracted ray.
  s = scene_from_json(R"({
    "image": {"width": 1, "height": 1},
    "camera": {"eye": [0, 0, 0], "target": [0.8660254037844386, 0, -0.5]},
    "render": {"max_depth": 1, "min_weight": 0},
    "materials": {"glass": {"transmit": 0.7, "reflect": 0.1, "ior": 1.5, "fresnel": true}},
    "objects": [{"box": {"min": [-1, -1, -1], "max": [100, 1, 1]}, "material": "glass"}]})");
  TraceScene ts2(s);
  const json::Value res = trace_pixel(ts2, s, WhittedOptions::from_settings(s.render), 0, 0);
  tree = *res.find("tree");
  ASSERT_EQ(num_children(tree), 1u);
  EXPECT_TRUE(child(tree, 0).find("tir")->as_bool());
  EXPECT_NEAR(weight(child(tree, 0)), 0.8, 1e-7);
  EXPECT_EQ(tree.find("fresnel")->as_number(), 1.0);
  EXPECT_EQ(res.find("rays")->find("refracted")->as_number(), 0);
}

TEST(Fresnel, LoaderKeyIsABoolean) {
  EXPECT_TRUE(scene_from_json(R"({"materials": {"g": {"fresnel": true}}})").materials[1].fresnel);
  EXPECT_THROW(scene_from_json(R"({"materials": {"g": {"fresnel": 1}}})"), Error);
  try {
    scene_from_json("{\"materials\": {\"g\": {\n\"fresnell\": true}}}");
    ADD_FAILURE() << "unknown key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fresnell"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 2);
  }
}

}  // namespace
}  // namespace cgpipe::raytrace
