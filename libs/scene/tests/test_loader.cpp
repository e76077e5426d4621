// Scene loader: every SPEC section 3 key parsed (a scene using all of them), every default,
// strict errors with the right line, --set overrides, transform order against hand-composed
// matrices, the texture cache, direct mesh scenes framing their bounding box.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/json.hpp"
#include "cgpipe/core/transform3d.hpp"
#include "cgpipe/geometry/bezier_patch.hpp"
#include "cgpipe/geometry/curve_file.hpp"
#include "cgpipe/geometry/subdivision.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/topology.hpp"
#include "cgpipe/scene/scene_loader.hpp"

using namespace cgpipe;
using namespace cgpipe::scene;

namespace {

const std::string kDir = std::string(CGPIPE_DATA_DIR) + "/scene/";

Scene from_text(const std::string& text, std::vector<std::string> overrides = {}) {
  return load_scene_text(text, {.path = kDir + "inline.json"}, overrides);
}

// The error of loading `text`: checks it is thrown, returns it.
Error error_of(const std::string& text, std::vector<std::string> overrides = {}) {
  try {
    from_text(text, overrides);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error for: " << text;
  return Error("none");
}

void expect_vec(glm::vec3 a, glm::vec3 b, float tol = 1e-6f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

void expect_mat(const glm::mat4& a, const glm::mat4& b, float tol = 1e-5f) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(a[c][r], b[c][r], tol) << "column " << c << " row " << r;
}

}  // namespace

TEST(SceneLoader, DefaultsOfAnEmptyScene) {
  Scene s = from_text("{}");
  EXPECT_EQ(s.image.width, 800);
  EXPECT_EQ(s.image.height, 600);
  expect_vec(s.image.background, {0.05f, 0.05f, 0.08f});
  EXPECT_EQ(s.output.encoding, Encoding::Linear);
  expect_vec(s.camera.eye, {0, 1, 4});
  expect_vec(s.camera.target, {0, 0, 0});
  expect_vec(s.camera.up, {0, 1, 0});
  EXPECT_EQ(s.camera.projection, Projection::Perspective);
  EXPECT_EQ(s.camera.fov_y, 45.0f);
  EXPECT_EQ(s.camera.ortho_height, 2.0f);
  EXPECT_FLOAT_EQ(s.camera.near, 0.1f);
  EXPECT_EQ(s.camera.far, 100.0f);
  EXPECT_EQ(s.render.renderer, Renderer::Raster);
  EXPECT_EQ(s.render.shading, Shading::Gouraud);
  EXPECT_EQ(s.render.reflection, Reflection::BlinnPhong);
  EXPECT_EQ(s.render.visibility, Visibility::ZBuffer);
  EXPECT_TRUE(s.render.cull_backfaces);
  EXPECT_EQ(s.render.shadows, Shadows::None);
  EXPECT_EQ(s.render.aa.method, AaMethod::None);
  EXPECT_EQ(s.render.aa.samples, 4);
  EXPECT_EQ(s.render.aa.filter, AaFilter::Box);
  EXPECT_EQ(s.render.rasterizer, RasterizerKind::Edge);
  EXPECT_EQ(s.render.max_depth, 5);
  EXPECT_FLOAT_EQ(s.render.min_weight, 0.001f);
  EXPECT_EQ(s.render.spp, 64);
  EXPECT_TRUE(s.lights.empty());
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_EQ(m.name, "default");
  expect_vec(m.ka, glm::vec3(0.2f));
  expect_vec(m.kd, glm::vec3(0.8f));
  expect_vec(m.ks, glm::vec3(0.0f));
  expect_vec(m.emission, glm::vec3(0.0f));
  EXPECT_EQ(m.shininess, 0.0f);
  EXPECT_FALSE(m.kd_map);
  EXPECT_EQ(m.sampler.wrap, Wrap::Repeat);
  EXPECT_EQ(m.sampler.filter, Filter::Trilinear);
  EXPECT_FALSE(m.bump_map);
  EXPECT_EQ(m.bump_scale, 1.0f);
  EXPECT_FALSE(m.displacement_map);
  EXPECT_FLOAT_EQ(m.displacement_scale, 0.05f);
  EXPECT_EQ(m.reflect, 0.0f);
  EXPECT_EQ(m.transmit, 0.0f);
  EXPECT_FLOAT_EQ(m.ior, 1.5f);
  EXPECT_FALSE(m.environment);
  EXPECT_FALSE(m.fresnel);
  EXPECT_FALSE(s.environment);
  EXPECT_TRUE(s.objects.empty());
}

TEST(SceneLoader, LightAndPrimitiveDefaults) {
  Scene s = from_text(R"({"lights": [{"type": "ambient"}, {"type": "point", "position": [1, 2, 3]},
      {"type": "directional", "direction": [0, 0, -2]}, {"type": "spot", "position": [0, 0, 0],
      "direction": [0, -1, 0]}],
    "objects": [{"sphere": {}}, {"plane": {}}, {"box": {}}, {"cylinder": {}}, {"torus": {}}]})");
  ASSERT_EQ(s.lights.size(), 4u);
  expect_vec(s.lights[0].ambient, glm::vec3(1));  // a light without color is white
  expect_vec(s.lights[0].diffuse, glm::vec3(0));
  for (int i = 1; i < 4; ++i) {
    expect_vec(s.lights[i].diffuse, glm::vec3(1));
    expect_vec(s.lights[i].specular, glm::vec3(1));
    expect_vec(s.lights[i].attenuation, {1, 0, 0});
    expect_vec(s.lights[i].ambient, glm::vec3(0));
  }
  expect_vec(s.lights[2].direction, {0, 0, -1});
  EXPECT_EQ(s.lights[3].cutoff, 180.0f);
  EXPECT_FALSE(s.lights[3].has_cone());
  EXPECT_EQ(s.lights[3].exponent, 0.0f);
  ASSERT_EQ(s.objects.size(), 5u);
  for (const Object& o : s.objects) {
    EXPECT_EQ(o.material, 0);
    EXPECT_EQ(o.tessellation, kDefaultTessellation);
    expect_mat(o.world_from_object, glm::mat4(1.0f));
    EXPECT_TRUE(o.mesh.is_triangle_mesh());
    EXPECT_TRUE(o.mesh.normals.present());
    EXPECT_TRUE(o.mesh.uvs.present());
  }
  const auto& sp = std::get<Sphere>(s.objects[0].shape);
  expect_vec(sp.center, glm::vec3(0));
  EXPECT_EQ(sp.radius, 1.0f);
  const auto& pl = std::get<Plane>(s.objects[1].shape);
  expect_vec(pl.point, {0, -1, 0});
  expect_vec(pl.normal, {0, 1, 0});
  const auto& bx = std::get<Box>(s.objects[2].shape);
  expect_vec(bx.min, glm::vec3(-1));
  expect_vec(bx.max, glm::vec3(1));
  const auto& cy = std::get<Cylinder>(s.objects[3].shape);
  expect_vec(cy.base, glm::vec3(0));
  expect_vec(cy.axis, {0, 1, 0});
  EXPECT_EQ(cy.radius, 0.5f);
  EXPECT_EQ(cy.height, 1.0f);
  const auto& to = std::get<Torus>(s.objects[4].shape);
  expect_vec(to.axis, {0, 1, 0});
  EXPECT_EQ(to.major, 1.0f);
  EXPECT_FLOAT_EQ(to.minor, 0.3f);
}

TEST(SceneLoader, EveryKeyParsed) {
  Scene s = load_scene(kDir + "every_key.json");
  EXPECT_EQ(s.image.width, 320);
  EXPECT_EQ(s.image.height, 200);
  expect_vec(s.image.background, {0.1f, 0.2f, 0.3f});
  EXPECT_EQ(s.output.encoding, Encoding::Srgb);
  expect_vec(s.camera.eye, {1, 2, 5});
  expect_vec(s.camera.target, {0, 1, 0});
  EXPECT_EQ(s.camera.projection, Projection::Orthographic);
  EXPECT_EQ(s.camera.fov_y, 30.0f);
  EXPECT_EQ(s.camera.ortho_height, 6.0f);
  EXPECT_EQ(s.camera.near, -2.0f);
  EXPECT_EQ(s.camera.far, 50.0f);
  EXPECT_EQ(s.render.renderer, Renderer::Raytrace);
  EXPECT_EQ(s.render.shading, Shading::Phong);
  EXPECT_EQ(s.render.reflection, Reflection::Phong);
  EXPECT_EQ(s.render.visibility, Visibility::Bsp);
  EXPECT_FALSE(s.render.cull_backfaces);
  EXPECT_EQ(s.render.shadows, Shadows::Map);
  EXPECT_EQ(s.render.aa.method, AaMethod::Msaa);
  EXPECT_EQ(s.render.aa.samples, 8);
  EXPECT_EQ(s.render.aa.filter, AaFilter::Gaussian);
  EXPECT_EQ(s.render.rasterizer, RasterizerKind::Scanline);
  EXPECT_EQ(s.render.max_depth, 7);
  EXPECT_FLOAT_EQ(s.render.min_weight, 0.01f);
  EXPECT_EQ(s.render.spp, 16);

  ASSERT_EQ(s.lights.size(), 4u);
  EXPECT_EQ(s.lights[0].type, LightType::Ambient);
  expect_vec(s.lights[0].ambient, {0.1f, 0.2f, 0.3f});
  EXPECT_EQ(s.lights[1].type, LightType::Point);
  expect_vec(s.lights[1].position, {2, 4, 2});
  expect_vec(s.lights[1].diffuse, {1, 0.5f, 0.25f});
  expect_vec(s.lights[1].specular, {1, 0.5f, 0.25f});
  expect_vec(s.lights[1].attenuation, {1, 0.5f, 0.25f});
  EXPECT_FLOAT_EQ(light_attenuation(s.lights[1], 2.0f), 1.0f / (1 + 0.5f * 2 + 0.25f * 4));
  EXPECT_EQ(s.lights[2].type, LightType::Directional);
  expect_vec(s.lights[2].direction, {0, -1, 0});  // normalized
  expect_vec(s.lights[2].diffuse, glm::vec3(0.5f));
  expect_vec(s.lights[2].specular, glm::vec3(0.25f));
  EXPECT_EQ(light_attenuation(s.lights[2], 10.0f), 1.0f);
  const Light& spot = s.lights[3];
  EXPECT_EQ(spot.type, LightType::Spot);
  EXPECT_EQ(spot.cutoff, 30.0f);
  EXPECT_EQ(spot.exponent, 8.0f);
  expect_vec(spot.diffuse, glm::vec3(1));
  expect_vec(spot.specular, {0, 1, 0});  // "specular" overrides "color" for Ls
  // spot factor: inside the cone (-l at 20 degrees from the axis) and outside (40).
  auto l_at = [](float deg) {
    float r = glm::radians(deg);
    return -glm::vec3(std::sin(r), -std::cos(r), 0.0f);  // l points from surface to light
  };
  EXPECT_NEAR(spot_factor(spot, l_at(20)), std::pow(std::cos(glm::radians(20.0f)), 8.0f), 1e-5);
  EXPECT_EQ(spot_factor(spot, l_at(40)), 0.0f);

  ASSERT_EQ(s.materials.size(), 5u);  // default, clay, plain, + quad.obj's two MTL materials
  int clay = s.find_material("clay");
  ASSERT_EQ(clay, 1);
  const Material& m = s.materials[1];
  expect_vec(m.ka, {0.2f, 0.1f, 0.1f});
  expect_vec(m.kd, {0.8f, 0.4f, 0.3f});
  expect_vec(m.ks, glm::vec3(0.5f));
  expect_vec(m.emission, {0.01f, 0.02f, 0.03f});
  EXPECT_EQ(m.shininess, 32.0f);
  ASSERT_TRUE(m.kd_map);
  EXPECT_EQ(m.kd_map->width(), 5);
  EXPECT_EQ(m.kd_map->height(), 3);
  EXPECT_EQ(m.kd_map_encoding, Encoding::Srgb);
  // sRGB decoded at load: texel (1, 2) of the file's top row is (50, 20, 17) -> bottom-up row 2.
  EXPECT_NEAR(m.kd_map->texel(0, 1, 2).x, srgb_decode(50 / 255.0f), 1e-6);
  EXPECT_EQ(m.sampler.wrap, Wrap::Mirror);
  EXPECT_EQ(m.sampler.filter, Filter::Nearest);
  ASSERT_TRUE(m.bump_map);
  EXPECT_EQ(m.bump_map, m.displacement_map);  // one file, loaded once (texture cache)
  EXPECT_EQ(m.bump_scale, 2.0f);
  EXPECT_FLOAT_EQ(m.displacement_scale, 0.1f);
  EXPECT_EQ(m.reflect, 0.25f);
  EXPECT_EQ(m.transmit, 0.5f);
  EXPECT_FLOAT_EQ(m.ior, 1.33f);
  EXPECT_TRUE(m.environment);
  EXPECT_TRUE(m.fresnel);
  EXPECT_EQ(s.find_material("plain"), 2);
  EXPECT_EQ(s.find_material("textured"), 3);
  EXPECT_EQ(s.find_material("plain") , 2);
  const Material& mtl = s.materials[3];
  expect_vec(mtl.kd, glm::vec3(0.9f));
  EXPECT_EQ(mtl.shininess, 10.0f);
  ASSERT_TRUE(mtl.kd_map);
  EXPECT_NEAR(mtl.kd_map->texel(0, 1, 2).x, 50 / 255.0f, 1e-6);  // MTL textures: linear
  expect_vec(s.materials[4].kd, {0.2f, 0.4f, 0.6f});

  ASSERT_TRUE(s.environment);
  EXPECT_EQ(s.environment->cube.faces[0].width(), 4);
  // Direction +x hits the center of px: the face color (255, 0, 0) / 2.
  expect_vec(sample(s.environment->cube, {1, 0, 0}), {127 / 255.0f, 0, 0}, 1e-6f);

  ASSERT_EQ(s.objects.size(), 8u);
  const Object& quad = s.objects[0];
  EXPECT_EQ(quad.kind, ObjectKind::Mesh);
  EXPECT_EQ(quad.material, 1);
  EXPECT_TRUE(quad.mesh.face_materials.empty());  // the object's material overrides the MTL
  EXPECT_EQ(quad.mesh.num_faces(), 3u);           // quad fan-triangulated + triangle
  EXPECT_TRUE(quad.mesh.uvs.present());
  expect_mat(quad.world_from_object, glm::translate(glm::mat4(1), {1, 2, 3}) *
                                         glm::rotate(glm::mat4(1), glm::radians(90.0f), {0, 1, 0}) *
                                         glm::scale(glm::mat4(1), glm::vec3(2)));
  EXPECT_EQ(s.objects[1].tessellation, 16);
  EXPECT_EQ(s.objects[1].line, 30);
  EXPECT_EQ(s.objects[2].material, 2);
  expect_vec(std::get<Plane>(s.objects[2].shape).normal, {0, 1, 0});
  expect_vec(std::get<Cylinder>(s.objects[4].shape).axis, {0, 0, 1});
  glm::mat4 torus_m = s.objects[5].world_from_object;
  expect_vec(glm::vec3(torus_m[3]), {5, 6, 7});
  const Object& quad2 = s.objects[6];
  EXPECT_EQ(quad2.material, 0);
  ASSERT_EQ(quad2.mesh.face_materials.size(), 3u);  // MTL materials per face
  EXPECT_EQ(quad2.mesh.face_materials[0], 3);
  EXPECT_EQ(quad2.mesh.face_materials[1], 3);
  EXPECT_EQ(quad2.mesh.face_materials[2], 4);
  expect_mat(s.objects[7].world_from_object, glm::scale(glm::mat4(1), glm::vec3(3)));
  // OFF without normals: SPEC vertex normals (normalized sum of incident unit face normals).
  const mesh::IndexedMesh& tet = s.objects[7].mesh;
  ASSERT_EQ(tet.normals.binding, mesh::Binding::PerVertex);
  glm::vec3 expected = glm::normalize(glm::vec3(0, 0, -1) + glm::vec3(0, -1, 0) + glm::vec3(-1, 0, 0));
  expect_vec(tet.normals.values[0], expected, 1e-6f);
}

TEST(SceneLoader, TransformOrderIsLastListedFirst) {
  // T R S: a point is scaled, then rotated, then translated.
  Scene s = from_text(R"({"objects": [{"sphere": {}, "transform": [
      {"translate": [1, 2, 3]}, {"rotate": {"axis": [0, 0, 1], "angle": 90}}, {"scale": [2, 3, 4]}]},
    {"sphere": {}, "transform": [{"scale": [2, 3, 4]}, {"rotate": {"axis": [0, 0, 1], "angle": 90}},
      {"translate": [1, 2, 3]}]},
    {"sphere": {}, "transform": [{"rotate": {"axis": [1, 1, 0], "angle": 30}}, {"scale": 0.5},
      {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 7, 8, 9, 1]}]}]})");
  glm::vec3 p(1, 1, 1);
  // By hand: S p = (2, 3, 4); R_z(90) (x, y) -> (-y, x): (-3, 2, 4); + T = (-2, 4, 7).
  expect_vec(xform3d::apply_point(s.objects[0].world_from_object, p), {-2, 4, 7}, 1e-5f);
  // Reverse order: T p = (2, 3, 4); R: (-3, 2, 4); S: (-6, 6, 16).
  expect_vec(xform3d::apply_point(s.objects[1].world_from_object, p), {-6, 6, 16}, 1e-5f);
  glm::mat4 hand = glm::rotate(glm::mat4(1), glm::radians(30.0f), glm::normalize(glm::vec3(1, 1, 0))) *
                   glm::scale(glm::mat4(1), glm::vec3(0.5f)) * glm::translate(glm::mat4(1), {7, 8, 9});
  expect_mat(s.objects[2].world_from_object, hand);
}

TEST(SceneLoader, UnknownKeysAndWrongTypesNameKeyAndLine) {
  struct Case {
    const char* text;
    int line;
    const char* needle;
  };
  const Case cases[] = {
      {"{\n\"imag\": {}\n}", 2, "'imag'"},
      {"{\"render\": {\n\"shading\": \"phong\",\n \"shadng\": 1}}", 3, "'shadng'"},
      {"{\"render\": {\"aa\": {\n\"sample\": 4}}}", 2, "'sample'"},
      {"{\"camera\": {\"fov_y\": \"wide\"}}", 1, "number"},
      {"{\"render\": {\"shading\":\n\"toon\"}}", 2, "'toon'"},
      {"{\"lights\": [{\"type\": \"point\", \"position\": [0,0,0],\n\"cutoff\": 30}]}", 2, "'cutoff'"},
      {"{\"lights\": [\n{\"color\": [1,1,1]}]}", 2, "'type'"},
      {"{\"lights\": [{\"type\": \"spot\", \"position\": [0,0,0], \"direction\": [0,-1,0],\n\"cutoff\": 120}]}", 2, "cutoff"},
      {"{\"lights\": [{\"type\": \"point\", \"position\": [0,0,0],\n\"attenuation\": [0,0,0]}]}", 2, "attenuation"},
      {"{\"lights\": [{\"type\": \"directional\",\n\"direction\": [0,0,0]}]}", 2, "zero"},
      {"{\"materials\": {\"a\": {\n\"kd\": [1, 2]}}}", 2, "3 numbers"},
      {"{\"materials\": {\"a\": {\"wrap\":\n\"border\"}}}", 2, "'border'"},
      {"{\"materials\": {\"a\": {\n\"shine\": 3}}}", 2, "'shine'"},
      {"{\"materials\": {\"a\": {\"reflect\":\n1.5}}}", 2, "reflect"},
      {"{\"objects\": [\n{\"sphere\": {\"radius\": -1}}]}", 2, "radius"},
      {"{\"objects\": [{\"sphere\": {},\n\"colour\": 1}]}", 2, "'colour'"},
      {"{\"objects\": [{\"sphere\": {},\n\"material\": \"nope\"}]}", 2, "'nope'"},
      {"{\"objects\": [\n{\"material\": \"default\"}]}", 2, "no geometry"},
      {"{\"objects\": [\n{\"sphere\": {}, \"box\": {}}]}", 2, "two geometries"},
      {"{\"objects\": [{\"box\":\n{\"min\": [1,1,1], \"max\": [0,2,2]}}]}", 2, "min"},
      {"{\"objects\": [{\"torus\":\n{\"major\": 0.2, \"minor\": 0.3}}]}", 2, "minor"},
      {"{\"objects\": [{\"sphere\": {},\n\"tessellation\": 100000}]}", 2, "tessellation"},
      {"{\"objects\": [{\"mesh\": \"quad.obj\",\n\"tessellation\": 8}]}", 2, "tessellation"},
      {"{\"objects\": [{\"sphere\": {}, \"transform\": [\n{\"translate\": [1,2]}]}]}", 2, "translate"},
      {"{\"objects\": [{\"sphere\": {}, \"transform\": [\n{\"translate\": [1,2,3], \"scale\": 2}]}]}", 2, "exactly one"},
      {"{\"objects\": [{\"sphere\": {}, \"transform\": [\n{\"matrix\": [1,2,3]}]}]}", 2, "16"},
      {"{\"objects\": [{\"sphere\": {}, \"transform\": [\n{\"rotate\": {\"axis\": [0,0,0], \"angle\": 3}}]}]}", 2, "axis"},
      {"{\"objects\": [{\"sphere\": {}, \"transform\": [\n{\"scale\": 1e300}]}]}", 2, "finite"},
      {"{\"objects\": [{\"plane\": {}, \"transform\": [\n{\"scale\": 0}]}]}", 1, "invertible"},
      {"{\"image\": {\n\"width\": 100000}}", 2, "width"},
      {"{\"image\": {\"width\": 65536,\n\"height\": 65536}}", 1, ""},
      {"{\"camera\": {\n\"eye\": [0, 0, 0], \"target\": [0, 0, 0]}}", 1, "coincide"},
      {"{\"camera\": {\"fov_y\": 180}}", 1, "fov_y"},
      {"{\"camera\": {\"near\": 5, \"far\": 1}}", 1, "far"},
      {"{\"render\": {\n\"max_depth\": -1}}", 2, "max_depth"},
      {"{\"render\": {\n\"min_weight\": 2}}", 2, "min_weight"},
      {"{\"render\": {\n\"spp\": 0}}", 2, "spp"},
      {"{\"environment\": {\"cube\":\n[\"cube/px.png\"]}}", 2, "6 faces"},
      {"{\"materials\": {\"a\": {}, \n\"a\": {}}}", 2, "duplicate"},
      {"[1, 2]", 1, "object"},
      {"{\"objects\": [\n{\"sphere\": {}}, \n{\"csg\": {\"op\": \"difference\"}}]}", 3, "both operands"},
      {"{\"objects\": [\n{\"sphere\": {}}, \n{\"voxels\": {}}]}", 3, "geometry module"},
  };
  for (const Case& c : cases) {
    Error e = error_of(c.text);
    EXPECT_EQ(e.line(), c.line) << c.text << "\n -> " << e.formatted();
    EXPECT_NE(e.message().find(c.needle), std::string::npos) << c.text << "\n -> " << e.formatted();
    EXPECT_EQ(e.file(), kDir + "inline.json") << c.text;
  }
}

TEST(SceneLoader, LaterIssueObjectsNameTheirType) {
  for (const char* type : {"voxels", "points"}) {
    std::string text = std::string("{\"objects\": [\n\n{\"") + type + "\": {}}]}";
    Error e = error_of(text);
    EXPECT_EQ(e.line(), 3) << type;
    EXPECT_NE(e.message().find(std::string("'") + type + "'"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("geometry module"), std::string::npos) << e.message();
  }
}

// bezier_patches, sweep and subdivision objects carry exactly the meshes the geometry module
// makes of the same input (the loader only triangulates them and adds normals).
TEST(SceneLoader, GeometryObjectsAreTheGeometryModulesMeshes) {
  const std::string teapot = std::string(CGPIPE_DATA_DIR) + "/teapot.bpt";
  const std::string sweep_json =
      R"({"section": [[0.1, 0], [0, 0.1], [-0.1, 0]], "spine": {"bspline": [[0,0,0],[1,1,0],[2,0,0],[3,1,0]]}})";
  Scene s = from_text(R"({"objects": [{"bezier_patches": ")" + teapot + R"(", "tessellation": 5},
      {"sweep": )" + sweep_json + R"(},
      {"subdivision": {"mesh": "tetra.off", "scheme": "loop", "levels": 2}}]})");
  ASSERT_EQ(s.objects.size(), 3u);
  for (const Object& o : s.objects) {
    EXPECT_EQ(o.kind, ObjectKind::Mesh);
    EXPECT_TRUE(o.mesh.is_triangle_mesh());
    EXPECT_TRUE(o.mesh.normals.present());
  }
  auto patches = geometry::read_bpt_file(teapot);
  mesh::IndexedMesh tp = geometry::tessellate_patches(patches, {.level = 5});
  EXPECT_EQ(s.objects[0].mesh.num_vertices(), tp.num_vertices());
  EXPECT_EQ(s.objects[0].mesh.num_faces(), mesh::triangulate(tp).num_faces());
  mesh::IndexedMesh sw = geometry::sweep_from_json(json::parse(sweep_json));
  EXPECT_EQ(s.objects[1].mesh.positions, sw.positions);
  mesh::IndexedMesh tetra = mesh::read_mesh(kDir + "tetra.off");
  mesh::IndexedMesh sub = geometry::subdivide(tetra, {.scheme = geometry::SubdivisionScheme::Loop, .levels = 2});
  EXPECT_EQ(s.objects[2].mesh.num_faces(), 4u * 16u);
  EXPECT_EQ(s.objects[2].mesh.positions, sub.positions);
  // Errors keep their lines; absurd patch tessellations are refused before allocating.
  EXPECT_EQ(error_of("{\"objects\": [\n{\"subdivision\": {\"mesh\": \"tetra.off\", \"levels\": 99}}]}").line(), 2);
  Error big = error_of(R"({"objects": [{"bezier_patches": ")" + teapot + R"(", "tessellation": 2048}]})");
  EXPECT_NE(big.message().find("tessellation"), std::string::npos) << big.formatted();
}

TEST(SceneLoader, MissingAndBrokenFilesAreCleanErrors) {
  Error a = error_of("{\"objects\": [{\"mesh\": \"nope.obj\"}]}");
  EXPECT_NE(a.file().find("nope.obj"), std::string::npos) << a.formatted();
  Error b = error_of("{\"materials\": {\"x\": {\"kd_map\": \"broken.png\"}}}");
  EXPECT_NE(b.file().find("broken.png"), std::string::npos) << b.formatted();
  Error c = error_of(R"({"environment": {"cube": ["cube/px.png", "cube/nx.png", "cube/py.png",
      "cube/ny.png", "cube/pz.png", "cube/bad_nonsquare.png"]}})");
  EXPECT_NE(c.message().find("nz"), std::string::npos) << c.formatted();
  // A scene from bytes may not reference files.
  try {
    load_scene_text("{\"objects\": [{\"mesh\": \"quad.obj\"}]}", {.path = kDir + "x.json", .allow_files = false});
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(e.message().find("may not reference files"), std::string::npos);
  }
  EXPECT_THROW(load_scene(kDir + "does_not_exist.json"), Error);
}

TEST(SceneLoader, SetOverrides) {
  std::vector<std::string> ov = {"render.shading=phong", "image.width=64", "camera.eye=[1,2,3]",
                                 "lights.0.color=[0.5,0.5,0.5]", "materials.a.kd=[0,1,0]",
                                 "render.aa.method=msaa", "output.encoding=srgb",
                                 "objects.0.sphere.radius=2", "render.cull_backfaces=false"};
  Scene s = from_text(R"({"lights": [{"type": "ambient", "color": [1, 1, 1]}],
                          "materials": {"a": {"kd": [1, 0, 0]}},
                          "objects": [{"sphere": {"radius": 1}}]})", ov);
  EXPECT_EQ(s.render.shading, Shading::Phong);
  EXPECT_EQ(s.image.width, 64);
  expect_vec(s.camera.eye, {1, 2, 3});
  expect_vec(s.lights[0].ambient, glm::vec3(0.5f));
  expect_vec(s.materials[1].kd, {0, 1, 0});
  EXPECT_EQ(s.render.aa.method, AaMethod::Msaa);  // VALUE not JSON -> a string
  EXPECT_EQ(s.output.encoding, Encoding::Srgb);
  EXPECT_EQ(std::get<Sphere>(s.objects[0].shape).radius, 2.0f);
  EXPECT_FALSE(s.render.cull_backfaces);
  // Later overrides win.
  Scene t = from_text("{}", {"render.shading=flat", "render.shading=phong"});
  EXPECT_EQ(t.render.shading, Shading::Phong);
  // A string that looks like JSON stays JSON; quoted strings work too.
  Scene u = from_text("{}", {"render.shading=\"flat\""});
  EXPECT_EQ(u.render.shading, Shading::Flat);

  struct Bad {
    std::vector<std::string> ov;
    const char* needle;
  };
  const Bad bad[] = {
      {{"render.shadng=phong"}, "'shadng'"},
      {{"rendr.shading=phong"}, "'rendr'"},
      {{"render.shading=toon"}, "'toon'"},
      {{"render.shading=phong", "image.width=-5"}, "image.width=-5"},
      {{"lights.3.color=[1,1,1]"}, "past the end"},
      {{"lights.x.color=[1,1,1]"}, "index"},
      {{"render.shading.x=1"}, "not an object"},
      {{"noequals"}, "KEY=VALUE"},
      {{"=3"}, "KEY=VALUE"},
      {{"render..shading=phong"}, "empty key"},
  };
  for (const Bad& b : bad) {
    try {
      from_text(R"({"lights": [{"type": "ambient"}], "render": {"shading": "gouraud"}})", b.ov);
      ADD_FAILURE() << b.ov.back();
    } catch (const Error& e) {
      EXPECT_NE(e.message().find(b.needle), std::string::npos) << e.formatted();
      EXPECT_EQ(e.line(), 0) << e.formatted();
      EXPECT_NE(e.message().find("--set"), std::string::npos) << e.formatted();
    }
  }
}

TEST(SceneLoader, ApplyOverrideEditsTheDocument) {
  json::Value doc = json::parse(R"({"a": {"b": [1, 2, 3]}})");
  apply_override(doc, "a.b.1=\"x\"");
  apply_override(doc, "a.c.d=true");
  EXPECT_EQ(doc.dump(), R"({"a":{"b":[1,"x",3],"c":{"d":true}}})");
}

TEST(SceneLoader, ShowcaseNeedsNoFiles) {
  Scene s = showcase_scene();
  EXPECT_EQ(s.image.width, 800);
  EXPECT_EQ(s.image.height, 600);
  EXPECT_EQ(s.render.shading, Shading::Phong);
  bool kinds[6] = {};
  for (const Object& o : s.objects) kinds[int(o.kind)] = true;
  for (int k = 1; k < 6; ++k) EXPECT_TRUE(kinds[k]) << object_kind_name(ObjectKind(k));
  bool spot = false, point_att = false;
  for (const Light& l : s.lights) {
    spot |= l.has_cone();
    point_att |= l.type == LightType::Point && (l.attenuation.y > 0 || l.attenuation.z > 0);
  }
  EXPECT_TRUE(spot);
  EXPECT_TRUE(point_att);
  int textured = 0;
  for (const Material& m : s.materials)
    if (m.kd_map) {
      ++textured;
      EXPECT_EQ(m.sampler.filter, Filter::Trilinear);
      EXPECT_GT(m.kd_map->num_levels(), 1);
    }
  EXPECT_GE(textured, 2);
  Scene f = showcase_scene(std::vector<std::string>{"render.shading=flat"});
  EXPECT_EQ(f.render.shading, Shading::Flat);
}

TEST(SceneFromMesh, FramesTheWholeBoundingBox) {
  for (const char* name : {"scene/tetra.off", "scene/quad.obj", "bunny.obj"}) {
    for (std::vector<std::string> ov : {std::vector<std::string>{}, {"image.width=300", "image.height=900"}}) {
      std::string path = std::string(CGPIPE_DATA_DIR) + "/" + name;
      Scene s = scene_from_mesh(path, ov);
      ASSERT_EQ(s.objects.size(), 1u);
      const mesh::IndexedMesh& m = s.objects[0].mesh;
      mesh::MeshInfo info = mesh::mesh_info(m);
      glm::mat4 clip_from_world = s.camera.clip_from_world(s.aspect());
      int inside = 0;
      for (int c = 0; c < 8; ++c) {
        glm::vec3 p((c & 1) ? info.bbox_max.x : info.bbox_min.x, (c & 2) ? info.bbox_max.y : info.bbox_min.y,
                    (c & 4) ? info.bbox_max.z : info.bbox_min.z);
        glm::vec4 q = clip_from_world * glm::vec4(p, 1);
        ASSERT_GT(q.w, 0);
        glm::vec3 ndc = glm::vec3(q) / q.w;
        inside += std::fabs(ndc.x) < 1 && std::fabs(ndc.y) < 1 && std::fabs(ndc.z) < 1;
      }
      EXPECT_EQ(inside, 8) << name;
      EXPECT_EQ(s.camera.projection, Projection::Perspective);
      EXPECT_EQ(s.camera.fov_y, 45.0f);
      glm::vec3 d = s.camera.eye - s.camera.target;
      EXPECT_GT(d.x, 0);  // right
      EXPECT_GT(d.y, 0);  // above
      EXPECT_GT(d.z, 0);  // front
      EXPECT_GE(s.lights.size(), 3u);
      EXPECT_EQ(s.lights[0].type, LightType::Ambient);
    }
  }
  Scene q = scene_from_mesh(kDir + "quad.obj");
  EXPECT_EQ(q.objects[0].mesh.face_materials.size(), 3u);  // MTL materials kept
  Scene f = scene_from_mesh(kDir + "tetra.off", std::vector<std::string>{"camera.fov_y=20", "render.shading=flat"});
  EXPECT_EQ(f.camera.fov_y, 20.0f);
  EXPECT_EQ(f.render.shading, Shading::Flat);
  EXPECT_THROW(scene_from_mesh(kDir + "nope.obj"), Error);
}

TEST(Camera, MatricesAreCoresOpenGLOnes) {
  Camera c;
  c.eye = {1, 2, 3};
  c.target = {0, 0.5f, -1};
  glm::mat4 v = c.view_from_world();
  expect_mat(v, glm::lookAt(c.eye, c.target, c.up));
  expect_mat(c.clip_from_view(1.5f), glm::perspective(glm::radians(45.0f), 1.5f, 0.1f, 100.0f));
  c.projection = Projection::Orthographic;
  c.ortho_height = 4;
  expect_mat(c.clip_from_view(2.0f), glm::ortho(-4.0f, 4.0f, -2.0f, 2.0f, 0.1f, 100.0f));
  expect_vec(c.forward(), glm::normalize(c.target - c.eye));
}
