// Part 1 of the agreement test: the same scenes through cgpipe's raster pipeline
// (render_raster) and through OpenGL's fixed-function pipeline (compatibility profile,
// llvmpipe), compared pixel by pixel. The GL side draws RasterScene's own meshes (object
// positions, normals, uvs, indices, world_from_object) with cgpipe's camera matrices loaded
// by glLoadMatrixf, the lights and materials of the scene set through glLight / glMaterial
// (OpenGL 2.1 specification, section 2.14.1), and the textures' own mip levels uploaded
// level by level, so the rasterization, interpolation, lighting and filtering are the only
// variables.
#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "cases.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/scene/primitives.hpp"

namespace cgpipe::osmesa {

namespace {

// A planar grid of nu x nv cells from `origin` along du, dv (normal du x dv), uvs from 0 to
// uv_scale, counter-clockwise seen from the normal's side.
mesh::IndexedMesh grid_mesh(glm::vec3 origin, glm::vec3 du, glm::vec3 dv, int nu, int nv, glm::vec2 uv_scale) {
  mesh::IndexedMesh m;
  const glm::vec3 n = glm::normalize(glm::cross(du, dv));
  m.normals.binding = mesh::Binding::PerVertex;
  m.uvs.binding = mesh::Binding::PerVertex;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      float a = float(i) / float(nu), b = float(j) / float(nv);
      m.positions.push_back(origin + a * du + b * dv);
      m.normals.values.push_back(n);
      m.uvs.values.push_back({a * uv_scale.x, b * uv_scale.y});
    }
  auto at = [&](int i, int j) { return uint32_t(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      m.add_face({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.add_face({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

mesh::IndexedMesh triangle_mesh(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
  mesh::IndexedMesh m;
  m.positions = {a, b, c};
  m.add_face({0, 1, 2});
  glm::vec3 n = glm::cross(b - a, c - a);
  float len = glm::length(n);
  n = len > 0 ? n / len : glm::vec3(0, 0, 1);
  m.normals.binding = mesh::Binding::PerVertex;
  m.normals.values = {n, n, n};
  return m;
}

scene::Object object(mesh::IndexedMesh m, int material, glm::mat4 world = glm::mat4(1.0f)) {
  scene::Object o;
  o.mesh = std::move(m);
  o.material = material;
  o.world_from_object = world;
  return o;
}

// An emission-only material: the colour is ke exactly in both pipelines (no lights needed).
int add_flat_material(scene::Scene& s, glm::vec3 color) {
  scene::Material m;
  m.ka = m.kd = m.ks = glm::vec3(0);
  // Exact 8-bit levels plus a quarter: no colour sits on a rounding tie (0.9 · 255 = 229.5).
  m.emission = (glm::round(color * 255.0f) + 0.25f) / 255.0f;
  s.materials.push_back(m);
  return int(s.materials.size() - 1);
}

// ---- the GL side --------------------------------------------------------------------------

struct GlDrawOptions {
  bool cull_backfaces = true;
  bool clamp_vertex_color = false;  // OpenGL 1.x clamps lit vertex colours; cgpipe does not
  // Draw the image upside down (projection y negated, front faces clockwise) and read it back
  // flipped: the same image in exact arithmetic, but llvmpipe's choices that depend on the
  // y direction (which triangle owns a horizontal edge through pixel centers, which row of a
  // 2x2 quad gives d/dx) then fall the way cgpipe's do.
  bool mirror_y = false;
  // Draw into a framebuffer object (RGBA32F colour, 24-bit depth) instead of OSMesa's buffer.
  bool fbo = false;
};

void gl_vec4(GLenum light, GLenum pname, glm::vec3 v, float w) {
  const float p[4] = {v.x, v.y, v.z, w};
  glLightfv(light, pname, p);
}
void gl_material(GLenum pname, glm::vec3 v) {
  const float p[4] = {v.x, v.y, v.z, 1.0f};
  glMaterialfv(GL_FRONT_AND_BACK, pname, p);
}

GLuint upload_texture(const scene::Texture& tex, const scene::Sampler& sampler) {
  GLuint id = 0;
  glGenTextures(1, &id);
  glBindTexture(GL_TEXTURE_2D, id);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  // cgpipe's own pyramid level by level (row 0 = v 0 = GL's first row), so both filter the
  // same texels and only the filter differs.
  for (int k = 0; k < tex.num_levels(); ++k)
    glTexImage2D(GL_TEXTURE_2D, k, GL_RGB32F, tex.width(k), tex.height(k), 0, GL_RGB, GL_FLOAT, tex.level(k).data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, tex.num_levels() - 1);
  const GLint wrap = sampler.wrap == scene::Wrap::Repeat  ? GL_REPEAT
                     : sampler.wrap == scene::Wrap::Clamp ? GL_CLAMP_TO_EDGE
                                                          : GL_MIRRORED_REPEAT;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
  GLint min = GL_LINEAR, mag = GL_LINEAR;
  if (sampler.filter == scene::Filter::Nearest) min = mag = GL_NEAREST;
  if (sampler.filter == scene::Filter::Trilinear) min = GL_LINEAR_MIPMAP_LINEAR;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, min);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, mag);
  return id;
}

const std::vector<float>& gl_draw_scene(GlContext& ctx, const scene::Scene& s, const raster::RasterScene& rs,
                                        const GlDrawOptions& o) {
  const int w = ctx.width(), h = ctx.height();
  GLuint fbo = 0, fbo_tex[2] = {0, 0};
  if (o.fbo) {
    const GlFunctions& gl = ctx.gl();
    glGenTextures(2, fbo_tex);
    glBindTexture(GL_TEXTURE_2D, fbo_tex[0]);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glBindTexture(GL_TEXTURE_2D, fbo_tex[1]);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, w, h, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glBindTexture(GL_TEXTURE_2D, 0);
    gl.glGenFramebuffers(1, &fbo);
    gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, fbo_tex[0], 0);
    gl.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, fbo_tex[1], 0);
    if (gl.glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) fail("colour framebuffer incomplete");
    glDrawBuffer(GL_COLOR_ATTACHMENT0);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
  }
  glViewport(0, 0, w, h);
  glDepthRange(0.0, 1.0);
  glClearColor(s.image.background.r, s.image.background.g, s.image.background.b, 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  ctx.gl().glClampColor(GL_CLAMP_VERTEX_COLOR, o.clamp_vertex_color ? GL_TRUE : GL_FALSE);
  ctx.gl().glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_FALSE);
  const float aspect = float(w) / float(h);
  glMatrixMode(GL_PROJECTION);
  glm::mat4 proj = rs.camera.clip_from_view(aspect);
  if (o.mirror_y) proj = glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, -1, 0, 0), glm::vec4(0, 0, 1, 0), glm::vec4(0, 0, 0, 1)) * proj;
  glLoadMatrixf(glm::value_ptr(proj));
  glMatrixMode(GL_MODELVIEW);
  const glm::mat4 view = rs.camera.view_from_world();
  glLoadMatrixf(glm::value_ptr(view));

  glEnable(GL_LIGHTING);
  glm::vec3 ambient(0);
  int gl_light = 0;
  GLint max_lights = 8;
  glGetIntegerv(GL_MAX_LIGHTS, &max_lights);
  for (int i = 0; i < max_lights; ++i) glDisable(GLenum(GL_LIGHT0 + i));
  for (const scene::Light& L : s.lights) {
    if (L.type == scene::LightType::Ambient) {  // La: the light model's global ambient
      ambient += L.ambient;
      continue;
    }
    if (gl_light >= max_lights) fail("more lights than GL_MAX_LIGHTS");
    const GLenum id = GLenum(GL_LIGHT0 + gl_light++);
    glEnable(id);
    // Positions and spot directions are taken to eye space by the modelview matrix at the
    // time of the call (the view matrix is loaded).
    gl_vec4(id, GL_AMBIENT, glm::vec3(0), 1.0f);
    gl_vec4(id, GL_DIFFUSE, L.diffuse, 1.0f);
    gl_vec4(id, GL_SPECULAR, L.specular, 1.0f);
    if (L.type == scene::LightType::Directional)
      gl_vec4(id, GL_POSITION, -L.direction, 0.0f);
    else
      gl_vec4(id, GL_POSITION, L.position, 1.0f);
    const float dir[3] = {L.direction.x, L.direction.y, L.direction.z};
    glLightfv(id, GL_SPOT_DIRECTION, dir);
    glLightf(id, GL_SPOT_CUTOFF, L.has_cone() ? L.cutoff : 180.0f);
    glLightf(id, GL_SPOT_EXPONENT, L.exponent);
    glLightf(id, GL_CONSTANT_ATTENUATION, L.attenuation.x);
    glLightf(id, GL_LINEAR_ATTENUATION, L.attenuation.y);
    glLightf(id, GL_QUADRATIC_ATTENUATION, L.attenuation.z);
  }
  const float amb[4] = {ambient.r, ambient.g, ambient.b, 1.0f};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, amb);
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_FALSE);
  // cgpipe adds the specular term after the texture (I = unmodulated + t · modulated).
  glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SEPARATE_SPECULAR_COLOR);
  glEnable(GL_NORMALIZE);
  glShadeModel(GL_SMOOTH);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  if (o.cull_backfaces) {
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(o.mirror_y ? GL_CW : GL_CCW);
  } else {
    glDisable(GL_CULL_FACE);
  }

  std::vector<GLuint> textures(rs.materials.size(), 0);
  for (size_t m = 0; m < rs.materials.size(); ++m)
    if (rs.materials[m].kd_map && !rs.materials[m].kd_map->empty())
      textures[m] = upload_texture(*rs.materials[m].kd_map, rs.materials[m].sampler);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);

  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  for (const raster::RasterMesh& mesh : rs.meshes) {
    const scene::Material& mat = rs.materials[size_t(mesh.material)];
    if (mat.emission != glm::vec3(0) && textures[size_t(mesh.material)])
      fail("GL puts emission in the textured (primary) colour, cgpipe does not: keep textured emission 0");
    gl_material(GL_AMBIENT, mat.ka);
    gl_material(GL_DIFFUSE, mat.kd);
    gl_material(GL_SPECULAR, mat.ks);
    gl_material(GL_EMISSION, mat.emission);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, std::min(mat.shininess, 128.0f));
    if (GLuint t = textures[size_t(mesh.material)]) {
      glEnable(GL_TEXTURE_2D);
      glBindTexture(GL_TEXTURE_2D, t);
      glEnableClientState(GL_TEXTURE_COORD_ARRAY);
      glTexCoordPointer(2, GL_FLOAT, 0, mesh.uvs.data());
    } else {
      glDisable(GL_TEXTURE_2D);
      glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    }
    glPushMatrix();
    glMultMatrixf(glm::value_ptr(mesh.world_from_object));
    glVertexPointer(3, GL_FLOAT, 0, mesh.positions.data());
    glNormalPointer(GL_FLOAT, 0, mesh.normals.data());
    glDrawElements(GL_TRIANGLES, GLsizei(mesh.indices.size()), GL_UNSIGNED_INT, mesh.indices.data());
    glPopMatrix();
  }
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
  glDisable(GL_TEXTURE_2D);
  const std::vector<float>* result = &ctx.finish();
  static thread_local std::vector<float> from_fbo;
  if (o.fbo) {
    from_fbo.resize(size_t(w) * size_t(h) * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, from_fbo.data());
    ctx.gl().glBindFramebuffer(GL_FRAMEBUFFER, 0);
    ctx.gl().glDeleteFramebuffers(1, &fbo);
    glDeleteTextures(2, fbo_tex);
    glDrawBuffer(GL_FRONT);
    glReadBuffer(GL_FRONT);
    result = &from_fbo;
  }
  const std::vector<float>& out = *result;
  for (GLuint t : textures)
    if (t) glDeleteTextures(1, &t);
  glFrontFace(GL_CCW);
  if (!o.mirror_y) return out;
  static thread_local std::vector<float> flipped;
  flipped.resize(out.size());
  const size_t row = size_t(w) * 4;
  for (int y = 0; y < h; ++y) std::copy_n(&out[size_t(h - 1 - y) * row], row, &flipped[size_t(y) * row]);
  return flipped;
}

// ---- the scenes ---------------------------------------------------------------------------

constexpr int kW = 256, kH = 256;

scene::Scene empty_scene() {
  scene::Scene s;
  s.image.width = kW;
  s.image.height = kH;
  s.image.background = {0.0f, 0.0f, 0.0f};
  return s;
}

// (a) Coverage: an orthographic camera mapping world x, y to window x, y exactly (view
// volume kW x kH, power-of-two scales), a grid of 16 x 16 cells whose even rows and columns
// of vertices lie exactly on pixel centers (edges through centers: the top-left rule
// decides) and whose odd ones are jittered on the 1/256 sub-pixel grid, each triangle its
// own colour; over it 96 random triangles on the 1/256 grid at distinct depths, a third of
// them clockwise (culled in both).
scene::Scene coverage_scene() {
  scene::Scene s = empty_scene();
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.eye = {kW / 2.0f, kH / 2.0f, 2.0f};
  s.camera.target = {kW / 2.0f, kH / 2.0f, 0.0f};
  s.camera.up = {0, 1, 0};
  s.camera.ortho_height = float(kH);
  s.camera.near = 0.5f;
  s.camera.far = 3.5f;
  Rng rng(7);
  auto sub = [&](float range) { return std::round(float(rng.uniform(-range, range)) * 256.0f) / 256.0f; };
  const int n = 16;
  const float cell = float(kW - 16) / n;  // 15 pixels
  std::vector<glm::vec3> v((n + 1) * (n + 1));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      float x = 8.5f + float(i) * cell, y = 8.5f + float(j) * cell;
      if (i % 2 == 1 && j % 2 == 1) {
        x += sub(5.0f);
        y += sub(5.0f);
      } else if (i % 2 == 1) {
        x += sub(5.0f);  // rows of pixel-center y: horizontal edges through centers
      } else if (j % 2 == 1) {
        y += sub(5.0f);  // columns of pixel-center x: vertical edges through centers
      }
      v[size_t(j * (n + 1) + i)] = {x, y, 0.0f};
    }
  auto at = [&](int i, int j) { return v[size_t(j * (n + 1) + i)]; };
  auto color = [&] { return glm::vec3(rng.uniform(0.1, 0.95), rng.uniform(0.1, 0.95), rng.uniform(0.1, 0.95)); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.objects.push_back(object(triangle_mesh(at(i, j), at(i + 1, j), at(i + 1, j + 1)), add_flat_material(s, color())));
      s.objects.push_back(object(triangle_mesh(at(i, j), at(i + 1, j + 1), at(i, j + 1)), add_flat_material(s, color())));
    }
  for (int k = 0; k < 96; ++k) {
    float z = 0.1f + 0.01f * float(k);
    glm::vec3 p[3];
    float cx = float(rng.uniform(20, kW - 20)), cy = float(rng.uniform(20, kH - 20));
    for (auto& q : p) q = {std::round((cx + float(rng.uniform(-40, 40))) * 256) / 256,
                           std::round((cy + float(rng.uniform(-40, 40))) * 256) / 256, z};
    if (k % 7 == 0) p[1] = {std::floor(p[1].x) + 0.5f, std::floor(p[1].y) + 0.5f, z};  // a vertex on a center
    glm::vec3 e = glm::cross(p[1] - p[0], p[2] - p[0]);
    if ((e.z < 0) != (k % 3 == 0)) std::swap(p[1], p[2]);  // every third clockwise
    s.objects.push_back(object(triangle_mesh(p[0], p[1], p[2]), add_flat_material(s, color())));
  }
  return s;
}

void add_lights(scene::Scene& s, float gain = 1.0f) {
  s.lights.push_back({.type = scene::LightType::Ambient, .ambient = glm::vec3(0.12f), .diffuse = glm::vec3(0),
                      .specular = glm::vec3(0)});
  s.lights.push_back({.type = scene::LightType::Point, .diffuse = gain * glm::vec3(0.9f, 0.8f, 0.7f),
                      .specular = gain * glm::vec3(0.9f),
                      .position = {2.0f, 3.0f, 2.5f}, .attenuation = {1.0f, 0.08f, 0.02f}});
  s.lights.push_back({.type = scene::LightType::Directional, .diffuse = glm::vec3(0.35f), .specular = glm::vec3(0.3f),
                      .direction = glm::normalize(glm::vec3(-1.0f, -1.0f, -0.5f))});
  s.lights.push_back({.type = scene::LightType::Spot, .diffuse = {0.6f, 0.7f, 1.0f}, .specular = glm::vec3(0.8f),
                      .position = {-2.0f, 4.0f, 1.5f},
                      .direction = glm::normalize(glm::vec3(-1.0f, -1.0f, 0.0f) - glm::vec3(-2.0f, 4.0f, 1.5f)),
                      .attenuation = {1.0f, 0.0f, 0.01f}, .cutoff = 25.0f, .exponent = 8.0f});
}

// (b) Lighting: a sphere, a tilted torus and a floor grid, Gouraud, Blinn-Phong with a local
// viewer; ambient, point (attenuated), directional and spot (attenuated, cone, exponent).
// `gain` scales the point light; at 2.5 the highlights push vertex colours above 1.
scene::Scene lit_scene(float gain = 1.0f) {
  scene::Scene s = empty_scene();
  s.image.background = {0.05f, 0.05f, 0.08f};
  s.camera.eye = {0.0f, 1.8f, 5.0f};
  s.camera.target = {0.0f, -0.2f, 0.0f};
  s.camera.fov_y = 40.0f;
  add_lights(s, gain);
  s.materials.push_back({.ka = {0.3f, 0.3f, 0.3f}, .kd = {0.7f, 0.3f, 0.2f}, .ks = glm::vec3(0.6f), .shininess = 50});
  s.materials.push_back({.ka = {0.2f, 0.3f, 0.4f}, .kd = {0.2f, 0.5f, 0.8f}, .ks = glm::vec3(0.8f), .shininess = 120});
  s.materials.push_back({.ka = glm::vec3(0.5f), .kd = glm::vec3(0.6f), .ks = glm::vec3(0.25f), .shininess = 12});
  s.objects.push_back(object(scene::tessellate(scene::Sphere{{-1.1f, 0.0f, 0.0f}, 0.9f}, 48), 1));
  s.objects.push_back(object(scene::tessellate(scene::Torus{{1.2f, 0.0f, 0.2f}, glm::normalize(glm::vec3(0.3f, 1.0f, 0.6f)),
                                                            0.7f, 0.25f}, 48), 2));
  s.objects.push_back(object(grid_mesh({-4.0f, -1.0f, 3.0f}, {8.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -8.0f}, 32, 32, {1, 1}), 3));
  return s;
}

// A 64 x 64 texture with structure at every scale: 8 x 8 coloured checks, a gradient and
// per-texel noise (so a filter difference shows at every mip level).
scene::Texture test_texture() {
  ImageF img(64, 64, 3);
  Rng rng(11);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      bool check = ((x / 8) + (y / 8)) % 2 == 0;
      glm::vec3 c = check ? glm::vec3(0.9f, 0.75f, 0.2f) : glm::vec3(0.1f, 0.25f, 0.6f);
      c += glm::vec3(float(x) / 320.0f, float(y) / 320.0f, 0.0f);
      for (int k = 0; k < 3; ++k) img.at(x, y, k) = std::clamp(c[k] + float(rng.uniform(-0.08, 0.08)), 0.0f, 1.0f);
    }
  return scene::Texture(img);
}

// (c) Texturing: a receding textured plane in perspective, uvs repeating 8 x 40 times,
// trilinear (GL_LINEAR_MIPMAP_LINEAR, magnification GL_LINEAR), float texels, cgpipe's own
// 2x2-box levels uploaded to GL. `lit`: unlit (colour = texture, ka = 1 under ambient 1) or
// lit with a specular term added after the texture (GL_SEPARATE_SPECULAR_COLOR).
scene::Scene texture_scene(bool lit, scene::Filter filter = scene::Filter::Trilinear) {
  scene::Scene s = empty_scene();
  s.image.background = {0.2f, 0.2f, 0.2f};
  s.camera.eye = {0.0f, 1.0f, 3.0f};
  s.camera.target = {0.0f, 0.0f, -6.0f};
  s.camera.fov_y = 50.0f;
  auto tex = std::make_shared<const scene::Texture>(test_texture());
  scene::Material m;
  m.kd_map = tex;
  m.sampler = {scene::Wrap::Repeat, filter};
  if (lit) {
    add_lights(s);
    m.ka = glm::vec3(0.4f);
    m.kd = glm::vec3(0.8f);
    m.ks = glm::vec3(0.5f);
    m.shininess = 30;
  } else {
    s.lights.push_back({.type = scene::LightType::Ambient, .ambient = glm::vec3(1.0f), .diffuse = glm::vec3(0),
                        .specular = glm::vec3(0)});
    m.ka = glm::vec3(1.0f);
    m.kd = glm::vec3(0.0f);
  }
  s.materials.push_back(m);
  s.objects.push_back(object(grid_mesh({-4.0f, -0.5f, 2.0f}, {8.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -42.0f}, lit ? 8 : 1,
                                       lit ? 42 : 1, {8, 42}), 1));
  return s;
}

// (d) Depth: three large quads piercing each other at different angles and a triangle
// through all three, emission colours; the z-buffer decides along the intersection lines.
scene::Scene depth_scene() {
  scene::Scene s = empty_scene();
  s.camera.eye = {0.3f, 0.8f, 4.0f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.fov_y = 45.0f;
  s.camera.near = 0.5f;
  s.camera.far = 20.0f;
  s.objects.push_back(object(grid_mesh({-2, -1.5f, 1}, {4, 0, -2}, {0, 3, 0}, 1, 1, {1, 1}),
                             add_flat_material(s, {0.9f, 0.2f, 0.2f})));
  s.objects.push_back(object(grid_mesh({-2, -1.5f, -1}, {4, 0, 2.2f}, {0, 3, 0}, 1, 1, {1, 1}),
                             add_flat_material(s, {0.2f, 0.9f, 0.2f})));
  s.objects.push_back(object(grid_mesh({-2.2f, -1.2f, -1.5f}, {4.4f, 0, 0}, {0, 2.4f, 3.0f}, 1, 1, {1, 1}),
                             add_flat_material(s, {0.2f, 0.3f, 0.95f})));
  s.objects.push_back(object(triangle_mesh({-1.5f, -1.4f, 1.6f}, {1.7f, -0.3f, -1.8f}, {-0.4f, 1.5f, 0.1f}),
                             add_flat_material(s, {0.95f, 0.9f, 0.3f})));
  return s;
}

// GL's level of detail against SPEC's (OpenGL eq. 8.6 with the exact rho, scene::mip_lambda)
// on GL's own interpolated (s, t): the textured plane drawn by a GLSL 1.30 shader writing
// textureQueryLOD's lambda and (s, t); at the lower-left pixel of every 2x2 quad, lambda from
// that quad's differences (as cgpipe takes them) against GL's. Returns the largest and mean
// |difference| over the quads (the textured plane covers).
std::pair<double, double> lambda_difference(GlContext& ctx) {
  const scene::Scene sc = texture_scene(false);
  const raster::RasterScene rs(sc);
  const GlFunctions& gl = ctx.gl();
  const GLuint prog = build_program(gl, "#version 130\nout vec2 uv;\nvoid main() { gl_Position = ftransform(); uv = gl_MultiTexCoord0.xy; }\n",
                                    "#version 130\n#extension GL_ARB_texture_query_lod : require\nin vec2 uv;\nuniform sampler2D tex;\n"
                                    "void main() { gl_FragColor = vec4(textureQueryLOD(tex, uv).y, uv, 1.0); }\n");
  const scene::Material& mat = rs.materials[size_t(rs.meshes[0].material)];
  const GLuint t = upload_texture(*mat.kd_map, mat.sampler);
  glViewport(0, 0, kW, kH);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixf(glm::value_ptr(rs.camera.clip_from_view(float(kW) / float(kH))));
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixf(glm::value_ptr(rs.camera.view_from_world() * rs.meshes[0].world_from_object));
  gl.glUseProgram(prog);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "tex"), 0);
  gl.glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_FALSE);
  const raster::RasterMesh& mesh = rs.meshes[0];
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_TEXTURE_COORD_ARRAY);
  glVertexPointer(3, GL_FLOAT, 0, mesh.positions.data());
  glTexCoordPointer(2, GL_FLOAT, 0, mesh.uvs.data());
  glDrawElements(GL_TRIANGLES, GLsizei(mesh.indices.size()), GL_UNSIGNED_INT, mesh.indices.data());
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
  const std::vector<float>& o = ctx.finish();
  gl.glUseProgram(0);
  gl.glDeleteProgram(prog);
  glDeleteTextures(1, &t);
  auto at = [&](int x, int y, int k) { return o[4 * (size_t(y) * kW + size_t(x)) + size_t(k)]; };
  double max_d = 0, sum = 0;
  int64_t n = 0;
  for (int y = 0; y + 1 < kH; y += 2)
    for (int x = 0; x + 1 < kW; x += 2) {
      if (at(x, y, 3) == 0 || at(x + 1, y, 3) == 0 || at(x, y + 1, 3) == 0) continue;  // quad not all on the plane
      const glm::vec2 u00(at(x, y, 1), at(x, y, 2)), u10(at(x + 1, y, 1), at(x + 1, y, 2)),
          u01(at(x, y + 1, 1), at(x, y + 1, 2));
      const float spec = scene::mip_lambda(u10 - u00, u01 - u00, mat.kd_map->width(), mat.kd_map->height());
      if (spec <= 0 || at(x, y, 0) <= 0) continue;  // magnification: lambda not used
      const double d = std::fabs(double(spec) - double(at(x, y, 0)));
      max_d = std::max(max_d, d);
      sum += d;
      ++n;
    }
  return {max_d, sum / double(std::max<int64_t>(n, 1))};
}

struct Case {
  const char* name;
  scene::Scene scene;
  GlDrawOptions gl;
  Limits limits;
};

}  // namespace

bool run_fixed_function(GlContext& ctx) {
  ctx.resize(kW, kH);
  // Limits: the numbers measured with Mesa 22.3 llvmpipe (README.md, which explains each
  // difference), with a small margin; a systematic change in either renderer exceeds them.
  std::vector<Case> cases;
  // The tie rule: llvmpipe gives a horizontal edge through pixel centers to the triangle
  // above it (larger window y), cgpipe (SPEC section 1) to the one below; mirrored in y, 0.
  cases.push_back({"a_coverage", coverage_scene(), {}, {.max_diff = 255, .frac_gt1 = 0.023, .frac_gt8 = 0.023, .differing = 1424}});
  cases.push_back({"a_coverage", coverage_scene(), {.mirror_y = true}, {.max_diff = 0, .frac_gt1 = 0, .frac_gt8 = 0, .differing = 0}});
  // The same in a framebuffer object: llvmpipe's rule does not depend on the render target.
  cases.push_back({"a_coverage", coverage_scene(), {.fbo = true},
                   {.max_diff = 255, .frac_gt1 = 0.023, .frac_gt8 = 0.023, .differing = 1424}});
  cases.push_back({"b_lit_gouraud", lit_scene(), {}, {.max_diff = 1, .frac_gt1 = 0, .frac_gt8 = 0, .differing = 400}});
  cases.push_back({"b_lit_bright", lit_scene(2.5f), {}, {.max_diff = 1, .frac_gt1 = 0, .frac_gt8 = 0, .differing = 400}});
  // OpenGL 1.x clamps each lit vertex colour to [0, 1] before interpolation, cgpipe does not:
  // reported, not limited (the number of pixels is what the clamp changes).
  cases.push_back({"b_lit_bright_gl_vertex_clamp", lit_scene(2.5f), {.clamp_vertex_color = true},
                   {.max_diff = 255, .frac_gt1 = 1, .frac_gt8 = 1}});
  cases.push_back({"c_texture_trilinear", texture_scene(false), {}, {.max_diff = 5, .frac_gt1 = 0.075, .frac_gt8 = 0}});
  cases.push_back({"c_texture_trilinear", texture_scene(false), {.mirror_y = true},
                   {.max_diff = 5, .frac_gt1 = 0.075, .frac_gt8 = 0}});
  cases.push_back({"c_texture_bilinear", texture_scene(false, scene::Filter::Bilinear), {},
                   {.max_diff = 12, .frac_gt1 = 0.012, .frac_gt8 = 0.0008}});
  cases.push_back({"c_texture_nearest", texture_scene(false, scene::Filter::Nearest), {},
                   {.max_diff = 255, .frac_gt1 = 0.001, .frac_gt8 = 0.001, .differing = 80}});
  cases.push_back({"c_texture_lit", texture_scene(true), {}, {.max_diff = 4, .frac_gt1 = 0.015, .frac_gt8 = 0}});
  // Depth planes a fraction of a 1/256 pixel apart flip the odd pixel on an intersection line.
  cases.push_back({"d_depth", depth_scene(), {}, {.max_diff = 255, .frac_gt1 = 0.0001, .frac_gt8 = 0.0001, .differing = 4}});
  bool ok = true;
  for (Case& c : cases) {
    const std::string name = std::string(c.name) + (c.gl.mirror_y ? "_mirror_y" : "") + (c.gl.fbo ? "_fbo" : "");
    raster::RasterScene rs(c.scene);
    raster::RasterOptions opt;
    opt.shading = scene::Shading::Gouraud;
    opt.reflection = scene::Reflection::BlinnPhong;
    opt.cull_backfaces = c.gl.cull_backfaces;
    raster::RasterImage img = raster::render_raster(rs, opt, kW, kH);
    const std::vector<float>& gl = gl_draw_scene(ctx, c.scene, rs, c.gl);
    Agreement a = compare_images(img.color, gl);
    ok &= report(name, a, c.limits);
    dump_images(name, img.color, gl);
  }
  auto [max_l, mean_l] = lambda_difference(ctx);
  const bool lok = max_l <= 0.06 && max_l > 0.0;
  fmt::print("{:<30} |GL lambda - SPEC lambda| on GL's own (s, t): max {:.4f}, mean {:.4f} (limit 0.06)  {}\n",
             "c_lambda", max_l, mean_l, lok ? "ok" : "FAIL");
  ok &= lok;
  return ok;
}

}  // namespace cgpipe::osmesa
