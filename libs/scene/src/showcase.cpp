// The built-in showcase scene: a scene document (so it reads like any scene file and takes
// --set overrides) whose two textures are generated here: a checkerboard for the floor and a
// brick wall for the box.
#include <glm/common.hpp>

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>

#include "cgpipe/scene/scene_loader.hpp"

namespace cgpipe::scene {

namespace detail {
Scene load_with_builtin_textures(json::Value doc, std::span<const std::string> overrides,
                                 std::map<std::string, std::shared_ptr<const Texture>> builtin);
}

namespace {

// Running bond bricks: 4 courses of 2 bricks per 256x256 tile (seamless under repeat), with
// mortar lines and a deterministic per-brick tint.
Texture brick_texture() {
  constexpr int kSize = 256, kCourse = 64, kBrick = 128, kMortar = 6;
  ImageF img(kSize, kSize, 3);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      int course = y / kCourse;
      int xs = (x + (course & 1) * (kBrick / 2)) % kSize;
      int brick = xs / kBrick;
      bool mortar = (y % kCourse) < kMortar || (xs % kBrick) < kMortar;
      uint32_t h = uint32_t(course * 7 + brick * 13) * 2654435761u;
      float tint = 0.85f + 0.3f * float((h >> 24) & 0xff) / 255.0f;
      // Fine grain so minification has something to average.
      float grain = 0.92f + 0.08f * float(((x * 37 + y * 91) ^ (x * y)) & 15) / 15.0f;
      glm::vec3 c = mortar ? glm::vec3(0.55f, 0.53f, 0.5f) : tint * grain * glm::vec3(0.62f, 0.22f, 0.12f);
      float* p = img.pixel(x, y);
      p[0] = glm::min(c.x, 1.0f), p[1] = glm::min(c.y, 1.0f), p[2] = glm::min(c.z, 1.0f);
    }
  return Texture(img);
}

constexpr const char* kShowcase = R"({
  "image": {"width": 800, "height": 600, "background": [0.06, 0.07, 0.1]},
  "output": {"encoding": "srgb"},
  "camera": {"eye": [1.2, 2.6, 7.8], "target": [0.2, 0.6, 0], "up": [0, 1, 0],
             "projection": "perspective", "fov_y": 40, "near": 0.1, "far": 60},
  "render": {"renderer": "raster", "shading": "phong", "reflection": "blinn-phong",
             "visibility": "zbuffer", "cull_backfaces": true, "shadows": "none",
             "aa": {"method": "ssaa", "samples": 4, "filter": "tent"}},
  "lights": [
    {"type": "ambient", "color": [0.12, 0.12, 0.14]},
    {"type": "directional", "direction": [-0.3, -1, -0.6], "color": [0.22, 0.22, 0.25]},
    {"type": "point", "position": [3.5, 4.5, 3.5], "color": [1.0, 0.92, 0.8],
     "attenuation": [1, 0.05, 0.012]},
    {"type": "spot", "position": [-2.6, 5.5, 2.2], "direction": [0.28, -1, -0.42], "cutoff": 26,
     "exponent": 12, "color": [0.75, 0.85, 1.0], "attenuation": [1, 0.02, 0.004]}
  ],
  "materials": {
    "floor": {"ka": [0.8, 0.8, 0.8], "kd": [0.8, 0.8, 0.8], "ks": [0.25, 0.25, 0.25],
              "shininess": 24, "kd_map": "<showcase-checker>", "wrap": "repeat",
              "filter": "trilinear", "reflect": 0.15},
    "red":   {"ka": [0.7, 0.08, 0.06], "kd": [0.75, 0.1, 0.08], "ks": [0.7, 0.7, 0.7],
              "shininess": 80, "reflect": 0.25},
    "gold":  {"ka": [0.5, 0.35, 0.08], "kd": [0.75, 0.55, 0.15], "ks": [0.9, 0.8, 0.5],
              "shininess": 48, "reflect": 0.3},
    "bricks": {"ka": [1, 1, 1], "kd": [1, 1, 1], "ks": [0.05, 0.05, 0.05], "shininess": 8,
               "kd_map": "<showcase-bricks>", "wrap": "repeat", "filter": "trilinear"},
    "blue":  {"ka": [0.1, 0.25, 0.6], "kd": [0.12, 0.3, 0.75], "ks": [0.5, 0.5, 0.6],
              "shininess": 32},
    "pearl": {"ka": [0.8, 0.8, 0.75], "kd": [0.85, 0.84, 0.8], "ks": [0.8, 0.8, 0.8],
              "shininess": 120, "reflect": 0.2}
  },
  "objects": [
    {"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor"},
    {"sphere": {"center": [-1.7, 0.85, 0.2], "radius": 0.85}, "material": "red"},
    {"torus": {"center": [0, 0, 0], "axis": [0, 0, 1], "major": 0.62, "minor": 0.2},
     "material": "gold",
     "transform": [{"translate": [1.75, 0.82, 0.9]}, {"rotate": {"axis": [0, 1, 0], "angle": -35}}]},
    {"box": {"min": [-0.6, 0, -0.6], "max": [0.6, 1.2, 0.6]}, "material": "bricks",
     "transform": [{"translate": [0.35, 0, -1.6]}, {"rotate": {"axis": [0, 1, 0], "angle": 28}}]},
    {"cylinder": {"base": [0, 0, 0], "axis": [0, 1, 0], "radius": 0.42, "height": 1.5},
     "material": "blue", "transform": [{"translate": [2.7, 0, -1.3]}]},
    {"sphere": {"center": [0.25, 0.42, 1.5], "radius": 0.42}, "material": "pearl"}
  ]
})";

}  // namespace

json::Value showcase_document() { return json::parse(kShowcase); }

Scene showcase_scene(std::span<const std::string> overrides) {
  std::map<std::string, std::shared_ptr<const Texture>> builtin;
  builtin[kShowcaseChecker] = std::make_shared<const Texture>(
      checker_texture(256, 2, glm::vec3(0.82f, 0.82f, 0.78f), glm::vec3(0.16f, 0.18f, 0.22f)));
  builtin[kShowcaseBricks] = std::make_shared<const Texture>(brick_texture());
  return detail::load_with_builtin_textures(showcase_document(), overrides, std::move(builtin));
}

}  // namespace cgpipe::scene
