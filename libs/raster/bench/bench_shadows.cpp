// Shadow and per-pixel shading benchmark (issues 4 and 5) against Mesa's llvmpipe through
// OSMesa (OpenGL 3.3 core, GLSL), at 1920x1080, 2 threads and 1:
//   (c)  a ~250k-triangle scene, every material kd_mapped (1024² checker, trilinear mipmaps),
//        per-pixel Phong shading with Blinn-Phong reflection, an ambient, a directional and a
//        point light: render_raster vs a GLSL fragment shader evaluating SPEC section 3's
//        lighting equation term by term with texture() on a LINEAR_MIPMAP_LINEAR sampler.
//   (s0) the depth-only pass from the directional light into 2048² (glPolygonOffset 1.5, 2):
//        render_depth_into (the same DepthImage every frame) vs a depth-only draw (colour mask
//        off) into a 2048² depth FBO.
//   (s1) (c) with render.shadows = map: render_raster vs the GL depth passes of every
//        shadowing light (shadows.hpp: directional 2048² orthographic, point a cube of six
//        2048² faces) and the main pass with sampler2DShadow / samplerCubeShadow 3x3 PCF.
//        Measured only when render_raster honours RasterOptions::shadows (its image differs
//        from the unshadowed one); else printed as "not measured".
//   (v)  stencil shadow volumes of a ~100k-triangle closed torus over a floor, one point
//        light: shadow_volume_masks vs z-fail stencil volumes (glStencilOpSeparate,
//        GL_DEPTH_CLAMP) of the same shadow_volume() geometry; both against a depth buffer
//        drawn beforehand (not timed). Built only when shadow_volume.cpp exists.
// Both sides draw the same RasterScene: world-space positions, normals, uvs and indices as
// VBOs, the texture's own mip pyramid uploaded level by level (GL_RGB32F, so the texels
// match), the scene::Camera's matrices. llvmpipe runs in a forked child per thread count
// (LP_NUM_THREADS is read once, when the screen is made), cgpipe under ThreadLimit. Warm-up
// frames, then the median of many frames (glFinish ends each GL frame); wall and process CPU.
// The GL colour target is OSMesa's RGBA8 buffer (as bench_raster), cgpipe's is float RGB.
// CGPIPE_BENCH_DUMP=DIR writes both sides' images of (c) and (s1) there; CGPIPE_BENCH_GL_TEX8=1
// gives llvmpipe an 8-bit texture instead.
//   bench_bench_shadows [min_frames (default 9) [case letters: c, 0 (s0), 1 (s1), v [--no-peer]]]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/image/io.hpp"
#include "cgpipe/image/quantize.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raster/shadows.hpp"
#include "cgpipe/scene/scene_loader.hpp"
#include "bench_scenes.hpp"

#ifdef CGPIPE_HAVE_OSMESA
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/glext.h>
#endif

namespace {

using namespace cgpipe;
using bench::directional_clip_from_world;
using bench::textured_scene;

constexpr int kWidth = 1920, kHeight = 1080, kWarmup = 2, kMapSize = 2048;
constexpr float kSlopeBias = 1.5f, kBias = 2.0f;  // glPolygonOffset(factor, units) of the depth passes

struct Timing {
  double wall_ms = -1, cpu_ms = -1;
  double count = -1;  // (v): pixels in shadow (non-zero count), to check both sides agree
  double fill = -1;   // (v): volume fragments rasterized (an occlusion query with the depth test off)
};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Warm-up, then at least min_frames frames and at least ~2 s (at most 200); medians per frame.
Timing measure(const std::function<void()>& frame, int min_frames) {
  for (int i = 0; i < kWarmup; ++i) frame();
  std::vector<double> wall, cpu;
  const auto start = std::chrono::steady_clock::now();
  while (int(wall.size()) < min_frames || std::chrono::steady_clock::now() - start < std::chrono::seconds(2)) {
    double c0 = cpu_seconds();
    auto t0 = std::chrono::steady_clock::now();
    frame();
    auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(1e3 * (cpu_seconds() - c0));
    wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (wall.size() >= 200) break;
  }
  return {median(wall), median(cpu)};
}

// ---- the scenes --------------------------------------------------------------------------
// A closed ~100k-triangle torus over a floor, one point light (the volume case).
constexpr const char* kVolumeScene = R"({
  "image": {"width": 1920, "height": 1080},
  "camera": {"eye": [0.5, 3.5, 7.5], "target": [0, 0.7, 0], "up": [0, 1, 0], "fov_y": 45, "near": 0.1, "far": 30},
  "render": {"shading": "phong"},
  "lights": [
    {"type": "ambient", "color": [0.15, 0.15, 0.15]},
    {"type": "point", "position": [1.5, 4.5, 1.5], "color": [1, 1, 1]}
  ],
  "objects": [
    {"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "tessellation": 32},
    {"torus": {"center": [0, 0, 0], "axis": [0, 0, 1], "major": 1.2, "minor": 0.4}, "tessellation": 316,
     "transform": [{"translate": [0, 1.3, 0]}, {"rotate": {"axis": [1, 0, 0], "angle": -60}}]}
  ]
})";

scene::Scene volume_scene() {
  return scene::load_scene_text(kVolumeScene, scene::LoadOptions{.path = "", .allow_files = false});
}

// A point light's cube: 90° faces in GL_TEXTURE_CUBE_MAP_POSITIVE_X + i order, oriented as
// the cube-map face table samples them.
constexpr float kCubeNear = 0.05f, kCubeFar = 40.0f;
std::array<glm::mat4, 6> cube_clip_from_world(glm::vec3 p) {
  const glm::vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const glm::vec3 ups[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
  const glm::mat4 proj = glm::perspective(glm::radians(90.0f), 1.0f, kCubeNear, kCubeFar);
  std::array<glm::mat4, 6> out;
  for (int i = 0; i < 6; ++i) out[size_t(i)] = proj * glm::lookAt(p, p + dirs[i], ups[i]);
  return out;
}

int first_light_of(const raster::RasterScene& rs, raster::LightType t) {
  for (size_t i = 0; i < rs.lights.size(); ++i)
    if (rs.lights[i].type == t) return int(i);
  return -1;
}

// ---- cgpipe side ---------------------------------------------------------------------------
struct Ours {
  Timing t;
  std::string note;   // "not measured: ..." when empty timing
  uint64_t fill = 0;  // (v): volume fragments
  Timing build;       // (v): shadow_volume() of every shadowing light and mesh (single-threaded)
};

Ours ours_shade(const raster::RasterScene& rs, scene::Shadows shadows, int threads, int min_frames) {
  ThreadLimit limit(threads);
  raster::RasterOptions opt;
  opt.shading = scene::Shading::Phong;
  opt.reflection = scene::Reflection::BlinnPhong;
  opt.cull_backfaces = true;
  opt.shadows = shadows;
  Ours o;
  try {
    if (shadows != scene::Shadows::None) {
      raster::RasterOptions plain = opt;
      plain.shadows = scene::Shadows::None;
      raster::RasterImage a = raster::render_raster(rs, plain, kWidth, kHeight);
      raster::RasterImage b = raster::render_raster(rs, opt, kWidth, kHeight);
      if (std::memcmp(a.color.data(), b.color.data(), sizeof(float) * size_t(kWidth) * kHeight * 3) == 0) {
        o.note = "not measured: render_raster ignores RasterOptions::shadows=map in this build (image identical)";
        return o;
      }
    }
    volatile float sink = 0;
    o.t = measure(
        [&] {
          raster::RasterImage img = raster::render_raster(rs, opt, kWidth, kHeight);
          sink = sink + img.color.data()[0];
        },
        min_frames);
    if (const char* dir = std::getenv("CGPIPE_BENCH_DUMP"); dir && threads == 1)
      write_png(std::string(dir) + (shadows == scene::Shadows::None ? "/ours_c.png" : "/ours_s1.png"),
                to_8bit(raster::render_raster(rs, opt, kWidth, kHeight).color));
  } catch (const std::exception& e) {
    o.note = std::string("not measured: ") + e.what();
  }
  return o;
}

// The maps of (s1) alone: ShadowMaps::build as render_raster calls it (the scene's
// render.shadow_map settings: 2048², PCF 3, offsets 1.5 / 2).
Ours ours_maps(const raster::RasterScene& rs, int threads, int min_frames) {
  ThreadLimit limit(threads);
  Ours o;
  try {
    const glm::mat4 cam = rs.camera.clip_from_world(float(kWidth) / float(kHeight));
    volatile size_t sink = 0;
    o.t = measure([&] { sink = sink + raster::ShadowMaps::build(rs, cam, rs.shadow_map).maps().size(); }, min_frames);
  } catch (const std::exception& e) {
    o.note = std::string("not measured: ") + e.what();
  }
  return o;
}

Ours ours_depth(const raster::RasterScene& rs, const glm::mat4& light_clip, int threads, int min_frames) {
  ThreadLimit limit(threads);
  Ours o;
  volatile float sink = 0;
  const raster::DepthPassOptions dopt{.offset_factor = kSlopeBias, .offset_units = kBias};
  raster::DepthImage d;  // drawn into every frame, as GL draws into its one depth texture
  o.t = measure(
      [&] {
        raster::render_depth_into(d, rs, light_clip, kMapSize, kMapSize, dopt);
        sink = sink + d.depth[0];
      },
      min_frames);
  return o;
}

Ours ours_volume(const raster::RasterScene& rs, int threads, int min_frames) {
  Ours o;
#ifdef CGPIPE_HAVE_SHADOW_VOLUME
  ThreadLimit limit(threads);
  try {
    const glm::mat4 cam = rs.camera.clip_from_world(float(kWidth) / float(kHeight));
    const raster::DepthImage depth = raster::render_depth(rs, cam, kWidth, kHeight, {});
    volatile uint32_t sink = 0;
    o.t = measure(
        [&] {
          std::vector<uint32_t> m = raster::shadow_volume_masks(rs, cam, depth, &o.fill);
          sink = sink + m[0];
        },
        min_frames);
    volatile size_t vsink = 0;
    o.build = measure(
        [&] {
          for (int li : raster::shadow_lights(rs))
            for (const raster::RasterMesh& mesh : rs.meshes) vsink = vsink + raster::shadow_volume(mesh, rs.lights[size_t(li)]).indices.size();
        },
        min_frames);
    const std::vector<uint32_t> m = raster::shadow_volume_masks(rs, cam, depth);
    o.t.count = double(std::count_if(m.begin(), m.end(), [](uint32_t v) { return v != 0; }));
  } catch (const std::exception& e) {
    o.note = std::string("not measured: ") + e.what();
  }
#else
  (void)rs, (void)threads, (void)min_frames;
  o.note = "not measured: shadow_volume.cpp (shadow_volume, shadow_volume_masks) not in this build";
#endif
  return o;
}

#ifdef CGPIPE_HAVE_OSMESA
// ---- llvmpipe side ---------------------------------------------------------------------------
constexpr const char* kMainVs = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
uniform mat4 clip_from_world;
out vec3 world; out vec3 nrm; out vec2 st;
void main() {
  world = position; nrm = normal; st = uv;
  gl_Position = clip_from_world * vec4(position, 1.0);
}
)";

// SPEC section 3's equation, Blinn-Phong, local viewer, two-sided; s_i from a 3x3 PCF of the
// light's map (shadow_kind 1: 2D orthographic/perspective map, 2: cube) when shadows are on.
constexpr const char* kMainFs = R"(#version 330 core
in vec3 world; in vec3 nrm; in vec2 st;
uniform vec3 eye, La, ka, kd, ks, ke;
uniform float shininess;
uniform bool textured;
uniform sampler2D kd_map;
uniform int num_lights;
uniform int ltype[4];  // 1 point, 2 directional
uniform vec3 lpos[4], ldir[4], ldiff[4], lspec[4], latt[4];
uniform int shadow_kind[4];
uniform mat4 map_clip_from_world;
uniform sampler2DShadow map2d;
uniform samplerCubeShadow mapcube;
uniform vec2 cube_nf;
uniform float map_size;
out vec4 color;

float pcf2d(vec3 p) {
  vec4 c = map_clip_from_world * vec4(p, 1.0);
  vec3 w = c.xyz / c.w * 0.5 + 0.5;
  if (c.w <= 0.0 || any(lessThan(w.xy, vec2(0.0))) || any(greaterThan(w.xy, vec2(1.0)))) return 1.0;
  // textureOffset takes constant offsets only: the nine taps written out.
  float s = textureOffset(map2d, w, ivec2(-1, -1)) + textureOffset(map2d, w, ivec2(0, -1)) +
            textureOffset(map2d, w, ivec2(1, -1)) + textureOffset(map2d, w, ivec2(-1, 0)) + texture(map2d, w) +
            textureOffset(map2d, w, ivec2(1, 0)) + textureOffset(map2d, w, ivec2(-1, 1)) +
            textureOffset(map2d, w, ivec2(0, 1)) + textureOffset(map2d, w, ivec2(1, 1));
  return s / 9.0;
}

float pcfcube(vec3 d) {
  vec3 a = abs(d);
  float m = max(a.x, max(a.y, a.z));
  vec3 u, v;
  if (m == a.x) { u = vec3(0, 1, 0); v = vec3(0, 0, 1); }
  else if (m == a.y) { u = vec3(1, 0, 0); v = vec3(0, 0, 1); }
  else { u = vec3(1, 0, 0); v = vec3(0, 1, 0); }
  float n = cube_nf.x, f = cube_nf.y;
  float ref = 0.5 * ((f + n) / (f - n) - 2.0 * f * n / ((f - n) * m)) + 0.5;
  float step = 2.0 * m / map_size;
  float s = 0.0;
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) s += texture(mapcube, vec4(d + step * (float(i) * u + float(j) * v), ref));
  return s / 9.0;
}

void main() {
  vec3 n = normalize(nrm);
  if (!gl_FrontFacing) n = -n;
  vec3 v = normalize(eye - world);
  vec3 modulated = ka * La, unmodulated = ke;
  for (int i = 0; i < num_lights; ++i) {
    vec3 l; float att = 1.0;
    if (ltype[i] == 2) {
      l = -ldir[i];
    } else {
      vec3 d = lpos[i] - world;
      float dist = length(d);
      l = d / dist;
      att = 1.0 / (latt[i].x + latt[i].y * dist + latt[i].z * dist * dist);
    }
    float s = 1.0;
    if (shadow_kind[i] == 1) s = pcf2d(world);
    else if (shadow_kind[i] == 2) s = pcfcube(world - lpos[i]);
    float k = att * s;
    if (k == 0.0) continue;
    float ndotl = dot(n, l);
    modulated += k * kd * ldiff[i] * max(ndotl, 0.0);
    if (ndotl > 0.0) {
      vec3 h = normalize(l + v);
      unmodulated += k * ks * lspec[i] * pow(max(dot(n, h), 0.0), shininess);
    }
  }
  vec3 t = textured ? texture(kd_map, st).rgb : vec3(1.0);
  color = vec4(unmodulated + t * modulated, 1.0);
}
)";

constexpr const char* kDepthVs = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 clip_from_world;
void main() { gl_Position = clip_from_world * vec4(position, 1.0); }
)";
constexpr const char* kVolumeVs = R"(#version 330 core
layout(location = 0) in vec4 position;
uniform mat4 clip_from_world;
void main() { gl_Position = clip_from_world * position; }
)";
constexpr const char* kEmptyFs = R"(#version 330 core
void main() {}
)";

GLuint compile(GLenum kind, const char* src) {
  GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    std::fprintf(stderr, "llvmpipe: shader compile failed: %s\n", log);
    return 0;
  }
  return s;
}

GLuint program(const char* vs, const char* fs) {
  GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
  if (!v || !f) return 0;
  GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    std::fprintf(stderr, "llvmpipe: program link failed: %s\n", log);
    return 0;
  }
  return p;
}

GLint loc(GLuint p, const char* name) { return glGetUniformLocation(p, name); }

// One RasterMesh in world space as a VAO (positions 0, normals 1, uvs 2) with its material.
struct GlMesh {
  GLuint vao = 0;
  GLsizei count = 0;
  int material = 0;
};

GlMesh upload(const raster::RasterMesh& m) {
  std::vector<float> pos, nrm, uv;
  for (size_t i = 0; i < m.positions.size(); ++i) {
    glm::vec4 w = m.world_from_object * glm::vec4(m.positions[i], 1.0f);
    glm::vec3 n = glm::normalize(m.normal_from_object * m.normals[i]);
    pos.insert(pos.end(), {w.x / w.w, w.y / w.w, w.z / w.w});
    nrm.insert(nrm.end(), {n.x, n.y, n.z});
    uv.insert(uv.end(), {m.uvs[i].x, m.uvs[i].y});
  }
  GlMesh g;
  g.count = GLsizei(m.indices.size());
  g.material = m.material;
  glGenVertexArrays(1, &g.vao);
  glBindVertexArray(g.vao);
  GLuint b[4];
  glGenBuffers(4, b);
  const std::vector<float>* arrays[3] = {&pos, &nrm, &uv};
  const int sizes[3] = {3, 3, 2};
  for (int k = 0; k < 3; ++k) {
    glBindBuffer(GL_ARRAY_BUFFER, b[k]);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(arrays[k]->size() * sizeof(float)), arrays[k]->data(), GL_STATIC_DRAW);
    glVertexAttribPointer(GLuint(k), sizes[k], GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(GLuint(k));
  }
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b[3]);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * sizeof(uint32_t)), m.indices.data(),
               GL_STATIC_DRAW);
  glBindVertexArray(0);
  return g;
}

// GL_RGB32F (cgpipe's float texels exactly), or GL_RGBA8 with CGPIPE_BENCH_GL_TEX8=1 (what a
// GL program would usually upload; shows how much llvmpipe's float texture path costs).
GLint texture_format() {
  const char* v = std::getenv("CGPIPE_BENCH_GL_TEX8");
  return v && std::string(v) == "1" ? GL_RGBA8 : GL_RGB32F;
}

// The cgpipe pyramid level by level (no glGenerateMipmap: the same texels on both sides).
GLuint upload_texture(const scene::Texture& t) {
  GLuint id;
  glGenTextures(1, &id);
  glBindTexture(GL_TEXTURE_2D, id);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  for (int k = 0; k < t.num_levels(); ++k)
    glTexImage2D(GL_TEXTURE_2D, k, texture_format(), t.width(k), t.height(k), 0, GL_RGB, GL_FLOAT, t.level(k).data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, t.num_levels() - 1);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  return id;
}

void shadow_sampler_params(GLenum target) {
  glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_NEAREST);  // cgpipe's PCF: nearest taps
  glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  glTexParameteri(target, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(target, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
}

// The GL peer of one process: context, uploaded scenes, programs; one method per case.
class Peer {
 public:
  bool init() {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 8,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_) return false;
    buffer_.resize(size_t(kWidth) * kHeight * 4);
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, kWidth, kHeight)) return false;
    main_ = program(kMainVs, kMainFs);
    depth_ = program(kDepthVs, kEmptyFs);
    volume_ = program(kVolumeVs, kEmptyFs);
    return main_ && depth_ && volume_;
  }
  ~Peer() {
    if (ctx_) OSMesaDestroyContext(ctx_);
  }

  void load(const raster::RasterScene& rs) {
    meshes_.clear();
    for (const raster::RasterMesh& m : rs.meshes) meshes_.push_back(upload(m));
    for (const scene::Material& m : rs.materials)
      if (m.kd_map && !m.kd_map->empty() && !textures_.count(m.kd_map.get()))
        textures_[m.kd_map.get()] = upload_texture(*m.kd_map);
  }

  // (s0): depth only into a 2048² depth texture.
  Timing depth_pass(const glm::mat4& light_clip, int min_frames) {
    GLuint tex = depth_texture(GL_TEXTURE_2D);
    GLuint fbo;
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, tex, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return {};
    Timing t = measure(
        [&] {
          draw_depth(fbo, light_clip);
          glFinish();
        },
        min_frames);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteFramebuffers(1, &fbo);
    glDeleteTextures(1, &tex);
    return t;
  }

  // (c) and (s1): the shaded frame, with the depth maps of every shadowing light first.
  // maps_only: the depth passes alone (the part of (s1) that builds the maps).
  Timing shade(const raster::RasterScene& rs, bool shadows, int min_frames, bool maps_only = false) {
    const std::vector<int> casting = raster::shadow_lights(rs);
    GLuint tex2d = 0, texcube = 0, fbo2d = 0;
    GLuint fbocube[6] = {};
    glm::mat4 dir_clip(1.0f);
    std::array<glm::mat4, 6> cube_clip{};
    int dir_light = -1, point_light = -1;
    if (shadows) {
      for (int li : casting) {
        const raster::LightSource& L = rs.lights[size_t(li)];
        if (L.type == raster::LightType::Directional && dir_light < 0) dir_light = li;
        if (L.type == raster::LightType::Point && point_light < 0) point_light = li;
      }
      if (int(casting.size()) != (dir_light >= 0) + (point_light >= 0)) return {};  // this bench's scenes only
      if (dir_light >= 0) {
        dir_clip = directional_clip_from_world(rs, rs.lights[size_t(dir_light)].direction);
        tex2d = depth_texture(GL_TEXTURE_2D);
        shadow_sampler_params(GL_TEXTURE_2D);
        glGenFramebuffers(1, &fbo2d);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo2d);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, tex2d, 0);
        glDrawBuffer(GL_NONE);
        glReadBuffer(GL_NONE);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return {};
      }
      if (point_light >= 0) {
        cube_clip = cube_clip_from_world(rs.lights[size_t(point_light)].position);
        texcube = depth_texture(GL_TEXTURE_CUBE_MAP);
        shadow_sampler_params(GL_TEXTURE_CUBE_MAP);
        glGenFramebuffers(6, fbocube);
        for (int i = 0; i < 6; ++i) {
          glBindFramebuffer(GL_FRAMEBUFFER, fbocube[i]);
          glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + i),
                                 texcube, 0);
          glDrawBuffer(GL_NONE);
          glReadBuffer(GL_NONE);
          if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return {};
        }
      }
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
    }
    glUseProgram(main_);
    const glm::mat4 cam = rs.camera.clip_from_world(float(kWidth) / float(kHeight));
    glUniformMatrix4fv(loc(main_, "clip_from_world"), 1, GL_FALSE, glm::value_ptr(cam));
    glUniform3fv(loc(main_, "eye"), 1, glm::value_ptr(rs.camera.eye));
    glm::vec3 la(0);
    int nl = 0;
    int ltype[4] = {}, kind[4] = {};
    glm::vec3 lpos[4], ldir[4], ldiff[4], lspec[4], latt[4];
    for (size_t i = 0; i < rs.lights.size(); ++i) {
      const raster::LightSource& L = rs.lights[i];
      if (L.type == raster::LightType::Ambient) {
        la += L.diffuse;
        continue;
      }
      if (nl == 4 || L.type == raster::LightType::Spot) return {};  // this bench's scenes only
      ltype[nl] = L.type == raster::LightType::Directional ? 2 : 1;
      lpos[nl] = L.position, ldir[nl] = L.direction, ldiff[nl] = L.diffuse, lspec[nl] = L.specular;
      latt[nl] = L.attenuation;
      kind[nl] = int(i) == dir_light ? 1 : int(i) == point_light ? 2 : 0;
      ++nl;
    }
    glUniform3fv(loc(main_, "La"), 1, glm::value_ptr(la));
    glUniform1i(loc(main_, "num_lights"), nl);
    glUniform1iv(loc(main_, "ltype"), 4, ltype);
    glUniform1iv(loc(main_, "shadow_kind"), 4, kind);
    glUniform3fv(loc(main_, "lpos"), 4, glm::value_ptr(lpos[0]));
    glUniform3fv(loc(main_, "ldir"), 4, glm::value_ptr(ldir[0]));
    glUniform3fv(loc(main_, "ldiff"), 4, glm::value_ptr(ldiff[0]));
    glUniform3fv(loc(main_, "lspec"), 4, glm::value_ptr(lspec[0]));
    glUniform3fv(loc(main_, "latt"), 4, glm::value_ptr(latt[0]));
    glUniformMatrix4fv(loc(main_, "map_clip_from_world"), 1, GL_FALSE, glm::value_ptr(dir_clip));
    glUniform2f(loc(main_, "cube_nf"), kCubeNear, kCubeFar);
    glUniform1f(loc(main_, "map_size"), float(kMapSize));
    glUniform1i(loc(main_, "kd_map"), 0);
    glUniform1i(loc(main_, "map2d"), 1);
    glUniform1i(loc(main_, "mapcube"), 2);
    // Every sampler unit holds a complete texture of its sampler's type (unused ones 1x1).
    if (!tex2d) {
      tex2d = depth_texture(GL_TEXTURE_2D, 1);
      shadow_sampler_params(GL_TEXTURE_2D);
    }
    if (!texcube) {
      texcube = depth_texture(GL_TEXTURE_CUBE_MAP, 1);
      shadow_sampler_params(GL_TEXTURE_CUBE_MAP);
    }
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, tex2d);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_CUBE_MAP, texcube);
    glActiveTexture(GL_TEXTURE0);
    const glm::vec3 bg = rs.image.background;
    Timing t = measure(
        [&] {
          if (shadows) {
            if (dir_light >= 0) draw_depth(fbo2d, dir_clip);
            if (point_light >= 0)
              for (int i = 0; i < 6; ++i) draw_depth(fbocube[i], cube_clip[size_t(i)]);
            glPolygonOffset(0, 0);
            glDisable(GL_POLYGON_OFFSET_FILL);
            if (maps_only) {
              glFinish();
              return;
            }
          }
          glBindFramebuffer(GL_FRAMEBUFFER, 0);
          glViewport(0, 0, kWidth, kHeight);
          glUseProgram(main_);
          glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
          glDepthMask(GL_TRUE);
          glEnable(GL_DEPTH_TEST);
          glDepthFunc(GL_LESS);
          glEnable(GL_CULL_FACE);
          glCullFace(GL_BACK);
          glClearColor(bg.r, bg.g, bg.b, 1);
          glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
          for (const GlMesh& g : meshes_) {
            const scene::Material& m = rs.materials[size_t(g.material)];
            glUniform3fv(loc(main_, "ka"), 1, glm::value_ptr(m.ka));
            glUniform3fv(loc(main_, "kd"), 1, glm::value_ptr(m.kd));
            glUniform3fv(loc(main_, "ks"), 1, glm::value_ptr(m.ks));
            glUniform3fv(loc(main_, "ke"), 1, glm::value_ptr(m.emission));
            glUniform1f(loc(main_, "shininess"), m.shininess);
            const bool textured = m.kd_map && !m.kd_map->empty();
            glUniform1i(loc(main_, "textured"), textured);
            if (textured) glBindTexture(GL_TEXTURE_2D, textures_[m.kd_map.get()]);
            glBindVertexArray(g.vao);
            glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
          }
          glFinish();
        },
        min_frames);
    if (fbo2d) glDeleteFramebuffers(1, &fbo2d);
    if (fbocube[0]) glDeleteFramebuffers(6, fbocube);
    glDeleteTextures(1, &tex2d);
    glDeleteTextures(1, &texcube);
    if (!maps_only) dump_gl(shadows ? "llvmpipe_s1.png" : "llvmpipe_c.png");
    return t;
  }

#ifdef CGPIPE_HAVE_SHADOW_VOLUME
  // (v): z-fail stencil volumes against the camera depth drawn once beforehand.
  Timing volumes(const raster::RasterScene& rs, int min_frames) {
    const glm::mat4 cam = rs.camera.clip_from_world(float(kWidth) / float(kHeight));
    std::vector<std::pair<GLuint, GLsizei>> vols;
    for (int li : raster::shadow_lights(rs))
      for (const raster::RasterMesh& m : rs.meshes) {
        raster::ShadowVolume sv = raster::shadow_volume(m, rs.lights[size_t(li)]);
        if (sv.indices.empty()) continue;
        GLuint vao, b[2];
        glGenVertexArrays(1, &vao);
        glBindVertexArray(vao);
        glGenBuffers(2, b);
        glBindBuffer(GL_ARRAY_BUFFER, b[0]);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(sv.positions.size() * sizeof(glm::vec4)), sv.positions.data(),
                     GL_STATIC_DRAW);
        glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 0, nullptr);
        glEnableVertexAttribArray(0);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b[1]);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(sv.indices.size() * sizeof(uint32_t)), sv.indices.data(),
                     GL_STATIC_DRAW);
        glBindVertexArray(0);
        vols.push_back({vao, GLsizei(sv.indices.size())});
      }
    if (vols.empty()) return {};
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, kWidth, kHeight);
    glUseProgram(depth_);
    glUniformMatrix4fv(loc(depth_, "clip_from_world"), 1, GL_FALSE, glm::value_ptr(cam));
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glClear(GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    for (const GlMesh& g : meshes_) {
      glBindVertexArray(g.vao);
      glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
    }
    glFinish();
    glUseProgram(volume_);
    glUniformMatrix4fv(loc(volume_, "clip_from_world"), 1, GL_FALSE, glm::value_ptr(cam));
    glDepthMask(GL_FALSE);
    glEnable(GL_DEPTH_CLAMP);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, 0, 0xff);
    glStencilOpSeparate(GL_BACK, GL_KEEP, GL_INCR_WRAP, GL_KEEP);   // z-fail: back faces behind the surface +1
    glStencilOpSeparate(GL_FRONT, GL_KEEP, GL_DECR_WRAP, GL_KEEP);  // front faces behind it -1
    Timing t = measure(
        [&] {
          glClear(GL_STENCIL_BUFFER_BIT);
          for (const auto& [vao, count] : vols) {
            glBindVertexArray(vao);
            glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
          }
          glFinish();
        },
        min_frames);
    std::vector<uint8_t> stencil(size_t(kWidth) * kHeight);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, kWidth, kHeight, GL_STENCIL_INDEX, GL_UNSIGNED_BYTE, stencil.data());
    t.count = double(std::count_if(stencil.begin(), stencil.end(), [](uint8_t v) { return v != 0; }));
    GLuint query;
    glGenQueries(1, &query);
    glDepthFunc(GL_ALWAYS);
    glBeginQuery(GL_SAMPLES_PASSED, query);
    for (const auto& [vao, count] : vols) {
      glBindVertexArray(vao);
      glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
    }
    glEndQuery(GL_SAMPLES_PASSED);
    GLuint passed = 0;  // 32 bits suffice below 4G fragments (the 64-bit query is not exported by libOSMesa)
    glGetQueryObjectuiv(query, GL_QUERY_RESULT, &passed);
    glDeleteQueries(1, &query);
    glDepthFunc(GL_LESS);
    t.fill = double(passed);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_DEPTH_CLAMP);
    glDepthMask(GL_TRUE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    return t;
  }
#endif

 private:
  // The default framebuffer as a PNG in $CGPIPE_BENCH_DUMP (to check both sides draw the same).
  void dump_gl(const char* name) {
    const char* dir = std::getenv("CGPIPE_BENCH_DUMP");
    if (!dir) return;
    Image8 img(kWidth, kHeight, 3);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, kWidth, kHeight, GL_RGB, GL_UNSIGNED_BYTE, img.data());
    write_png(std::string(dir) + "/" + name, img);
  }

  GLuint depth_texture(GLenum target, int size = kMapSize) {
    GLuint id;
    glGenTextures(1, &id);
    glBindTexture(target, id);
    if (target == GL_TEXTURE_2D) {
      glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, size, size, 0, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, nullptr);
    } else {
      for (int i = 0; i < 6; ++i)
        glTexImage2D(GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + i), 0, GL_DEPTH_COMPONENT24, size, size, 0,
                     GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, nullptr);
    }
    glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(target, GL_TEXTURE_MAX_LEVEL, 0);
    return id;
  }

  // Depth-only draw of every mesh into fbo (kMapSize²) with glPolygonOffset(1.5, 2), no culling.
  void draw_depth(GLuint fbo, const glm::mat4& clip) {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, kMapSize, kMapSize);
    glUseProgram(depth_);
    glUniformMatrix4fv(loc(depth_, "clip_from_world"), 1, GL_FALSE, glm::value_ptr(clip));
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(kSlopeBias, kBias);
    glClear(GL_DEPTH_BUFFER_BIT);
    for (const GlMesh& g : meshes_) {
      glBindVertexArray(g.vao);
      glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
    }
    glDisable(GL_POLYGON_OFFSET_FILL);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  }

  OSMesaContext ctx_ = nullptr;
  std::vector<uint8_t> buffer_;
  GLuint main_ = 0, depth_ = 0, volume_ = 0;
  std::vector<GlMesh> meshes_;
  std::map<const scene::Texture*, GLuint> textures_;
};
#endif

// The cases that run on both sides, in this order, in one child per thread count.
struct Want {
  bool c = true, s0 = true, s1 = true, v = true;
};
enum PeerCase { kC, kS0, kS1, kS1Maps, kV, kNumCases };

#ifdef CGPIPE_HAVE_OSMESA
std::array<Timing, kNumCases> llvmpipe_series(const Want& want, int threads, int min_frames) {
  std::array<Timing, kNumCases> out{};
  int fd[2];
  if (pipe(fd) != 0) return out;
  std::fflush(stdout);
  pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
    std::array<Timing, kNumCases> t{};
    {
      Peer peer;
      if (peer.init()) {
        if (want.c || want.s0 || want.s1) {
          raster::RasterScene rs(textured_scene());
          peer.load(rs);
          if (want.c) t[kC] = peer.shade(rs, false, min_frames);
          if (want.s0) {
            const int d = first_light_of(rs, raster::LightType::Directional);
            t[kS0] = peer.depth_pass(directional_clip_from_world(rs, rs.lights[size_t(d)].direction), min_frames);
          }
          if (want.s1) {
            t[kS1] = peer.shade(rs, true, min_frames);
            t[kS1Maps] = peer.shade(rs, true, min_frames, true);
          }
        }
#ifdef CGPIPE_HAVE_SHADOW_VOLUME
        if (want.v) {
          raster::RasterScene rs(volume_scene());
          peer.load(rs);
          t[kV] = peer.volumes(rs, min_frames);
        }
#endif
      }
    }
    if (write(fd[1], t.data(), sizeof t) != ssize_t(sizeof t)) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  if (read(fd[0], out.data(), sizeof out) != ssize_t(sizeof out)) out = {};
  close(fd[0]);
  int status = 0;
  if (pid > 0) waitpid(pid, &status, 0);
  return out;
}
#endif

void print_row(const char* name, int threads, uint64_t tris, const Ours& o, const Timing& p, const char* extra = "") {
  if (!o.note.empty()) {
    std::printf("%-26s %3d %7llu   ours %s; llvmpipe %.1f/%.1f ms%s\n", name, threads,
                static_cast<unsigned long long>(tris), o.note.c_str(), p.wall_ms, p.cpu_ms, extra);
  } else {
    std::printf("%-26s %3d %7llu %9.1f/%9.1f %9.1f/%9.1f %11.2f %11.2f%s\n", name, threads,
                static_cast<unsigned long long>(tris), o.t.wall_ms, o.t.cpu_ms, p.wall_ms, p.cpu_ms,
                p.wall_ms > 0 ? o.t.wall_ms / p.wall_ms : 0.0, p.cpu_ms > 0 ? o.t.cpu_ms / p.cpu_ms : 0.0, extra);
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const int min_frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 9;
  Want want;
  if (argc > 2) {
    const std::string keep = argv[2];
    want = {keep.find('c') != std::string::npos, keep.find('0') != std::string::npos,
            keep.find('1') != std::string::npos, keep.find('v') != std::string::npos};
  }
  const bool peer_wanted = !(argc > 3 && std::string(argv[3]) == "--no-peer");
  const int thread_counts[2] = {2, 1};
  std::array<Timing, kNumCases> peer[2]{};
#ifdef CGPIPE_HAVE_OSMESA
  if (peer_wanted)
    for (int k = 0; k < 2; ++k) peer[k] = llvmpipe_series(want, thread_counts[k], min_frames);
#else
  (void)peer_wanted;
#endif
  std::printf("medians per frame (wall ms / process CPU ms); ratio = ours / llvmpipe (< 1: cgpipe faster)\n");
  std::printf("%-26s %3s %7s %19s %19s %11s %11s\n", "case", "thr", "tris", "ours wall/cpu", "llvmpipe wall/cpu",
              "ratio wall", "ratio cpu");
  if (want.c || want.s0 || want.s1) {
    const raster::RasterScene rs(textured_scene());
    const uint64_t tris = rs.num_triangles();
    const int d = first_light_of(rs, raster::LightType::Directional);
    const glm::mat4 light_clip = directional_clip_from_world(rs, rs.lights[size_t(d)].direction);
    for (int k = 0; k < 2; ++k) {
      const int thr = thread_counts[k];
      if (want.c) print_row("c Phong+tex 2 lights 1080p", thr, tris, ours_shade(rs, scene::Shadows::None, thr, min_frames), peer[k][kC]);
      if (want.s0) print_row("s0 depth 2048^2", thr, tris, ours_depth(rs, light_clip, thr, min_frames), peer[k][kS0]);
      if (want.s1)
        print_row("s1 (c)+shadow maps PCF3", thr, tris, ours_shade(rs, scene::Shadows::Map, thr, min_frames), peer[k][kS1],
                  "  [GL: dir 2048^2 + point cube 6x2048^2]");
      if (want.s1) print_row("s1   of which the maps", thr, tris, ours_maps(rs, thr, min_frames), peer[k][kS1Maps]);
    }
  }
  if (want.v) {
    const raster::RasterScene rs(volume_scene());
    const uint64_t tris = rs.num_triangles();
    for (int k = 0; k < 2; ++k) {
      Ours o = ours_volume(rs, thread_counts[k], min_frames);
      char extra[200] = "";
      if (o.note.empty())
        std::snprintf(extra, sizeof extra, "  fill (volume fragments) ours %llu, GL %.0f; shadowed px ours %.0f, GL %.0f",
                      static_cast<unsigned long long>(o.fill), peer[k][kV].fill, o.t.count, peer[k][kV].count);
      print_row("v stencil volumes z-fail", thread_counts[k], tris, o, peer[k][kV], extra);
      if (o.note.empty() && k == 1)
        std::printf("%-26s %3d %7s %9.1f/%9.1f   (ours only; the GL side uploads these volumes once, untimed)\n",
                    "v   shadow_volume() alone", 1, "", o.build.wall_ms, o.build.cpu_ms);
    }
  }
  return 0;
}
