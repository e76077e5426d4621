// Golden image (looked at when blessed) of a Whitted scene with surface mapping: a
// bump-mapped box (brick height map), a normal-mapped sphere (dimples), a displaced sphere
// (waves) and a glass sphere with Fresnel weights in front of coloured stripes. The textures
// are made here, so the test reads no file.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "cgpipe/image/quantize.hpp"
#include "cgpipe/raytrace/whitted.hpp"
#include "golden.hpp"
#include "test_scene_helpers.hpp"

namespace cgpipe::raytrace {
namespace {

std::shared_ptr<const scene::Texture> texture(const ImageF& img) { return std::make_shared<const scene::Texture>(img); }

// Bricks: height 1 on the bricks, 0 in the mortar, 4 rows of 2 staggered bricks per tile.
std::shared_ptr<const scene::Texture> bricks(int size) {
  ImageF img(size, size, 1);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      const double y = 4.0 * (j + 0.5) / size, row = std::floor(y);
      const double x = 2.0 * (i + 0.5) / size + (int(row) % 2 ? 0.5 : 0.0);
      const double fx = x - std::floor(x), fy = y - row;
      const double d = std::min(std::min(fx, 1 - fx) * 2.0, std::min(fy, 1 - fy));  // to the mortar
      img.at(i, j) = float(std::clamp((d - 0.04) / 0.06, 0.0, 1.0));
    }
  return texture(img);
}

// Dimples: a grid of spherical dents as a tangent-space normal map (RGB = (n + 1) / 2).
std::shared_ptr<const scene::Texture> dimples(int size, int cells) {
  ImageF img(size, size, 3);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      const double cx = std::fmod(cells * (i + 0.5) / size, 1.0) - 0.5;
      const double cy = std::fmod(cells * (j + 0.5) / size, 1.0) - 0.5;
      const double r2 = cx * cx + cy * cy;
      double nx = 0, ny = 0, nz = 1;
      if (r2 < 0.16) {  // inside a dent of radius 0.4 cells: the normal of a sphere cap, inward
        nx = -cx * 1.6, ny = -cy * 1.6;
        nz = std::sqrt(std::max(0.0, 1 - nx * nx - ny * ny));
      }
      const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
      img.at(i, j, 0) = float(0.5 * (nx / len + 1));
      img.at(i, j, 1) = float(0.5 * (ny / len + 1));
      img.at(i, j, 2) = float(0.5 * (nz / len + 1));
    }
  return texture(img);
}

// Waves: rings of height along the sphere's v (latitude) and a slow twist in u.
std::shared_ptr<const scene::Texture> waves(int size) {
  ImageF img(size, size, 1);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      const double u = (i + 0.5) / size, v = (j + 0.5) / size;
      img.at(i, j) = float(0.5 + 0.5 * std::sin(2 * M_PI * (8 * v + 2 * u)));
    }
  return texture(img);
}

TEST(Golden, WhittedBumpNormalDisplacementAndFresnelGlass) {
  scene::Scene s = testing::scene_from_json(R"({
    "image": {"width": 160, "height": 96, "background": [0.25, 0.3, 0.4]},
    "camera": {"eye": [0, 1.7, 5.2], "target": [0, 0.55, 0], "fov_y": 38},
    "render": {"max_depth": 5},
    "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]},
               {"type": "point", "position": [-2, 4, 4], "color": [0.8, 0.8, 0.75]},
               {"type": "directional", "direction": [0.5, -1, -0.6], "color": [0.35, 0.35, 0.4]}],
    "materials": {
      "floor": {"kd": [0.7, 0.7, 0.65]},
      "bricks": {"kd": [0.75, 0.35, 0.25], "ks": [0.2, 0.2, 0.2], "shininess": 16, "filter": "bilinear",
                 "bump_scale": 0.04},
      "dimples": {"kd": [0.3, 0.6, 0.35], "ks": [0.6, 0.6, 0.6], "shininess": 40, "filter": "bilinear"},
      "waves": {"kd": [0.75, 0.7, 0.55], "ks": [0.4, 0.4, 0.4], "shininess": 30, "filter": "bilinear",
                "displacement_scale": 0.08},
      "glass": {"ka": [0, 0, 0], "kd": [0, 0, 0], "ks": [0.9, 0.9, 0.9], "shininess": 200,
                "transmit": 0.95, "ior": 1.5, "fresnel": true},
      "red": {"kd": [0.9, 0.2, 0.1]}, "green": {"kd": [0.2, 0.8, 0.2]}, "blue": {"kd": [0.2, 0.3, 0.9]}},
    "objects": [
      {"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor"},
      {"box": {"min": [-0.55, 0, -0.55], "max": [0.55, 1.1, 0.55]}, "material": "bricks",
       "transform": [{"translate": [-2.2, 0, -0.6]}, {"rotate": {"axis": [0, 1, 0], "angle": 35}}]},
      {"sphere": {"center": [-0.75, 0.65, -0.5], "radius": 0.65}, "material": "dimples"},
      {"sphere": {"center": [0.75, 0.65, -0.5], "radius": 0.6}, "material": "waves", "tessellation": 32},
      {"sphere": {"center": [2.1, 0.55, 0.2], "radius": 0.55}, "material": "glass"},
      {"box": {"min": [1.4, 0, -1.6], "max": [1.9, 1.6, -1.4]}, "material": "red"},
      {"box": {"min": [1.9, 0, -1.6], "max": [2.4, 1.6, -1.4]}, "material": "green"},
      {"box": {"min": [2.4, 0, -1.6], "max": [2.9, 1.6, -1.4]}, "material": "blue"}]})");
  s.materials[size_t(s.find_material("bricks"))].bump_map = bricks(128);
  s.materials[size_t(s.find_material("dimples"))].normal_map = dimples(128, 8);
  s.materials[size_t(s.find_material("waves"))].displacement_map = waves(128);
  expect_golden(to_8bit(render_whitted(s, WhittedOptions::from_settings(s.render)).color), "raytrace/mapping_fresnel");
}

}  // namespace
}  // namespace cgpipe::raytrace
