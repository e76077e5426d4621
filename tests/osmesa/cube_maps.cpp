// Part 2 of the agreement test (issue 5): cube-map environment lookups. A full-screen quad
// whose fragment shader (GLSL 1.30) fetches one direction per pixel from a float texture
// (texelFetch: the very directions cgpipe is given, no formula evaluated twice) and samples
// a samplerCube with textureLod; cgpipe evaluates scene::sample (per face, clamped: GL
// without GL_TEXTURE_CUBE_MAP_SEAMLESS) and scene::sample_seamless (OpenGL 4.6 section
// 8.13.1) on the same directions. The cube has float texels (GL_RGB32F, random values, so
// no quantisation or smoothness hides a wrong texel or weight) and cgpipe's own mip levels.
#include <glm/geometric.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "cases.hpp"
#include "cgpipe/scene/texture.hpp"

namespace cgpipe::osmesa {

namespace {

constexpr int kTile = 96;               // pixels per face tile
constexpr int kW = 3 * kTile, kH = 2 * kTile;
constexpr int kFace = 16;               // texels per face side

// Per pixel, a direction: tile f (3 x 2 tiles) looks at face f, its coordinates (a, b) on
// the face plane spanning [-1.25, 1.25], so every tile runs across the four edges of its
// face into the neighbours and through the four corners; the last rows of each tile are
// replaced by directions a few 1e-4 from an edge and from a corner.
std::vector<glm::vec3> directions() {
  const glm::vec3 major[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const glm::vec3 sa[6] = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {-1, 0, 0}};
  const glm::vec3 ta[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
  std::vector<glm::vec3> d(size_t(kW) * kH);
  Rng rng(5);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const int f = (y / kTile) * 3 + x / kTile;
      const int i = x % kTile, j = y % kTile;
      float a = -1.25f + 2.5f * (float(i) + 0.5f) / kTile, b = -1.25f + 2.5f * (float(j) + 0.5f) / kTile;
      if (j >= kTile - 8) {  // near an edge (a = ±1 ± eps) or a corner (both)
        float e = float(rng.uniform(-4e-4, 4e-4));
        a = (i % 2 ? 1.0f : -1.0f) + e;
        b = j >= kTile - 4 ? (i % 4 < 2 ? 1.0f : -1.0f) + float(rng.uniform(-4e-4, 4e-4)) : float(rng.uniform(-1, 1));
      }
      d[size_t(y) * kW + size_t(x)] = major[f] + a * sa[f] + b * ta[f];
    }
  return d;
}

scene::CubeMap test_cube() {
  std::array<ImageF, 6> faces;
  Rng rng(3);
  for (auto& f : faces) {
    f.reset(kFace, kFace, 3);
    for (float& v : f.values()) v = float(rng.uniform(0, 1));
  }
  return scene::make_cube_map(std::move(faces));
}

// Table 8.19 selects the face by the coordinate of largest magnitude; for two equal ones
// cgpipe takes x, then y, then z (texture.hpp), llvmpipe z, then y, then x. The direction
// with the later coordinate grown by one part in 10^6 makes cgpipe choose llvmpipe's face
// (its (s, t) moves by ~1e-6). Returns whether d had such a tie.
bool prefer_later_axis(glm::vec3& d) {
  const float m = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
  int count = 0, last = 0;
  for (int k = 0; k < 3; ++k)
    if (std::fabs(d[k]) == m) {
      ++count;
      last = k;
    }
  if (count < 2) return false;
  d[last] *= 1.000001f;
  return true;
}

const char* kVertex = R"(#version 130
void main() { gl_Position = gl_Vertex; }
)";
const char* kFragment = R"(#version 130
uniform sampler2D dirs;
uniform samplerCube env;
uniform float lod;
void main() {
  vec3 d = texelFetch(dirs, ivec2(gl_FragCoord.xy), 0).xyz;
  gl_FragColor = vec4(textureLod(env, d, lod).rgb, 1.0);
}
)";

struct CubeCase {
  const char* name;
  bool seamless;
  bool mipmaps;
  float lod;
  Limits limits;
  double max_float;  // limit on the largest float difference
};

}  // namespace

bool run_cube_maps(GlContext& ctx) {
  ctx.resize(kW, kH);
  const GlFunctions& gl = ctx.gl();
  const std::vector<glm::vec3> dirs = directions();
  const scene::CubeMap cube = test_cube();

  GLuint dir_tex = 0, cube_tex = 0;
  glGenTextures(1, &dir_tex);
  gl.glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, dir_tex);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, kW, kH, 0, GL_RGB, GL_FLOAT, dirs.data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);

  glGenTextures(1, &cube_tex);
  gl.glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_CUBE_MAP, cube_tex);
  const int levels = cube.faces[0].num_levels();
  std::vector<float> rows;
  for (int f = 0; f < 6; ++f)
    for (int k = 0; k < levels; ++k) {
      // t = 0 is the face file's top row, ImageF's last row: upload the rows reversed.
      const ImageF& img = cube.faces[size_t(f)].level(k);
      rows.resize(img.size());
      const size_t row = size_t(img.width()) * 3;
      for (int y = 0; y < img.height(); ++y)
        std::copy_n(img.row(img.height() - 1 - y), row, &rows[size_t(y) * row]);
      glTexImage2D(GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f), k, GL_RGB32F, img.width(), img.height(), 0, GL_RGB,
                   GL_FLOAT, rows.data());
    }
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAX_LEVEL, levels - 1);
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);

  const GLuint prog = build_program(gl, kVertex, kFragment);
  gl.glUseProgram(prog);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "dirs"), 0);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "env"), 1);

  // Limits: 8-bit rounding ties and float differences of a few ulps (measured, README.md);
  // the face-clamped case also carries the 1e-6 nudge of prefer_later_axis.
  const CubeCase cases[] = {
      {"cube_face_clamped_lod0", false, false, 0.0f, {.max_diff = 1, .frac_gt1 = 0, .frac_gt8 = 0}, 1e-5},
      {"cube_seamless_lod0", true, false, 0.0f, {.max_diff = 1, .frac_gt1 = 0, .frac_gt8 = 0}, 2e-6},
      {"cube_seamless_lod1.3", true, true, 1.3f, {.max_diff = 1, .frac_gt1 = 0, .frac_gt8 = 0}, 2e-6},
      {"cube_seamless_lod2.75", true, true, 2.75f, {.max_diff = 1, .frac_gt1 = 0, .frac_gt8 = 0}, 2e-6},
  };
  bool ok = true;
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_LIGHTING);
  glViewport(0, 0, kW, kH);
  gl.glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_FALSE);
  for (const CubeCase& c : cases) {
    if (c.seamless)
      glEnable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
    else
      glDisable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, c.mipmaps ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
    gl.glUniform1f(gl.glGetUniformLocation(prog, "lod"), c.lod);
    glClear(GL_COLOR_BUFFER_BIT);
    glBegin(GL_QUADS);
    glVertex2f(-1, -1);
    glVertex2f(1, -1);
    glVertex2f(1, 1);
    glVertex2f(-1, 1);
    glEnd();
    const std::vector<float>& out = ctx.finish();
    ImageF cg(kW, kH, 3);
    int ties = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        glm::vec3 d = dirs[size_t(y) * kW + size_t(x)];
        if (!c.seamless) ties += prefer_later_axis(d);  // seamless: the edge value either way
        const glm::vec3 v = c.seamless ? scene::sample_seamless(cube, d, c.lod) : scene::sample(cube, d);
        for (int k = 0; k < 3; ++k) cg.at(x, y, k) = v[k];
      }
    Agreement a = compare_images(cg, out);
    if (ties) fmt::print("  ({} directions with two equal largest coordinates compared on llvmpipe's face)\n", ties);
    bool pass = report(c.name, a, c.limits) && a.max_float_diff <= c.max_float;
    if (a.max_float_diff > c.max_float) fmt::print("  {}: float difference {:.3e} > {:.1e}  FAIL\n", c.name, a.max_float_diff, c.max_float);
    ok &= pass;
    dump_images(c.name, cg, out);
  }
  gl.glUseProgram(0);
  glDisable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
  glDeleteTextures(1, &dir_tex);
  glDeleteTextures(1, &cube_tex);
  gl.glDeleteProgram(prog);
  gl.glActiveTexture(GL_TEXTURE0);
  return ok;
}

}  // namespace cgpipe::osmesa
