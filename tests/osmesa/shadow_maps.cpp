// Part 3 of the agreement test (issue 5): shadow maps. (1) The depth map: a scene drawn from
// a light through one clip_from_world with glPolygonOffset(factor, units) into a depth
// texture of a framebuffer object (GL_DEPTH_COMPONENT32F, and GL_DEPTH_COMPONENT24 where the
// offset unit r is 2^-24 as in cgpipe's DepthPassOptions), against raster::render_depth.
// (2) The lookup: receiver points and normals in float textures, a GLSL 1.30 fragment
// shader taking pcf x pcf nearest taps of a sampler2DShadow (GL_COMPARE_REF_TO_TEXTURE,
// GL_LEQUAL) at the texel centers around the point's texel, each against the receiver's
// depth extrapolated to that texel center along the receiver's tangent plane (receiver-plane
// depth bias), against the same kernel evaluated in C++ on cgpipe's map; and
// ShadowMaps::visibility itself against its kernel in GLSL 4.00 doubles with
// sampler2DShadow comparisons, on cgpipe's map and on GL's.
#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "cases.hpp"
#include "cgpipe/core/camera.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raster/shadows.hpp"
#include "cgpipe/scene/primitives.hpp"

namespace cgpipe::osmesa {

namespace {

constexpr int kSize = 512;  // map texels per side

scene::Object object(mesh::IndexedMesh m, glm::mat4 world = glm::mat4(1.0f)) {
  scene::Object o;
  o.mesh = std::move(m);
  o.world_from_object = world;
  return o;
}

// A floor box, a sphere, a torus and a box above it; the light looks down at them.
scene::Scene shadow_scene() {
  scene::Scene s;
  s.image.width = s.image.height = kSize;
  s.objects.push_back(object(scene::tessellate(scene::Box{{-4.0f, -1.2f, -4.0f}, {4.0f, -1.0f, 4.0f}}, 16)));
  s.objects.push_back(object(scene::tessellate(scene::Sphere{{-0.9f, 0.0f, 0.3f}, 0.8f}, 48)));
  s.objects.push_back(object(scene::tessellate(scene::Torus{{1.1f, -0.2f, -0.4f}, glm::normalize(glm::vec3(0.4f, 1.0f, 0.2f)),
                                                            0.6f, 0.2f}, 48)));
  s.objects.push_back(object(scene::tessellate(scene::Box{{0.2f, -1.0f, 0.9f}, {1.0f, 0.1f, 1.6f}}, 8)));
  return s;
}

// Triangles with every vertex on the 1/256-pixel grid of an orthographic light (world x, y
// = window x, y; z in [-1, 1] at random, so they tilt and intersect): here snapping changes
// nothing, and any depth difference left is arithmetic.
scene::Scene grid_aligned_scene(glm::mat4& clip_from_world) {
  scene::Scene s;
  Rng rng(13);
  auto q = [&](double lo, double hi) { return float(std::round(rng.uniform(lo, hi) * 256.0) / 256.0); };
  for (int k = 0; k < 300; ++k) {
    float cx = q(16, kSize - 16), cy = q(16, kSize - 16);
    mesh::IndexedMesh m;
    for (int v = 0; v < 3; ++v) m.positions.push_back({cx + q(-60, 60), cy + q(-60, 60), q(-0.9, 0.9)});
    m.add_face({0, 1, 2});
    s.objects.push_back(object(std::move(m)));
  }
  clip_from_world = orthographic(0.0f, float(kSize), 0.0f, float(kSize), 1.0f, 3.0f) *
                    look_at({0.0f, 0.0f, 2.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
  return s;
}

glm::mat4 light_clip_from_world() {
  return perspective(50.0f, 1.0f, 2.0f, 16.0f) * look_at({3.0f, 6.0f, 3.0f}, {0.0f, -0.6f, 0.0f}, {0.0f, 1.0f, 0.0f});
}

struct GlDepthMap {
  GLuint fbo = 0, tex = 0;
  std::vector<float> depth;  // kSize² window depths, row 0 = bottom
};

// Draws the scene's depth from the light into a depth texture attached to a framebuffer.
GlDepthMap gl_depth_map(const GlFunctions& gl, const raster::RasterScene& rs, const glm::mat4& clip_from_world,
                        GLenum internal_format, float factor, float units) {
  GlDepthMap m;
  glGenTextures(1, &m.tex);
  glBindTexture(GL_TEXTURE_2D, m.tex);
  glTexImage2D(GL_TEXTURE_2D, 0, GLint(internal_format), kSize, kSize, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  gl.glGenFramebuffers(1, &m.fbo);
  gl.glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  gl.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, m.tex, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  if (gl.glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) fail("depth framebuffer incomplete");
  glViewport(0, 0, kSize, kSize);
  glDepthRange(0.0, 1.0);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);  // DepthPassOptions' default: both faces
  glDisable(GL_LIGHTING);
  glDisable(GL_TEXTURE_2D);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(factor, units);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixf(glm::value_ptr(clip_from_world));
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glEnableClientState(GL_VERTEX_ARRAY);
  for (const raster::RasterMesh& mesh : rs.meshes) {
    glPushMatrix();
    glMultMatrixf(glm::value_ptr(mesh.world_from_object));
    glVertexPointer(3, GL_FLOAT, 0, mesh.positions.data());
    glDrawElements(GL_TRIANGLES, GLsizei(mesh.indices.size()), GL_UNSIGNED_INT, mesh.indices.data());
    glPopMatrix();
  }
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisable(GL_POLYGON_OFFSET_FILL);
  m.depth.resize(size_t(kSize) * kSize);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, kSize, kSize, GL_DEPTH_COMPONENT, GL_FLOAT, m.depth.data());
  gl.glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDrawBuffer(GL_FRONT);
  glReadBuffer(GL_FRONT);
  return m;
}

void release(const GlFunctions& gl, GlDepthMap& m) {
  gl.glDeleteFramebuffers(1, &m.fbo);
  glDeleteTextures(1, &m.tex);
  m.fbo = m.tex = 0;
}

struct DepthAgreement {
  double max_diff = 0;         // over texels covered in both
  double frac_1e6 = 0;         // texels (all) whose depths agree to 1e-6
  int64_t coverage_diff = 0;   // texels empty (1) in one map only
};

DepthAgreement compare_depth(const std::vector<float>& gl, const raster::DepthImage& cg) {
  DepthAgreement a;
  int64_t agree = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const size_t i = size_t(y) * kSize + size_t(x);
      const float g = gl[i], c = cg.depth[i];
      const bool ge = g >= 1.0f, ce = c >= 1.0f;
      if (ge != ce) ++a.coverage_diff;
      agree += std::fabs(g - c) <= 1e-6f;
      if (ge || ce) continue;
      const double d = std::fabs(double(g) - double(c));
      a.max_diff = std::max(a.max_diff, d);

    }
  a.frac_1e6 = double(agree) / double(gl.size());
  return a;
}

// The offsets alone: (with - without) in GL against the same in cgpipe, over texels covered
// in all four maps; `expected` is cgpipe's mean offset (so the test sees a non-zero one).
struct OffsetAgreement {
  double max_diff = 0, mean_offset = 0, max_rel = 0;
};
OffsetAgreement compare_offsets(const std::vector<float>& gl, const std::vector<float>& gl0, const raster::DepthImage& cg,
                                const raster::DepthImage& cg0) {
  OffsetAgreement a;
  int64_t n = 0;
  for (size_t i = 0; i < gl.size(); ++i) {
    if (gl[i] >= 1 || gl0[i] >= 1 || cg.depth[i] >= 1 || cg0.depth[i] >= 1) continue;
    const double og = double(gl[i]) - gl0[i], oc = double(cg.depth[i]) - cg0.depth[i];
    a.max_diff = std::max(a.max_diff, std::fabs(og - oc));
    // relative to the offset, the 2^-22 floor covering 24-bit steps and float rounding
    a.max_rel = std::max(a.max_rel, std::fabs(og - oc) / (std::fabs(oc) + 0x1p-22));
    a.mean_offset += oc;
    ++n;
  }
  a.mean_offset /= double(std::max<int64_t>(n, 1));
  return a;
}

// ---- the lookup -------------------------------------------------------------------------

constexpr int kRecvW = 256, kRecvH = 256;
constexpr int kPcf = 3;

// Receivers: the floor's top (rows 0..127) and the whole sphere (rows 128..255: its lit
// side, its terminator and the self-shadowed back), on the surfaces exactly.
void receivers(std::vector<glm::vec3>& p, std::vector<glm::vec3>& n) {
  p.resize(size_t(kRecvW) * kRecvH);
  n.resize(p.size());
  for (int y = 0; y < kRecvH; ++y)
    for (int x = 0; x < kRecvW; ++x) {
      const size_t i = size_t(y) * kRecvW + size_t(x);
      if (y < kRecvH / 2) {
        p[i] = {-3.0f + 6.0f * (float(x) + 0.5f) / kRecvW, -1.0f, -3.0f + 6.0f * (float(y) + 0.5f) / (kRecvH / 2)};
        n[i] = {0.0f, 1.0f, 0.0f};
      } else {
        float phi = 6.2831853f * (float(x) + 0.5f) / kRecvW;
        float theta = 3.1415927f * (float(y - kRecvH / 2) + 0.5f) / (kRecvH / 2);
        glm::vec3 d(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
        p[i] = glm::vec3(-0.9f, 0.0f, 0.3f) + 0.8f * d;
        n[i] = d;
      }
    }
}

// The kernel, in C++, written as the shader below (same operations in float).
glm::vec3 to_window(const glm::mat4& L, glm::vec3 p) {
  glm::vec4 c = L * glm::vec4(p, 1.0f);
  return glm::vec3(c) / c.w * 0.5f + 0.5f;
}
float pcf_visibility(const raster::DepthImage& map, const glm::mat4& L, glm::vec3 p, glm::vec3 n) {
  const glm::vec3 w = to_window(L, p);
  const glm::vec3 t1 = glm::normalize(std::fabs(n.x) < 0.9f ? glm::cross(n, glm::vec3(1, 0, 0)) : glm::cross(n, glm::vec3(0, 1, 0)));
  const glm::vec3 t2 = glm::cross(n, t1);
  const glm::vec3 w1 = to_window(L, p + 1e-3f * t1) - w, w2 = to_window(L, p + 1e-3f * t2) - w;
  const float det = w1.x * w2.y - w1.y * w2.x;
  const float size = float(kSize);
  const int cx = int(std::floor(w.x * size)), cy = int(std::floor(w.y * size));
  float lit = 0;
  for (int j = -kPcf / 2; j <= kPcf / 2; ++j)
    for (int i = -kPcf / 2; i <= kPcf / 2; ++i) {
      glm::vec2 tc = (glm::vec2(float(cx + i), float(cy + j)) + 0.5f) / size;
      glm::vec2 d = tc - glm::vec2(w);
      float z = w.z;
      if (std::fabs(det) > 1e-20f) {
        float a = (d.x * w2.y - d.y * w2.x) / det, b = (w1.x * d.y - w1.y * d.x) / det;
        z += a * w1.z + b * w2.z;
      }
      int tx = std::clamp(cx + i, 0, kSize - 1), ty = std::clamp(cy + j, 0, kSize - 1);
      lit += z <= map.at(tx, ty) ? 1.0f : 0.0f;
    }
  return lit / float(kPcf * kPcf);
}

const char* kVertex = R"(#version 130
void main() { gl_Position = gl_Vertex; }
)";
const char* kFragment = R"(#version 130
uniform sampler2D points;
uniform sampler2D normals;
uniform sampler2DShadow map;
uniform mat4 light;
uniform float size;
vec3 to_window(vec3 p) {
  vec4 c = light * vec4(p, 1.0);
  return c.xyz / c.w * 0.5 + 0.5;
}
void main() {
  ivec2 ij = ivec2(gl_FragCoord.xy);
  vec3 p = texelFetch(points, ij, 0).xyz;
  vec3 n = texelFetch(normals, ij, 0).xyz;
  vec3 w = to_window(p);
  vec3 t1 = normalize(abs(n.x) < 0.9 ? cross(n, vec3(1.0, 0.0, 0.0)) : cross(n, vec3(0.0, 1.0, 0.0)));
  vec3 t2 = cross(n, t1);
  vec3 w1 = to_window(p + 1e-3 * t1) - w, w2 = to_window(p + 1e-3 * t2) - w;
  float det = w1.x * w2.y - w1.y * w2.x;
  ivec2 c = ivec2(floor(w.xy * size));
  float lit = 0.0;
  for (int j = -PCF / 2; j <= PCF / 2; ++j)
    for (int i = -PCF / 2; i <= PCF / 2; ++i) {
      vec2 tc = (vec2(c + ivec2(i, j)) + 0.5) / size;
      vec2 d = tc - w.xy;
      float z = w.z;
      if (abs(det) > 1e-20) {
        float a = (d.x * w2.y - d.y * w2.x) / det, b = (w1.x * d.y - w1.y * d.x) / det;
        z += a * w1.z + b * w2.z;
      }
      lit += texture(map, vec3(tc, z));
    }
  gl_FragColor = vec4(lit / float(PCF * PCF), w.z, 0.0, 1.0);
}
)";

struct LookupAgreement {
  double same = 0;      // fraction of receivers with the same visibility
  double max_diff = 0;  // largest |Δ visibility|
  double mean_diff = 0;
  double mean_vis = 0;  // cgpipe's mean visibility (the scene is neither all lit nor all dark)
};

LookupAgreement gl_lookup(GlContext& ctx, const GlDepthMap& map, const raster::DepthImage& cg_map, const glm::mat4& L,
                          const std::vector<glm::vec3>& pts, const std::vector<glm::vec3>& nrm) {
  const GlFunctions& gl = ctx.gl();
  ctx.resize(kRecvW, kRecvH);
  GLuint tex[2];
  glGenTextures(2, tex);
  const std::vector<glm::vec3>* data[2] = {&pts, &nrm};
  for (int k = 0; k < 2; ++k) {
    gl.glActiveTexture(GLenum(GL_TEXTURE0 + k));
    glBindTexture(GL_TEXTURE_2D, tex[k]);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, kRecvW, kRecvH, 0, GL_RGB, GL_FLOAT, data[k]->data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  }
  gl.glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, map.tex);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  const std::string frag = std::string(kFragment).insert(std::string(kFragment).find('\n') + 1,
                                                         fmt::format("#define PCF {}\n", kPcf));
  const GLuint prog = build_program(gl, kVertex, frag.c_str());
  gl.glUseProgram(prog);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "points"), 0);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "normals"), 1);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "map"), 2);
  gl.glUniform1f(gl.glGetUniformLocation(prog, "size"), float(kSize));
  gl.glUniformMatrix4fv(gl.glGetUniformLocation(prog, "light"), 1, GL_FALSE, glm::value_ptr(L));
  glViewport(0, 0, kRecvW, kRecvH);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  gl.glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_FALSE);
  glClear(GL_COLOR_BUFFER_BIT);
  glBegin(GL_QUADS);
  glVertex2f(-1, -1);
  glVertex2f(1, -1);
  glVertex2f(1, 1);
  glVertex2f(-1, 1);
  glEnd();
  const std::vector<float>& out = ctx.finish();
  LookupAgreement a;
  int64_t same = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    float v = pcf_visibility(cg_map, L, pts[i], nrm[i]);
    double d = std::fabs(double(v) - double(out[4 * i]));
    same += d < 1e-6;
    a.max_diff = std::max(a.max_diff, d);
    a.mean_diff += d;
    a.mean_vis += v;
  }
  a.same = double(same) / double(pts.size());
  a.mean_diff /= double(pts.size());
  a.mean_vis /= double(pts.size());
  gl.glUseProgram(0);
  gl.glDeleteProgram(prog);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_NONE);
  glDeleteTextures(2, tex);
  gl.glActiveTexture(GL_TEXTURE0);
  return a;
}

// ShadowMaps::visibility's kernel (shadow_map.cpp) in GLSL 4.00 doubles, the comparisons by
// the sampler2DShadow (GL_LEQUAL, nearest, at the tap's texel center, reference rounded to
// float): the window position of p through the light's clip_from_world, outside the map /
// behind the light / beyond the far plane lit, the receiver plane from the Jacobian of
// world -> window applied to n, its slope capped at 85 degrees, a normal slack of tan 6
// degrees times the 45-degree depth step per texel of tap distance, pcf x pcf taps clamped to
// the map, each compared at its clamped texel's center.
const char* kShadowMapsFragment = R"(#version 400 compatibility
uniform sampler2D points;
uniform sampler2D normals;
uniform sampler2DShadow map;
uniform mat4 light;
uniform int size;
uniform int pcf;
const double kTanNormalSlack = 0.10510423526567647LF;
const double kMaxSlope2 = 130.64609564386LF;
float visibility(dvec3 q, dvec3 dn) {
  dmat4 m = dmat4(light);
  double c[4];
  for (int i = 0; i < 4; ++i) c[i] = m[0][i] * q.x + m[1][i] * q.y + m[2][i] * q.z + m[3][i];
  if (!(c[3] > 0.0LF)) return 1.0;
  double inv_w = 1.0LF / c[3];
  double nx = c[0] * inv_w, ny = c[1] * inv_w, nz = c[2] * inv_w;
  double W = double(size), H = double(size);
  double x = (nx + 1.0LF) * 0.5LF * W, y = (ny + 1.0LF) * 0.5LF * H, z = nz * 0.5LF + 0.5LF;
  if (!(x >= 0.0LF && x <= W && y >= 0.0LF && y <= H)) return 1.0;
  if (z > 1.0LF) return 1.0;
  dvec3 mw = dvec3(m[0][3], m[1][3], m[2][3]);
  dvec3 jx = (dvec3(m[0][0], m[1][0], m[2][0]) - nx * mw) * (0.5LF * W * inv_w);
  dvec3 jy = (dvec3(m[0][1], m[1][1], m[2][1]) - ny * mw) * (0.5LF * H * inv_w);
  dvec3 jz = (dvec3(m[0][2], m[1][2], m[2][2]) - nz * mw) * (0.5LF * inv_w);
  double Nx = dot(cross(jy, jz), dn), Ny = dot(cross(jz, jx), dn), Nz = dot(cross(jx, jy), dn);
  double gx = 0.0LF, gy = 0.0LF;
  if (Nz != 0.0LF) {
    gx = -Nx / Nz;
    gy = -Ny / Nz;
    if (isinf(gx) || isnan(gx) || isinf(gy) || isnan(gy)) gx = gy = 0.0LF;
  }
  dvec3 cxy = cross(jx, jy);
  double area = length(cxy);
  double s45 = area > 0.0LF ? abs(dot(jz, cxy)) / (area * sqrt(area)) : 0.0LF;
  double slack = 0.0LF;
  if (s45 > 0.0LF && !isinf(s45) && !isnan(s45)) {
    double slope2 = (gx * gx + gy * gy) / (s45 * s45);
    if (slope2 > kMaxSlope2) {
      double shrink = sqrt(kMaxSlope2 / slope2);
      gx *= shrink;
      gy *= shrink;
      slope2 = kMaxSlope2;
    }
    slack = kTanNormalSlack * s45 * (1.0LF + slope2);
  } else {
    gx = gy = 0.0LF;
  }
  int ix = min(int(x), size - 1), iy = min(int(y), size - 1);
  int r = pcf / 2;
  float lit = 0.0;
  for (int ty = iy - r; ty <= iy + r; ++ty) {
    int cy = clamp(ty, 0, size - 1);
    double oy = double(cy) + 0.5LF - y, zy = z + gy * oy;
    for (int tx = ix - r; tx <= ix + r; ++tx) {
      int cx = clamp(tx, 0, size - 1);
      double ox = double(cx) + 0.5LF - x;
      double zt = zy + gx * ox - slack * sqrt(ox * ox + oy * oy);
      lit += texture(map, vec3((float(cx) + 0.5) / float(size), (float(cy) + 0.5) / float(size), float(zt)));
    }
  }
  return lit / float((2 * r + 1) * (2 * r + 1));
}
void main() {
  ivec2 ij = ivec2(gl_FragCoord.xy);
  gl_FragColor = vec4(visibility(dvec3(texelFetch(points, ij, 0).xyz), dvec3(texelFetch(normals, ij, 0).xyz)), 0.0, 0.0, 1.0);
}
)";

// Runs kShadowMapsFragment over the receivers on the depth texture `map_tex` (size² texels)
// and compares with ShadowMaps::visibility of light `light`.
LookupAgreement gl_lookup_shadow_maps(GlContext& ctx, GLuint map_tex, int size, const glm::mat4& L, int pcf,
                                      const raster::ShadowMaps& sm, int light, const std::vector<glm::vec3>& pts,
                                      const std::vector<glm::vec3>& nrm) {
  const GlFunctions& gl = ctx.gl();
  ctx.resize(kRecvW, kRecvH);
  GLuint tex[2];
  glGenTextures(2, tex);
  const std::vector<glm::vec3>* data[2] = {&pts, &nrm};
  for (int k = 0; k < 2; ++k) {
    gl.glActiveTexture(GLenum(GL_TEXTURE0 + k));
    glBindTexture(GL_TEXTURE_2D, tex[k]);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, kRecvW, kRecvH, 0, GL_RGB, GL_FLOAT, data[k]->data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  }
  gl.glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, map_tex);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  const GLuint prog = build_program(gl, kVertex, kShadowMapsFragment);
  gl.glUseProgram(prog);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "points"), 0);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "normals"), 1);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "map"), 2);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "size"), size);
  gl.glUniform1i(gl.glGetUniformLocation(prog, "pcf"), pcf);
  gl.glUniformMatrix4fv(gl.glGetUniformLocation(prog, "light"), 1, GL_FALSE, glm::value_ptr(L));
  glViewport(0, 0, kRecvW, kRecvH);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  gl.glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_FALSE);
  glClear(GL_COLOR_BUFFER_BIT);
  glBegin(GL_QUADS);
  glVertex2f(-1, -1);
  glVertex2f(1, -1);
  glVertex2f(1, 1);
  glVertex2f(-1, 1);
  glEnd();
  const std::vector<float>& out = ctx.finish();
  LookupAgreement a;
  int64_t same = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const float v = sm.visibility(light, pts[i], nrm[i]);
    const double d = std::fabs(double(v) - double(out[4 * i]));
    same += d < 1e-6;
    a.max_diff = std::max(a.max_diff, d);
    a.mean_diff += d;
    a.mean_vis += v;
  }
  a.same = double(same) / double(pts.size());
  a.mean_diff /= double(pts.size());
  a.mean_vis /= double(pts.size());
  gl.glUseProgram(0);
  gl.glDeleteProgram(prog);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_NONE);
  glDeleteTextures(2, tex);
  gl.glActiveTexture(GL_TEXTURE0);
  return a;
}

// ShadowMaps (render.shadows "map") for a spot light over the shadow scene: its map and
// visibility against GL's. Returns false when a limit is exceeded.
bool run_shadow_maps_visibility(GlContext& ctx) {
  const GlFunctions& gl = ctx.gl();
  scene::Scene s = shadow_scene();
  const glm::vec3 pos(3.0f, 6.0f, 3.0f);
  s.lights.push_back({.type = scene::LightType::Spot, .position = pos,
                      .direction = glm::normalize(glm::vec3(0.0f, -0.6f, 0.0f) - pos), .cutoff = 35.0f});
  const raster::RasterScene rs(s);
  scene::ShadowMapSettings settings;
  settings.size = kSize;
  settings.pcf = 3;
  const raster::ShadowMaps sm = raster::ShadowMaps::build(rs, rs.camera.clip_from_world(1.0f), settings);
  if (sm.maps().size() != 1 || sm.maps()[0].faces.size() != 1) fail("expected one single-face shadow map");
  const raster::ShadowMapFace& face = sm.maps()[0].faces[0];
  const int size = face.depth.width;
  std::vector<glm::vec3> pts, nrm;
  receivers(pts, nrm);
  bool ok = true;
  // (1) The lookup alone: cgpipe's own map uploaded as a 32F depth texture.
  {
    GLuint t = 0;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, size, size, 0, GL_DEPTH_COMPONENT, GL_FLOAT, face.depth.depth.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
    LookupAgreement la = gl_lookup_shadow_maps(ctx, t, size, face.clip_from_world, settings.pcf, sm, 0, pts, nrm);
    const bool pass = la.same >= 0.9999 && la.max_diff <= 1.0 / 9 + 1e-6;
    fmt::print("{:<40} same {:8.4f}%  max |Δ| {:.4f}  mean |Δ| {:.2e}  (mean visibility {:.3f}; limits same >= 99.99%, "
               "max <= 1/9)  {}\n",
               "shadowmaps_visibility_on_cgpipe_map", 100 * la.same, la.max_diff, la.mean_diff, la.mean_vis,
               pass ? "ok" : "FAIL");
    ok &= pass;
    glDeleteTextures(1, &t);
  }
  // (2) End to end: GL's own map through the same matrix with glPolygonOffset(slope_bias,
  // bias / 2) into a 24-bit depth texture (llvmpipe's unit there is 2^-23, cgpipe's 2^-24).
  {
    if (size != kSize) fail("shadow map size {} != {}", size, kSize);
    GlDepthMap gm = gl_depth_map(gl, rs, face.clip_from_world, GL_DEPTH_COMPONENT24, settings.slope_bias,
                                 settings.bias / 2);
    LookupAgreement la = gl_lookup_shadow_maps(ctx, gm.tex, size, face.clip_from_world, settings.pcf, sm, 0, pts, nrm);
    const bool pass = la.same >= 0.999 && la.max_diff <= 1.0 / 9 + 1e-6;
    fmt::print("{:<40} same {:8.4f}%  max |Δ| {:.4f}  mean |Δ| {:.2e}  (mean visibility {:.3f}; limits same >= 99.9%, "
               "max <= 1/9)  {}\n",
               "shadowmaps_visibility_on_gl_map", 100 * la.same, la.max_diff, la.mean_diff, la.mean_vis,
               pass ? "ok" : "FAIL");
    ok &= pass;
    release(gl, gm);
  }
  return ok;
}

struct DepthCase {
  const char* name;
  GLenum format;
  float factor, units;
  double min_frac_1e6;    // limits: texels agreeing to 1e-6
  double max_diff;        // largest |Δdepth| where both are covered
  double max_offset_rel;  // largest |Δoffset| / (offset + 2^-22): the offset alone
  float cg_units_scale = 1;  // cgpipe drawn with units · this (llvmpipe's unit is 2^-23, see README)
};

bool run_depth_cases(GlContext& ctx, const char* prefix, const raster::RasterScene& rs, const glm::mat4& L,
                     const DepthCase* cases, size_t num_cases, bool lookup) {
  const GlFunctions& gl = ctx.gl();
  bool ok = true;
  std::vector<glm::vec3> pts, nrm;
  receivers(pts, nrm);
  GlDepthMap gl0[2];  // no offset, 32F and 24
  raster::DepthImage cg0 = raster::render_depth(rs, L, kSize, kSize, {});
  gl0[0] = gl_depth_map(gl, rs, L, GL_DEPTH_COMPONENT32F, 0, 0);
  gl0[1] = gl_depth_map(gl, rs, L, GL_DEPTH_COMPONENT24, 0, 0);
  for (size_t ci = 0; ci < num_cases; ++ci) {
    const DepthCase& c = cases[ci];
    GlDepthMap gm = gl_depth_map(gl, rs, L, c.format, c.factor, c.units);
    raster::DepthImage cm = raster::render_depth(rs, L, kSize, kSize, {.offset_factor = c.factor, .offset_units = c.units * c.cg_units_scale});
    DepthAgreement a = compare_depth(gm.depth, cm);
    OffsetAgreement o = compare_offsets(gm.depth, gl0[c.format == GL_DEPTH_COMPONENT24].depth, cm, cg0);
    bool pass = a.frac_1e6 >= c.min_frac_1e6 && a.max_diff <= c.max_diff && a.coverage_diff == 0 &&
                o.max_rel <= c.max_offset_rel;
    fmt::print("{:<40} max |Δdepth| {:.2e}  agree to 1e-6: {:7.3f}%  coverage differs: {}  mean offset {:.3e}, max "
               "|Δoffset| {:.2e} = {:.4f} of it  (limits {:.0e}, >= {}%, 0, {})  {}\n",
               fmt::format("{}_{}", prefix, c.name), a.max_diff, 100 * a.frac_1e6, a.coverage_diff, o.mean_offset,
               o.max_diff, o.max_rel, c.max_diff, 100 * c.min_frac_1e6, c.max_offset_rel, pass ? "ok" : "FAIL");
    ok &= pass;
    if (lookup && c.format == GL_DEPTH_COMPONENT32F && c.factor > 0 && c.units == 0) {
      LookupAgreement la = gl_lookup(ctx, gm, cm, L, pts, nrm);
      bool lpass = la.same >= 0.999 && la.max_diff <= 1.0 / 9 + 1e-6;
      fmt::print("{:<40} PCF {}x{} visibility: same {:8.4f}%  max |Δ| {:.4f}  mean |Δ| {:.2e}  (mean visibility {:.3f}; "
                 "limits same >= 99.9%, max <= 1/9)  {}\n",
                 fmt::format("{}_pcf_lookup", prefix), kPcf, kPcf, 100 * la.same, la.max_diff, la.mean_diff, la.mean_vis,
                 lpass ? "ok" : "FAIL");
      ok &= lpass;
    }
    release(gl, gm);
  }
  release(gl, gl0[0]);
  release(gl, gl0[1]);
  return ok;
}

}  // namespace

bool run_shadow_maps(GlContext& ctx) {
  bool ok = true;
  // Limits from the measured agreement (README.md). Perspective scene: cgpipe interpolates
  // depth over the vertices snapped to 1/256 pixel, llvmpipe over the unsnapped ones, so
  // depths differ by up to ~1/100 pixel times the depth slope (1e-4 on the steepest
  // triangles) and the slope term of the offset by ~1% on near edge-on triangles.
  {
    const scene::Scene s = shadow_scene();
    const raster::RasterScene rs(s);
    const DepthCase cases[] = {
        {"depth32f_no_offset", GL_DEPTH_COMPONENT32F, 0.0f, 0.0f, 0.98, 2e-4, 0},
        {"depth32f_factor1.5", GL_DEPTH_COMPONENT32F, 1.5f, 0.0f, 0.98, 2e-4, 0.02},
        {"depth32f_units4", GL_DEPTH_COMPONENT32F, 0.0f, 4.0f, 0.98, 2e-4, 0.5},
        {"depth24_units4_as_cg_units8", GL_DEPTH_COMPONENT24, 0.0f, 4.0f, 0.98, 2e-4, 0.5, 2},
        {"depth24_factor1.5_units2_as_cg_units4", GL_DEPTH_COMPONENT24, 1.5f, 2.0f, 0.98, 2e-4, 0.02, 2},
    };
    ok &= run_depth_cases(ctx, "persp", rs, light_clip_from_world(), cases, std::size(cases), true);
  }
  // Grid-aligned vertices: no snapping, so what is left is arithmetic: float rounding of the
  // plane setup on these steep slivers (up to 3.5e-5), and the offset exactly (the slope of
  // the same plane).
  {
    glm::mat4 L;
    const scene::Scene s = grid_aligned_scene(L);
    const raster::RasterScene rs(s);
    const DepthCase cases[] = {
        {"depth32f_no_offset", GL_DEPTH_COMPONENT32F, 0.0f, 0.0f, 0.995, 1e-4, 0},
        {"depth32f_factor1.5", GL_DEPTH_COMPONENT32F, 1.5f, 0.0f, 0.995, 1e-4, 2e-3},
        {"depth24_factor1.5_units2_as_cg_units4", GL_DEPTH_COMPONENT24, 1.5f, 2.0f, 0.995, 1e-4, 2e-3, 2},
    };
    ok &= run_depth_cases(ctx, "ortho_grid", rs, L, cases, std::size(cases), false);
  }
  ok &= run_shadow_maps_visibility(ctx);
  return ok;
}

}  // namespace cgpipe::osmesa
