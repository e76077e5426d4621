// Golden images of Whitted scenes (each looked at when blessed): shadows from several
// lights, mirror spheres at depths 1..5, a glass sphere, total internal reflection in a glass
// block, spot cones.
#include <gtest/gtest.h>

#include <string>

#include "cgpipe/image/quantize.hpp"
#include "cgpipe/raytrace/whitted.hpp"
#include "golden.hpp"
#include "test_scene_helpers.hpp"

namespace cgpipe::raytrace {
namespace {

Image8 render(const std::string& json) {
  scene::Scene s = testing::scene_from_json(json);
  return to_8bit(render_whitted(s, WhittedOptions::from_settings(s.render)).color);
}

TEST(Golden, ShadowsFromSeveralLights) {
  expect_golden(render(R"({
    "image": {"width": 128, "height": 96, "background": [0.05, 0.05, 0.08]},
    "camera": {"eye": [0, 3, 6], "target": [0, 0.3, 0], "fov_y": 40},
    "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
               {"type": "point", "position": [-3, 4, 1], "color": [0.7, 0.2, 0.2]},
               {"type": "point", "position": [3, 4, 1], "color": [0.2, 0.7, 0.2]},
               {"type": "directional", "direction": [0, -1, -0.4], "color": [0.2, 0.2, 0.6]}],
    "materials": {"floor": {"kd": [0.9, 0.9, 0.9]},
                  "clay": {"kd": [0.8, 0.7, 0.5], "ks": [0.4, 0.4, 0.4], "shininess": 40}},
    "objects": [{"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor"},
                {"sphere": {"center": [-0.8, 0.6, 0], "radius": 0.6}, "material": "clay"},
                {"box": {"min": [0.4, 0, -0.4], "max": [1.2, 0.8, 0.4]}, "material": "clay"},
                {"torus": {"center": [0, 0.25, 1.3], "axis": [0, 1, 0], "major": 0.5, "minor": 0.2}, "material": "clay"}]})"),
                "raytrace/shadows");
}

TEST(Golden, MirrorSpheresAtDepthsOneToFive) {
  for (int depth = 1; depth <= 5; ++depth)
    expect_golden(render(R"({
      "image": {"width": 128, "height": 96, "background": [0.2, 0.3, 0.5]},
      "camera": {"eye": [0, 1.2, 5], "target": [0, 0.6, 0], "fov_y": 40},
      "render": {"max_depth": )" + std::to_string(depth) + R"(},
      "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]},
                 {"type": "point", "position": [2, 5, 4]}],
      "materials": {"mirror": {"ka": [0.05, 0.05, 0.05], "kd": [0.1, 0.1, 0.1], "ks": [0.8, 0.8, 0.8],
                               "shininess": 100, "reflect": 0.85},
                    "red": {"kd": [0.8, 0.15, 0.1]}, "floor": {"kd": [0.6, 0.6, 0.5], "reflect": 0.2}},
      "objects": [{"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor"},
                  {"sphere": {"center": [-0.75, 0.7, 0], "radius": 0.7}, "material": "mirror"},
                  {"sphere": {"center": [0.75, 0.7, 0], "radius": 0.7}, "material": "mirror"},
                  {"sphere": {"center": [0, 0.35, 1.2], "radius": 0.35}, "material": "red"}]})"),
                  "raytrace/mirror_depth" + std::to_string(depth));
}

// A row of colored boxes behind the glass, so the refraction shows as a flipped, bent image.
const char* kStripes = R"(
  {"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor"},
  {"box": {"min": [-3, 0, -3], "max": [-1.8, 2.5, -2.6]}, "material": "red"},
  {"box": {"min": [-1.8, 0, -3], "max": [-0.6, 2.5, -2.6]}, "material": "green"},
  {"box": {"min": [-0.6, 0, -3], "max": [0.6, 2.5, -2.6]}, "material": "blue"},
  {"box": {"min": [0.6, 0, -3], "max": [1.8, 2.5, -2.6]}, "material": "red"},
  {"box": {"min": [1.8, 0, -3], "max": [3, 2.5, -2.6]}, "material": "green"})";
const char* kStripeMaterials = R"(
  "floor": {"kd": [0.7, 0.7, 0.7]}, "red": {"kd": [0.9, 0.2, 0.1]},
  "green": {"kd": [0.2, 0.8, 0.2]}, "blue": {"kd": [0.2, 0.3, 0.9]})";

TEST(Golden, GlassSphere) {
  expect_golden(render(std::string(R"({
    "image": {"width": 128, "height": 96},
    "camera": {"eye": [0, 1.2, 4], "target": [0, 0.8, 0], "fov_y": 45},
    "render": {"max_depth": 6},
    "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]}, {"type": "point", "position": [1, 5, 4]}],
    "materials": {"glass": {"ka": [0, 0, 0], "kd": [0, 0, 0], "ks": [0.9, 0.9, 0.9], "shininess": 200,
                            "reflect": 0.08, "transmit": 0.9, "ior": 1.5},)") + kStripeMaterials + R"(},
    "objects": [{"sphere": {"center": [0, 0.8, 0], "radius": 0.8}, "material": "glass"},)" + kStripes + "]}"),
                "raytrace/glass_sphere");
}

TEST(Golden, TotalInternalReflectionInAGlassBlock) {
  // A thick glass block turned 40 degrees: rays entering the front leave the side faces only
  // below the critical angle (41.8 degrees for ior 1.5); beyond it they reflect inside.
  expect_golden(render(std::string(R"({
    "image": {"width": 128, "height": 96},
    "camera": {"eye": [0.5, 1.6, 4], "target": [0, 0.7, 0], "fov_y": 45},
    "render": {"max_depth": 8},
    "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]}, {"type": "point", "position": [1, 5, 4]}],
    "materials": {"glass": {"ka": [0, 0, 0], "kd": [0, 0, 0], "transmit": 0.95, "ior": 1.5},)") +
                           kStripeMaterials + R"(},
    "objects": [{"box": {"min": [-0.6, 0.01, -0.6], "max": [0.6, 1.4, 0.6]}, "material": "glass",
                 "transform": [{"rotate": {"axis": [0, 1, 0], "angle": 40}}]},)" + kStripes + "]}"),
                "raytrace/tir_block");
}

TEST(Golden, SpotCones) {
  expect_golden(render(R"({
    "image": {"width": 128, "height": 96, "background": [0, 0, 0]},
    "camera": {"eye": [0, 4, 5], "target": [0, 0, 0], "fov_y": 45},
    "lights": [{"type": "ambient", "color": [0.05, 0.05, 0.05]},
               {"type": "spot", "position": [-1.5, 3, 0], "direction": [0, -1, 0], "cutoff": 20, "color": [1, 0.3, 0.3]},
               {"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "cutoff": 30, "exponent": 20, "color": [0.3, 1, 0.3]},
               {"type": "spot", "position": [1.5, 3, 0], "direction": [0.3, -1, 0], "cutoff": 15, "color": [0.3, 0.3, 1]}],
    "materials": {"floor": {"kd": [0.9, 0.9, 0.9]}},
    "objects": [{"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor"},
                {"cylinder": {"base": [0, 0, 0], "axis": [0, 1, 0], "radius": 0.25, "height": 0.8}, "material": "floor"}]})"),
                "raytrace/spot_cones");
}

}  // namespace
}  // namespace cgpipe::raytrace
