// The strict JSON scene reader (SPEC.md section 3). Every section goes through a
// json::ObjectReader, so a key nobody took is an error naming it and its line; every number is
// range- and finiteness-checked where it is read. Referenced files (meshes, textures, cube
// faces) are resolved relative to the scene file and loaded once per scene (texture cache).
// Values inserted by --set overrides carry the negative line -(k+1) for override k, so an
// error about them is reported as being about that override.
#include "cgpipe/scene/scene_loader.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>

#include "cgpipe/core/bbox.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "cgpipe/core/transform3d.hpp"
#include "cgpipe/geometry/bezier_patch.hpp"
#include "cgpipe/geometry/curve_file.hpp"
#include "cgpipe/geometry/subdivision.hpp"
#include "cgpipe/image/io.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/topology.hpp"

namespace cgpipe::scene {

using json::ObjectReader;
using json::Value;

namespace {

// Total triangles the primitives of one scene may tessellate into (bounded memory).
constexpr int64_t kMaxTessellatedTriangles = int64_t(32) << 20;

struct Context {
  std::string path;
  bool allow_files = true;
  std::map<std::string, std::shared_ptr<const Texture>> textures;       // key: enc + path
  std::map<std::string, std::shared_ptr<const Texture>> builtin_textures;  // raw name
  std::map<std::string, std::shared_ptr<const mesh::IndexedMesh>> meshes;  // resolved path
  int64_t tessellated_triangles = 0;
};

[[noreturn]] void fail_line(int line, const std::string& msg) { throw Error(msg, {}, line); }

std::string resolve(const Context& ctx, const Value& ref, const char* what) {
  const std::string& name = ref.as_string();
  if (name.empty()) fail_line(ref.line(), fmt::format("{}: empty file name", what));
  if (!ctx.allow_files)
    fail_line(ref.line(), fmt::format("{} '{}': this scene may not reference files", what, name));
  return resolve_relative(ctx.path, name);
}

float finite_float(const Value& v, std::string_view key) {
  double d = v.as_number();
  float f = float(d);
  if (!std::isfinite(f)) fail_line(v.line(), fmt::format("'{}' must be a finite number", key));
  return f;
}

// A number in [lo, hi] (finite), default `def` when absent.
float number_in(ObjectReader& r, std::string_view key, float def, double lo, double hi) {
  const Value* v = r.optional(key);
  if (!v) return def;
  float f = finite_float(*v, key);
  if (!(f >= lo && f <= hi))
    fail_line(v->line(), fmt::format("'{}' must be in [{}, {}], found {}", key, lo, hi, v->as_number()));
  return f;
}

float positive(ObjectReader& r, std::string_view key, float def) {
  const Value* v = r.optional(key);
  if (!v) return def;
  float f = finite_float(*v, key);
  if (!(f > 0.0f)) fail_line(v->line(), fmt::format("'{}' must be > 0, found {}", key, v->as_number()));
  return f;
}

glm::vec3 vec3_value(const Value& v, std::string_view key) {
  double d[3];
  json::read_finite(v, d, 3, fmt::format("'{}'", key));
  glm::vec3 out{float(d[0]), float(d[1]), float(d[2])};
  if (!std::isfinite(out.x) || !std::isfinite(out.y) || !std::isfinite(out.z))
    fail_line(v.line(), fmt::format("'{}' must be finite", key));
  return out;
}

glm::vec3 vec3(ObjectReader& r, std::string_view key, glm::vec3 def) {
  const Value* v = r.optional(key);
  return v ? vec3_value(*v, key) : def;
}

glm::vec3 unit_vec3(ObjectReader& r, std::string_view key, glm::vec3 def, bool required = false) {
  const Value* v = required ? &r.required(key) : r.optional(key);
  if (!v) return def;
  glm::vec3 d = vec3_value(*v, key);
  float len = glm::length(d);
  if (!(len > 0.0f) || !std::isfinite(len)) fail_line(v->line(), fmt::format("'{}' must not be zero", key));
  return d / len;
}

template <class E>
E choice(ObjectReader& r, std::string_view key, E def, std::initializer_list<std::pair<std::string_view, E>> opts) {
  const Value* v = r.optional(key);
  if (!v) return def;
  const std::string& s = v->as_string();
  std::string list;
  for (auto& [name, e] : opts) {
    if (s == name) return e;
    list += fmt::format("{}'{}'", list.empty() ? "" : ", ", name);
  }
  fail_line(v->line(), fmt::format("'{}' must be one of {}, found '{}'", key, list, s));
}

int integer_in(ObjectReader& r, std::string_view key, int def, int lo, int hi) {
  return int(r.integer(key, def, lo, hi));
}

// ---- sections -----------------------------------------------------------------------

void read_image(const Value& v, ImageSettings& img) {
  ObjectReader r(v, "image");
  const Value* wv = r.optional("width");
  const Value* hv = r.optional("height");
  img.width = integer_in(r, "width", img.width, 1, kMaxImageDim);
  img.height = integer_in(r, "height", img.height, 1, kMaxImageDim);
  try {
    check_image_size(img.width, img.height, 4);
  } catch (Error& e) {
    e.with_line(wv ? wv->line() : hv ? hv->line() : v.line());
    throw;
  }
  img.background = vec3(r, "background", img.background);
  r.finish();
}

void read_output(const Value& v, OutputSettings& out) {
  ObjectReader r(v, "output");
  out.encoding = choice(r, "encoding", out.encoding, {{"linear", Encoding::Linear}, {"srgb", Encoding::Srgb}});
  r.finish();
}

void read_camera(const Value& v, Camera& c) {
  ObjectReader r(v, "camera");
  c.eye = vec3(r, "eye", c.eye);
  c.target = vec3(r, "target", c.target);
  c.up = vec3(r, "up", c.up);
  c.projection = choice(r, "projection", c.projection,
                        {{"perspective", Projection::Perspective}, {"orthographic", Projection::Orthographic}});
  const Value* fov = r.optional("fov_y");
  if (fov) c.fov_y = finite_float(*fov, "fov_y");
  const Value* oh = r.optional("ortho_height");
  if (oh) c.ortho_height = finite_float(*oh, "ortho_height");
  if (const Value* n = r.optional("near")) c.near = finite_float(*n, "near");
  if (const Value* f = r.optional("far")) c.far = finite_float(*f, "far");
  r.finish();
  try {
    validate(c);
  } catch (Error& e) {
    e.with_line(v.line());
    throw;
  }
}

void read_render(const Value& v, RenderSettings& s) {
  ObjectReader r(v, "render");
  s.renderer = choice(r, "renderer", s.renderer,
                      {{"raster", Renderer::Raster}, {"raytrace", Renderer::Raytrace}, {"pathtrace", Renderer::Pathtrace}});
  s.shading = choice(r, "shading", s.shading,
                     {{"flat", Shading::Flat}, {"gouraud", Shading::Gouraud}, {"phong", Shading::Phong}});
  s.reflection = choice(r, "reflection", s.reflection,
                        {{"phong", Reflection::Phong}, {"blinn-phong", Reflection::BlinnPhong}});
  s.visibility = choice(r, "visibility", s.visibility,
                        {{"zbuffer", Visibility::ZBuffer}, {"painter", Visibility::Painter}, {"bsp", Visibility::Bsp}});
  s.cull_backfaces = r.boolean("cull_backfaces", s.cull_backfaces);
  s.shadows = choice(r, "shadows", s.shadows,
                     {{"none", Shadows::None}, {"planar", Shadows::Planar}, {"projective", Shadows::Projective},
                      {"volume", Shadows::Volume}, {"map", Shadows::Map}});
  if (const Value* sm = r.optional("shadow_map")) {
    ObjectReader a(*sm, "render.shadow_map");
    s.shadow_map.size = integer_in(a, "size", s.shadow_map.size, 16, 16384);
    s.shadow_map.pcf = integer_in(a, "pcf", s.shadow_map.pcf, 1, 15);
    if (s.shadow_map.pcf % 2 == 0) fail_line(sm->line(), "'pcf' must be odd (the filter is centred on the texel)");
    s.shadow_map.bias = number_in(a, "bias", s.shadow_map.bias, 0.0, 1e6);
    s.shadow_map.slope_bias = number_in(a, "slope_bias", s.shadow_map.slope_bias, 0.0, 1e6);
    a.finish();
  }
  if (const Value* aa = r.optional("aa")) {
    ObjectReader a(*aa, "render.aa");
    s.aa.method = choice(a, "method", s.aa.method, {{"none", AaMethod::None}, {"ssaa", AaMethod::Ssaa}, {"msaa", AaMethod::Msaa}});
    s.aa.samples = integer_in(a, "samples", s.aa.samples, 1, 64);
    s.aa.filter = choice(a, "filter", s.aa.filter, {{"box", AaFilter::Box}, {"tent", AaFilter::Tent}, {"gaussian", AaFilter::Gaussian}});
    a.finish();
  }
  s.rasterizer = choice(r, "rasterizer", s.rasterizer, {{"edge", RasterizerKind::Edge}, {"scanline", RasterizerKind::Scanline}});
  s.max_depth = integer_in(r, "max_depth", s.max_depth, 0, 64);
  s.min_weight = number_in(r, "min_weight", s.min_weight, 0.0, 1.0);
  s.spp = integer_in(r, "spp", s.spp, 1, 65536);
  r.finish();
}

Light read_light(const Value& v, size_t index) {
  ObjectReader r(v, fmt::format("light {}", index));
  Light l;
  r.required("type");
  l.type = choice(r, "type", LightType::Point,
                  {{"ambient", LightType::Ambient}, {"point", LightType::Point},
                   {"directional", LightType::Directional}, {"spot", LightType::Spot}});
  glm::vec3 color = vec3(r, "color", glm::vec3(1.0f));
  if (l.type == LightType::Ambient) {
    l.ambient = color;
    l.diffuse = l.specular = glm::vec3(0.0f);
    r.finish();
    return l;
  }
  l.diffuse = vec3(r, "diffuse", color);
  l.specular = vec3(r, "specular", color);
  if (l.is_positional()) {
    l.position = vec3_value(r.required("position"), "position");
    if (const Value* a = r.optional("attenuation")) {
      l.attenuation = vec3_value(*a, "attenuation");
      if (l.attenuation.x < 0 || l.attenuation.y < 0 || l.attenuation.z < 0 ||
          l.attenuation.x + l.attenuation.y + l.attenuation.z <= 0)
        fail_line(a->line(), "'attenuation' must be non-negative and not all zero");
    }
  }
  if (l.type == LightType::Directional || l.type == LightType::Spot)
    l.direction = unit_vec3(r, "direction", l.direction, true);
  if (l.type == LightType::Spot) {
    if (const Value* c = r.optional("cutoff")) {
      l.cutoff = finite_float(*c, "cutoff");
      if (!(l.cutoff == 180.0f || (l.cutoff >= 0.0f && l.cutoff <= 90.0f)))
        fail_line(c->line(), fmt::format("'cutoff' must be 180 or in [0, 90], found {}", c->as_number()));
    }
    l.exponent = number_in(r, "exponent", l.exponent, 0.0, 128.0);
  }
  r.finish();
  return l;
}

std::shared_ptr<const Texture> load_texture(Context& ctx, const Value& ref, bool srgb, const char* what) {
  if (!ref.is_string()) ref.as_string();  // throws the type error at its line
  auto b = ctx.builtin_textures.find(ref.as_string());
  if (b != ctx.builtin_textures.end()) return b->second;
  std::string path = resolve(ctx, ref, what);
  std::string key = (srgb ? "srgb:" : "linear:") + path;
  auto it = ctx.textures.find(key);
  if (it != ctx.textures.end()) return it->second;
  auto tex = std::make_shared<const Texture>(read_texture(path, srgb));
  ctx.textures.emplace(key, tex);
  return tex;
}

Material read_material(Context& ctx, const std::string& name, const Value& v) {
  ObjectReader r(v, fmt::format("material '{}'", name));
  Material m;
  m.name = name;
  m.ka = vec3(r, "ka", m.ka);
  m.kd = vec3(r, "kd", m.kd);
  m.ks = vec3(r, "ks", m.ks);
  m.emission = vec3(r, "emission", m.emission);
  m.shininess = number_in(r, "shininess", m.shininess, 0.0, 10000.0);
  m.kd_map_encoding = choice(r, "kd_map_encoding", m.kd_map_encoding,
                             {{"linear", Encoding::Linear}, {"srgb", Encoding::Srgb}});
  if (const Value* t = r.optional("kd_map"))
    m.kd_map = load_texture(ctx, *t, m.kd_map_encoding == Encoding::Srgb, "kd_map");
  m.sampler.wrap = choice(r, "wrap", m.sampler.wrap, {{"repeat", Wrap::Repeat}, {"clamp", Wrap::Clamp}, {"mirror", Wrap::Mirror}});
  m.sampler.filter = choice(r, "filter", m.sampler.filter,
                            {{"nearest", Filter::Nearest}, {"bilinear", Filter::Bilinear}, {"trilinear", Filter::Trilinear}});
  if (const Value* t = r.optional("bump_map")) m.bump_map = load_texture(ctx, *t, false, "bump_map");
  if (const Value* s = r.optional("bump_scale")) m.bump_scale = finite_float(*s, "bump_scale");
  if (const Value* t = r.optional("normal_map")) m.normal_map = load_texture(ctx, *t, false, "normal_map");
  if (const Value* t = r.optional("displacement_map")) m.displacement_map = load_texture(ctx, *t, false, "displacement_map");
  if (const Value* s = r.optional("displacement_scale")) m.displacement_scale = finite_float(*s, "displacement_scale");
  m.reflect = number_in(r, "reflect", m.reflect, 0.0, 1.0);
  m.transmit = number_in(r, "transmit", m.transmit, 0.0, 1.0);
  m.ior = positive(r, "ior", m.ior);
  m.environment = r.boolean("environment", m.environment);
  m.fresnel = r.boolean("fresnel", m.fresnel);
  r.finish();
  return m;
}

Environment read_environment(Context& ctx, const Value& v) {
  ObjectReader r(v, "environment");
  const Value* cube = r.optional("cube");
  const Value* equirect = r.optional("equirect");
  const Value* sphere = r.optional("sphere");
  if (int(cube != nullptr) + int(equirect != nullptr) + int(sphere != nullptr) != 1)
    fail_line(v.line(), "'environment' needs exactly one of 'cube', 'equirect' or 'sphere'");
  r.finish();
  Environment env;
  if (!cube) {
    const Value& ref = equirect ? *equirect : *sphere;
    env.kind = equirect ? EnvironmentKind::Equirect : EnvironmentKind::Sphere;
    if (!ref.is_string()) ref.as_string();
    env.map = read_texture(resolve(ctx, ref, equirect ? "equirect map" : "sphere map"), false);
    return env;
  }
  const auto& faces = cube->as_array();
  if (faces.size() != 6)
    fail_line(cube->line(), fmt::format("'cube' must list 6 faces (px nx py ny pz nz), found {}", faces.size()));
  std::array<ImageF, 6> images;
  for (size_t i = 0; i < 6; ++i) {
    if (!faces[i].is_string()) faces[i].as_string();
    std::string path = resolve(ctx, faces[i], "cube face");
    images[i] = read_imagef(path);
  }
  try {
    env.cube = make_cube_map(std::move(images));
  } catch (Error& e) {
    e.with_line(cube->line());
    throw;
  }
  return env;
}

glm::mat4 read_transform_item(const Value& item) {
  ObjectReader r(item, "transform step");
  const auto& members = item.as_object();
  if (members.size() != 1)
    fail_line(item.line(), "a transform step must have exactly one key (translate, rotate, scale or matrix)");
  glm::mat4 m(1.0f);
  if (const Value* t = r.optional("translate")) {
    m = xform3d::translate(vec3_value(*t, "translate"));
  } else if (const Value* s = r.optional("scale")) {
    m = s->is_number() ? xform3d::scale(glm::vec3(finite_float(*s, "scale"))) : xform3d::scale(vec3_value(*s, "scale"));
  } else if (const Value* ro = r.optional("rotate")) {
    ObjectReader rr(*ro, "rotate");
    glm::vec3 axis = vec3_value(rr.required("axis"), "axis");
    float angle = finite_float(rr.required("angle"), "angle");
    rr.finish();
    try {
      m = xform3d::rotate(angle, axis);
    } catch (Error& e) {
      e.with_line(ro->line());
      throw;
    }
  } else if (const Value* mv = r.optional("matrix")) {
    double d[16];
    json::read_finite(*mv, d, 16, "'matrix' (16 numbers, column-major)");
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 4; ++k) {
        m[c][k] = float(d[c * 4 + k]);
        if (!std::isfinite(m[c][k])) fail_line(mv->line(), "'matrix' must be finite");
      }
  }
  r.finish();
  return m;
}

glm::mat4 read_transform(const Value& v) {
  if (v.is_object()) return read_transform_item(v);
  std::vector<glm::mat4> list;
  for (const Value& item : v.as_array()) list.push_back(read_transform_item(item));
  glm::mat4 m = xform3d::compose(list);
  for (int c = 0; c < 4; ++c)
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(m[c][k])) fail_line(v.line(), "the composed transform is not finite");
  return m;
}

// Triangulates, makes normals present and unit (SPEC's vertex normals where the file has
// none; computed ones replace zero or non-finite file normals).
void prepare_render_mesh(mesh::IndexedMesh& m) {
  if (!m.is_triangle_mesh()) m = mesh::triangulate(m);
  std::vector<glm::vec3> computed;
  auto computed_at = [&](uint32_t v) {
    if (computed.empty()) computed = mesh::vertex_normals(m);
    glm::vec3 n = computed[v];
    return glm::length(n) > 0.0f ? n : glm::vec3(0, 0, 1);
  };
  if (!m.normals.present()) {
    m.normals.binding = mesh::Binding::PerVertex;
    m.normals.values.resize(m.num_vertices());
    for (uint32_t v = 0; v < m.num_vertices(); ++v) m.normals.values[v] = computed_at(v);
    return;
  }
  auto good = [](glm::vec3& n) {
    float len = glm::length(n);
    if (!(len > 0.0f) || !std::isfinite(len)) return false;
    n /= len;
    return true;
  };
  if (m.normals.binding == mesh::Binding::PerVertex) {
    for (uint32_t v = 0; v < m.num_vertices(); ++v)
      if (!good(m.normals.values[v])) m.normals.values[v] = computed_at(v);
    return;
  }
  std::vector<uint8_t> ok(m.normals.values.size());
  for (size_t i = 0; i < ok.size(); ++i) ok[i] = good(m.normals.values[i]);
  for (uint32_t c = 0; c < m.num_corners(); ++c)
    if (!ok[m.normals.indices[c]]) {
      m.normals.indices[c] = uint32_t(m.normals.values.size());
      m.normals.values.push_back(computed_at(m.face_vertices[c]));
    }
}

Material from_mesh_material(Context& ctx, const mesh::Material& mm, const std::string& mesh_path, int line) {
  Material m;
  m.name = mm.name;
  m.ka = mm.ka;
  m.kd = mm.kd;
  m.ks = mm.ks;
  m.shininess = mm.shininess;
  if (!mm.kd_map.empty()) {
    Value ref(resolve_relative(mesh_path, mm.kd_map));
    ref.set_line(line);
    m.kd_map = load_texture(ctx, ref, false, "kd_map");
  }
  return m;
}

void add_tessellated(Context& ctx, Object& o, int line) {
  ctx.tessellated_triangles += o.mesh.num_faces();
  if (ctx.tessellated_triangles > kMaxTessellatedTriangles)
    fail_line(line, fmt::format("the primitives of this scene tessellate into more than {} triangles; "
                                "lower their 'tessellation'", kMaxTessellatedTriangles));
}

constexpr const char* kLaterObjects[] = {"voxels", "points"};

// ---- primitives (objects and CSG leaves) ----

Sphere read_sphere(const Value& g) {
  ObjectReader p(g, "sphere");
  Sphere s;
  s.center = vec3(p, "center", s.center);
  s.radius = positive(p, "radius", s.radius);
  p.finish();
  return s;
}

Plane read_plane(const Value& g) {
  ObjectReader p(g, "plane");
  Plane s;
  s.point = vec3(p, "point", s.point);
  s.normal = unit_vec3(p, "normal", s.normal);
  p.finish();
  return s;
}

Box read_box(const Value& g) {
  ObjectReader p(g, "box");
  Box s;
  s.min = vec3(p, "min", s.min);
  s.max = vec3(p, "max", s.max);
  p.finish();
  if (!(s.min.x < s.max.x && s.min.y < s.max.y && s.min.z < s.max.z))
    fail_line(g.line(), "box 'min' must be below 'max' on every axis");
  return s;
}

Cylinder read_cylinder(const Value& g) {
  ObjectReader p(g, "cylinder");
  Cylinder s;
  s.base = vec3(p, "base", s.base);
  s.axis = unit_vec3(p, "axis", s.axis);
  s.radius = positive(p, "radius", s.radius);
  s.height = positive(p, "height", s.height);
  p.finish();
  return s;
}

Torus read_torus(const Value& g) {
  ObjectReader p(g, "torus");
  Torus s;
  s.center = vec3(p, "center", s.center);
  s.axis = unit_vec3(p, "axis", s.axis);
  s.major = positive(p, "major", s.major);
  s.minor = positive(p, "minor", s.minor);
  p.finish();
  if (!(s.minor < s.major)) fail_line(g.line(), "torus 'minor' must be smaller than 'major'");
  return s;
}

// ---- CSG ----
// An operand is {"<solid>": {...}} or {"csg": {...}}, with optional "transform" and "material"
// beside the geometry key, as for objects. Nodes are appended parent first (Csg::nodes).

int read_csg_operand(const Scene& scene, const Value& v, Csg& csg, int depth);

// The body {"op": ..., "a": operand, "b": operand} into node `index` (already appended).
void read_csg_body(const Scene& scene, const Value& body, Csg& csg, int index, int depth) {
  if (depth > kMaxCsgDepth)
    fail_line(body.line(), fmt::format("csg nesting deeper than {} operations", kMaxCsgDepth));
  ObjectReader r(body, "csg");
  if (!r.has("op")) fail_line(body.line(), "csg needs 'op' (union, intersection or difference)");
  if (!r.has("a") || !r.has("b")) fail_line(body.line(), "csg needs both operands 'a' and 'b'");
  const CsgOp op = choice(r, "op", CsgOp::Union,
                          {{"union", CsgOp::Union}, {"intersection", CsgOp::Intersection},
                           {"difference", CsgOp::Difference}});
  csg.nodes[size_t(index)].leaf = false;
  csg.nodes[size_t(index)].op = op;
  const int a = read_csg_operand(scene, r.required("a"), csg, depth);
  const int b = read_csg_operand(scene, r.required("b"), csg, depth);
  csg.nodes[size_t(index)].a = a;
  csg.nodes[size_t(index)].b = b;
  r.finish();
}

int read_csg_operand(const Scene& scene, const Value& v, Csg& csg, int depth) {
  ObjectReader r(v, "csg operand");
  static constexpr const char* kSolids[] = {"sphere", "plane", "box", "cylinder", "torus", "csg"};
  int kind = -1;
  for (int k = 0; k < 6; ++k)
    if (r.has(kSolids[k])) {
      if (kind >= 0)
        fail_line(v.line(), fmt::format("csg operand has two geometries ('{}' and '{}')", kSolids[kind], kSolids[k]));
      kind = k;
    }
  if (kind < 0)
    fail_line(v.line(), "csg operand has no solid (sphere, plane, box, cylinder, torus or csg; meshes cannot be "
                        "operands)");
  const int index = int(csg.nodes.size());
  CsgNode node;
  if (const Value* t = r.optional("transform")) node.parent_from_node = read_transform(*t);
  if (const Value* mv = r.optional("material")) {
    node.material = scene.find_material(mv->as_string());
    if (node.material < 0) fail_line(mv->line(), fmt::format("unknown material '{}'", mv->as_string()));
  }
  const Value& g = r.required(kSolids[kind]);
  switch (kind) {
    case 0: node.shape = read_sphere(g); break;
    case 1: node.shape = read_plane(g); break;
    case 2: node.shape = read_box(g); break;
    case 3: node.shape = read_cylinder(g); break;
    case 4: node.shape = read_torus(g); break;
    default: break;
  }
  if (kind < 5) {
    int leaves = 1;
    for (const CsgNode& n : csg.nodes) leaves += n.leaf;
    if (leaves > kMaxCsgLeaves) fail_line(v.line(), fmt::format("csg tree has more than {} solids", kMaxCsgLeaves));
  }
  csg.nodes.push_back(node);
  if (kind == 5) read_csg_body(scene, g, csg, index, depth + 1);
  r.finish();
  return index;
}

// Objects whose mesh the geometry module generates: Bezier patches (a .bpt file), sweeps
// (SPEC.md section 3's `sweep` object) and subdivision surfaces ({"mesh", "scheme",
// "levels"}). They render as meshes; `tessellation` is the per-patch level of patches.
enum GeneratedKind { kBezierPatches = 6, kSweep = 7, kSubdivision = 8 };
constexpr int kDefaultPatchLevel = 16;
constexpr int kMaxSubdivisionLevels = 8;

// The subdivision object's sharp edges: "creases": [[v0, v1, s] or [v0, v1] (infinite), ...],
// "corners": [[v, s] or [v], ...] (0-based vertices of the cage, sharpness >= 0, 10 or more
// is infinite) and "crease_angle": degrees (edges whose faces' normals differ by more are
// infinitely sharp). Whether they name edges of the cage is checked by subdivide().
void read_subdivision_creases(ObjectReader& p, geometry::SubdivideOptions& opt) {
  constexpr size_t kMaxTags = size_t(1) << 24;
  auto index = [](const Value& v) { return uint32_t(v.as_int(0, int64_t(UINT32_MAX) - 1)); };
  auto sharpness = [](const Value& v) {
    float s = finite_float(v, "sharpness");
    if (!(s >= 0.0f)) fail_line(v.line(), fmt::format("a sharpness must be >= 0, found {}", v.as_number()));
    return std::min(s, geometry::kInfiniteSharpness);
  };
  auto tags = [&](const char* key, size_t n_min, size_t n_max, auto&& add) {
    const Value* list = p.optional(key);
    if (!list) return;
    const auto& items = list->as_array();
    if (items.size() > kMaxTags)
      fail_line(list->line(), fmt::format("'{}' has more than {} entries", key, kMaxTags));
    for (const Value& it : items) {
      const auto& a = it.as_array();
      if (a.size() < n_min || a.size() > n_max)
        fail_line(it.line(), fmt::format("each '{}' entry is {}", key,
                                         n_min == 2 ? "[v0, v1] or [v0, v1, sharpness]" : "[v] or [v, sharpness]"));
      add(a);
    }
  };
  tags("creases", 2, 3, [&](const Value::Array& a) {
    opt.creases.push_back({index(a[0]), index(a[1]), a.size() == 3 ? sharpness(a[2]) : geometry::kInfiniteSharpness});
  });
  tags("corners", 1, 2, [&](const Value::Array& a) {
    opt.corners.push_back({index(a[0]), a.size() == 2 ? sharpness(a[1]) : geometry::kInfiniteSharpness});
  });
  opt.crease_angle_deg = number_in(p, "crease_angle", 0.0f, 0.0, 180.0);
}

mesh::IndexedMesh generate_mesh(Context& ctx, int kind, const Value& g, const Object& o, bool has_tess) {
  mesh::IndexedMesh m;
  try {
    if (kind == kBezierPatches) {
      std::string path = resolve(ctx, g, "bezier_patches");
      auto patches = geometry::read_bpt_file(path);
      const int level = has_tess ? o.tessellation : kDefaultPatchLevel;
      // Refuse before allocating: 2 level^2 triangles per patch.
      if (double(patches.size()) * 2.0 * double(level) * double(level) > double(kMaxTessellatedTriangles))
        fail_line(g.line(), fmt::format("{} patches at tessellation {} make more than {} triangles; lower "
                                        "'tessellation'",
                                        patches.size(), level, kMaxTessellatedTriangles));
      m = geometry::tessellate_patches(patches, {.level = level});
    } else if (kind == kSweep) {
      m = geometry::sweep_from_json(g);
    } else {
      ObjectReader p(g, "subdivision");
      std::string path = resolve(ctx, p.required("mesh"), "mesh");
      geometry::SubdivideOptions opt;
      opt.scheme = geometry::parse_subdivision_scheme(p.string("scheme", "catmull-clark"));
      opt.levels = int(p.integer("levels", 1, 0, kMaxSubdivisionLevels));
      opt.max_faces = kMaxTessellatedTriangles;
      read_subdivision_creases(p, opt);
      p.finish();
      mesh::IndexedMesh cage = mesh::read_mesh(path);
      m = geometry::subdivide(cage, opt);
    }
  } catch (Error& e) {
    e.with_line(g.line());
    throw;
  }
  prepare_render_mesh(m);
  return m;
}

Object read_object(Context& ctx, Scene& scene, const Value& v, size_t index) {
  ObjectReader r(v, fmt::format("object {}", index));
  Object o;
  o.line = v.line();
  for (const auto& [key, val] : v.as_object())
    for (const char* later : kLaterObjects)
      if (key == later)
        fail_line(val.line(), fmt::format("object type '{}' needs the geometry module, which a later issue "
                                          "adds; it cannot be rendered yet", key));
  static constexpr const char* kKinds[] = {"mesh",   "sphere",         "plane", "box",         "cylinder",
                                           "torus", "bezier_patches", "sweep", "subdivision", "csg"};
  constexpr int kCsgKind = 9;
  int kind = -1;
  for (int k = 0; k < 10; ++k)
    if (r.has(kKinds[k])) {
      if (kind >= 0)
        fail_line(v.line(), fmt::format("object {} has two geometries ('{}' and '{}')", index, kKinds[kind], kKinds[k]));
      kind = k;
    }
  if (kind < 0)
    fail_line(v.line(), fmt::format("object {} has no geometry (mesh, sphere, plane, box, cylinder, torus, "
                                    "bezier_patches, sweep, subdivision or csg)",
                                    index));
  o.kind = kind == kCsgKind ? ObjectKind::Csg : kind < kBezierPatches ? ObjectKind(kind) : ObjectKind::Mesh;

  if (const Value* t = r.optional("transform")) o.world_from_object = read_transform(*t);
  bool named_material = false;
  if (const Value* mv = r.optional("material")) {
    int idx = scene.find_material(mv->as_string());
    if (idx < 0) fail_line(mv->line(), fmt::format("unknown material '{}'", mv->as_string()));
    o.material = idx;
    named_material = true;
  }
  const Value* tess = r.optional("tessellation");
  if (tess && o.kind == ObjectKind::Csg)
    fail_line(tess->line(), "'tessellation' does not apply to csg objects (they are ray traced only)");
  if (tess && o.kind == ObjectKind::Mesh && kind != kBezierPatches)
    fail_line(tess->line(), "'tessellation' applies to primitives and Bezier patches, not to meshes");
  if (tess) {
    try {
      o.tessellation = int(tess->as_int(kMinTessellation, kMaxTessellation));
    } catch (Error& e) {
      fail_line(e.line(), "'tessellation': " + e.message());
    }
  }

  const Value& g = r.required(kKinds[kind]);
  if (kind == kCsgKind) {  // the root node carries the object's transform and material
    Csg csg;
    csg.nodes.emplace_back();
    read_csg_body(scene, g, csg, 0, 1);
    o.shape = std::move(csg);
    r.finish();
    return o;
  }
  if (kind >= kBezierPatches) {
    o.mesh = generate_mesh(ctx, kind, g, o, tess != nullptr);
    add_tessellated(ctx, o, v.line());
    r.finish();
    return o;
  }
  switch (o.kind) {
    case ObjectKind::Mesh: {
      std::string path = resolve(ctx, g, "mesh");
      o.source = path;
      std::shared_ptr<const mesh::IndexedMesh> cached;
      auto it = ctx.meshes.find(path);
      if (it != ctx.meshes.end()) {
        cached = it->second;
      } else {
        auto loaded = std::make_shared<mesh::IndexedMesh>(mesh::read_mesh(path));
        try {
          loaded->check();
        } catch (Error& e) {
          e.with_file(path);
          throw;
        }
        prepare_render_mesh(*loaded);
        cached = loaded;
        ctx.meshes.emplace(path, cached);
      }
      o.mesh = *cached;
      o.mesh.materials.clear();
      if (named_material || cached->materials.empty() || cached->face_materials.empty()) {
        o.mesh.face_materials.clear();
      } else {
        std::vector<int> map;
        for (const auto& mm : cached->materials) {
          map.push_back(int(scene.materials.size()));
          scene.materials.push_back(from_mesh_material(ctx, mm, path, g.line()));
        }
        for (int32_t& fm : o.mesh.face_materials) fm = fm < 0 ? o.material : map[size_t(fm)];
      }
      break;
    }
    case ObjectKind::Sphere: {
      Sphere s = read_sphere(g);
      o.shape = s;
      o.mesh = tessellate(s, o.tessellation);
      break;
    }
    case ObjectKind::Plane: {
      Plane s = read_plane(g);
      o.shape = s;
      glm::mat4 object_from_world;
      try {
        object_from_world = xform3d::inverse(o.world_from_object);
        o.mesh = tessellate(s, plane_extent_for_camera(s, object_from_world, scene.camera.eye, scene.camera.far),
                            o.tessellation);
      } catch (Error& e) {
        e.with_line(v.line());
        throw;
      }
      break;
    }
    case ObjectKind::Box: {
      Box s = read_box(g);
      o.shape = s;
      o.mesh = tessellate(s, o.tessellation);
      break;
    }
    case ObjectKind::Cylinder: {
      Cylinder s = read_cylinder(g);
      o.shape = s;
      o.mesh = tessellate(s, o.tessellation);
      break;
    }
    case ObjectKind::Torus: {
      Torus s = read_torus(g);
      o.shape = s;
      o.mesh = tessellate(s, o.tessellation);
      break;
    }
    case ObjectKind::Csg: break;  // read above
  }
  if (o.kind != ObjectKind::Mesh) add_tessellated(ctx, o, v.line());
  r.finish();
  return o;
}

Scene read_scene(Context& ctx, const Value& doc) {
  Scene scene;
  scene.path = ctx.path;
  ObjectReader r(doc, "scene");
  if (const Value* v = r.optional("image")) read_image(*v, scene.image);
  if (const Value* v = r.optional("output")) read_output(*v, scene.output);
  if (const Value* v = r.optional("camera")) read_camera(*v, scene.camera);
  if (const Value* v = r.optional("render")) read_render(*v, scene.render);
  if (const Value* v = r.optional("lights")) {
    const auto& a = v->as_array();
    for (size_t i = 0; i < a.size(); ++i) scene.lights.push_back(read_light(a[i], i));
  }
  if (const Value* v = r.optional("materials")) {
    for (const auto& [name, mv] : v->as_object()) {
      if (name == "default") {
        scene.materials[0] = read_material(ctx, name, mv);
        continue;
      }
      if (scene.find_material(name) >= 0) fail_line(mv.line(), fmt::format("material '{}' is defined twice", name));
      scene.materials.push_back(read_material(ctx, name, mv));
    }
  }
  if (const Value* v = r.optional("environment")) scene.environment = read_environment(ctx, *v);
  if (const Value* v = r.optional("objects")) {
    const auto& a = v->as_array();
    for (size_t i = 0; i < a.size(); ++i) scene.objects.push_back(read_object(ctx, scene, a[i], i));
  }
  r.finish();
  return scene;
}

void set_lines(Value& v, int line) {
  v.set_line(line);
  if (v.is_array())
    for (Value& x : v.array()) set_lines(x, line);
  else if (v.is_object())
    for (auto& [k, x] : v.members()) set_lines(x, line);
}

void apply_override_at(Value& doc, std::string_view kv, int line) {
  size_t eq = kv.find('=');
  if (eq == std::string_view::npos || eq == 0)
    fail("--set '{}': expected KEY=VALUE (e.g. render.shading=phong)", kv);
  std::string_view key = kv.substr(0, eq), text = kv.substr(eq + 1);
  Value value;
  try {
    value = json::parse(text);
  } catch (const Error&) {
    value = Value(std::string(text));
  }
  set_lines(value, line);
  if (!doc.is_object()) fail("--set '{}': the scene is not a JSON object", kv);
  Value* cur = &doc;
  size_t pos = 0;
  while (true) {
    size_t dot = key.find('.', pos);
    std::string_view part = key.substr(pos, dot == std::string_view::npos ? std::string_view::npos : dot - pos);
    bool last = dot == std::string_view::npos;
    if (part.empty()) fail("--set '{}': empty key component", kv);
    Value* next = nullptr;
    if (cur->is_object()) {
      for (auto& [k, x] : cur->members())
        if (k == part) next = &x;
      if (!next) {
        Value fresh = last ? Value() : Value::object();
        fresh.set_line(line);
        next = &cur->set(std::string(part), std::move(fresh));
      }
    } else if (cur->is_array()) {
      size_t idx = 0;
      bool digits = !part.empty() && part.size() < 10;
      for (char c : part) {
        if (c < '0' || c > '9') digits = false;
        else idx = idx * 10 + size_t(c - '0');
      }
      if (!digits) fail("--set '{}': '{}' is not an index of the array", kv, part);
      if (idx >= cur->array().size())
        fail("--set '{}': index {} is past the end of the array ({} elements)", kv, idx, cur->array().size());
      next = &cur->array()[idx];
    } else {
      fail("--set '{}': '{}' is inside a {}, not an object or array", kv, part, json::type_name(cur->type()));
    }
    if (last) {
      *next = std::move(value);
      return;
    }
    cur = next;
    pos = dot + 1;
  }
}

}  // namespace

namespace detail {
Scene load_with_builtin_textures(Value doc, std::span<const std::string> overrides,
                                 std::map<std::string, std::shared_ptr<const Texture>> builtin);
}

namespace {

Scene load_with_context(Context& ctx, Value doc, std::span<const std::string> overrides) {
  try {
    for (size_t i = 0; i < overrides.size(); ++i) apply_override_at(doc, overrides[i], -int(i) - 1);
    return read_scene(ctx, doc);
  } catch (Error& e) {
    if (e.line() < 0) {
      size_t k = size_t(-e.line() - 1);
      std::string msg = k < overrides.size() ? fmt::format("--set '{}': {}", overrides[k], e.message()) : e.message();
      throw Error(msg, e.file().empty() ? ctx.path : e.file(), 0);
    }
    e.with_file(ctx.path);
    throw;
  }
}

Value parse_scene_text(std::string_view text, const std::string& path) {
  try {
    return json::parse(text);
  } catch (Error& e) {
    e.with_file(path);
    throw;
  }
}

}  // namespace

void apply_override(Value& doc, std::string_view key_equals_value) { apply_override_at(doc, key_equals_value, 0); }

Scene load_scene_json(const Value& doc, const LoadOptions& opt) {
  Context ctx;
  ctx.path = opt.path;
  ctx.allow_files = opt.allow_files;
  return load_with_context(ctx, doc, {});
}

Scene load_scene_text(std::string_view text, const LoadOptions& opt, std::span<const std::string> overrides) {
  Context ctx;
  ctx.path = opt.path;
  ctx.allow_files = opt.allow_files;
  return load_with_context(ctx, parse_scene_text(text, opt.path), overrides);
}

Scene load_scene(const std::string& path, std::span<const std::string> overrides) {
  std::string text = read_file(path, size_t(256) << 20);
  return load_scene_text(text, {.path = path}, overrides);
}

Scene detail::load_with_builtin_textures(Value doc, std::span<const std::string> overrides,
                                         std::map<std::string, std::shared_ptr<const Texture>> builtin) {
  Context ctx;
  ctx.builtin_textures = std::move(builtin);
  return load_with_context(ctx, std::move(doc), overrides);
}

bool is_scene_file(const std::string& path) { return file_extension(path) == "json"; }

// ---- direct mesh scenes --------------------------------------------------------------

Scene scene_from_mesh(const std::string& path, std::span<const std::string> overrides) {
  auto m = std::make_shared<mesh::IndexedMesh>(mesh::read_mesh(path));
  try {
    m->check();
    if (m->num_faces() == 0) fail("the mesh has no faces to render");
  } catch (Error& e) {
    e.with_file(path);
    throw;
  }
  Bbox3f box;
  for (uint32_t c = 0; c < m->num_corners(); ++c) box.expand(m->positions[m->face_vertices[c]]);
  prepare_render_mesh(*m);

  Value doc = json::parse(R"({
    "render": {"shading": "phong"},
    "materials": {"default": {"ks": [0.3, 0.3, 0.3], "shininess": 40}},
    "lights": [
      {"type": "ambient", "color": [0.15, 0.15, 0.15]},
      {"type": "directional", "direction": [-0.45, -0.75, -0.5], "color": [0.85, 0.85, 0.8]},
      {"type": "directional", "direction": [0.8, -0.1, -0.4], "color": [0.3, 0.32, 0.38]}
    ]
  })");
  Value obj = Value::object();
  obj.set("mesh", Value(path));
  Value objects{Value::Array{}};
  objects.push_back(std::move(obj));
  doc.set("objects", std::move(objects));
  // Aspect after the user's overrides (e.g. --width/--height), then the framing camera
  // unless the user set those keys.
  Value probe = doc;
  for (const std::string& o : overrides) apply_override_at(probe, o, 0);
  double w = 800, h = 600;
  if (const Value* img = probe.find("image"); img && img->is_object()) {
    if (const Value* wv = img->find("width"); wv && wv->is_number() && wv->as_number() >= 1) w = wv->as_number();
    if (const Value* hv = img->find("height"); hv && hv->is_number() && hv->as_number() >= 1) h = hv->as_number();
  }
  glm::vec3 center = box.center();
  float radius = 0.5f * glm::length(box.diagonal());
  if (!(radius > 0.0f) || !std::isfinite(radius)) radius = 1.0f;
  const float half_fov_y = 22.5f * 0.017453292519943295f;
  float half_fov = std::min(half_fov_y, std::atan(std::tan(half_fov_y) * float(w / h)));
  float dist = 1.08f * radius / std::sin(half_fov);
  glm::vec3 eye = center + dist * glm::normalize(glm::vec3(1.0f, 0.7f, 1.6f));
  Value camera = Value::object();
  auto vec = [](glm::vec3 p) { return Value(Value::Array{double(p.x), double(p.y), double(p.z)}); };
  camera.set("eye", vec(eye));
  camera.set("target", vec(center));
  camera.set("near", double(std::max(0.5f * (dist - radius), 1e-4f * dist)));
  camera.set("far", double(2.0f * (dist + radius)));
  doc.set("camera", std::move(camera));

  Context ctx;
  ctx.meshes.emplace(resolve_relative("", path), m);
  return load_with_context(ctx, std::move(doc), overrides);
}

}  // namespace cgpipe::scene
