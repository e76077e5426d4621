// The `csg` object of SPEC.md section 3: the tree as written (operations, operand order,
// per-node transforms against hand-composed matrices, materials), an empty raster mesh, and
// errors with the line of the offending value (bad op, missing operand, mesh operands,
// nesting past kMaxCsgDepth, too many leaves, unknown keys).
#include <gtest/gtest.h>

#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/transform3d.hpp"
#include "cgpipe/scene/scene_loader.hpp"

using namespace cgpipe;
using namespace cgpipe::scene;

namespace {

Scene from_text(const std::string& text) {
  LoadOptions lo;
  lo.allow_files = false;
  return load_scene_text(text, lo);
}

Error error_of(const std::string& text) {
  try {
    from_text(text);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error for: " << text;
  return Error("");
}

TEST(CsgLoader, ReadsTheTreeAsWritten) {
  Scene s = from_text(R"({"materials": {"red": {"kd": [1, 0, 0]}, "blue": {"kd": [0, 0, 1]}},
    "objects": [{"csg": {"op": "difference",
                         "a": {"box": {"min": [-1, -2, -3], "max": [1, 2, 3]}},
                         "b": {"csg": {"op": "union",
                                       "a": {"sphere": {"radius": 0.5}, "transform": {"translate": [1, 0, 0]},
                                             "material": "red"},
                                       "b": {"torus": {"major": 1, "minor": 0.25}}},
                               "material": "blue", "transform": [{"scale": 2}, {"translate": [0, 1, 0]}]}},
                 "material": "red", "transform": {"translate": [0, 0, 5]}},
                {"csg": {"op": "intersection", "a": {"cylinder": {}}, "b": {"plane": {}}}}]})");
  ASSERT_EQ(s.objects.size(), 2u);
  const Object& o = s.objects[0];
  EXPECT_EQ(o.kind, ObjectKind::Csg);
  EXPECT_EQ(o.mesh.num_faces(), 0u);  // ray traced only: nothing for the rasterizer
  EXPECT_EQ(o.material, s.find_material("red"));
  EXPECT_EQ(o.world_from_object[3], glm::vec4(0, 0, 5, 1));
  const Csg& c = std::get<Csg>(o.shape);
  ASSERT_EQ(c.nodes.size(), 5u);
  // Parent first, then a's subtree, then b's.
  EXPECT_FALSE(c.nodes[0].leaf);
  EXPECT_EQ(c.nodes[0].op, CsgOp::Difference);
  EXPECT_EQ(c.nodes[0].material, -1);  // the root takes the object's
  ASSERT_EQ(c.nodes[0].a, 1);
  ASSERT_EQ(c.nodes[0].b, 2);
  EXPECT_TRUE(c.nodes[1].leaf);
  EXPECT_EQ(std::get<Box>(c.nodes[1].shape).max, glm::vec3(1, 2, 3));
  const CsgNode& u = c.nodes[2];
  EXPECT_FALSE(u.leaf);
  EXPECT_EQ(u.op, CsgOp::Union);
  EXPECT_EQ(u.material, s.find_material("blue"));
  // "transform" lists apply last-listed first: scale(translate(p)).
  const glm::mat4 expect = xform3d::scale(glm::vec3(2)) * xform3d::translate(glm::vec3(0, 1, 0));
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(u.parent_from_node[i][k], expect[i][k]);
  ASSERT_EQ(u.a, 3);
  ASSERT_EQ(u.b, 4);
  EXPECT_EQ(std::get<Sphere>(c.nodes[3].shape).radius, 0.5f);
  EXPECT_EQ(c.nodes[3].material, s.find_material("red"));
  EXPECT_EQ(c.nodes[3].parent_from_node[3], glm::vec4(1, 0, 0, 1));
  EXPECT_EQ(std::get<Torus>(c.nodes[4].shape).minor, 0.25f);
  EXPECT_EQ(c.nodes[4].material, -1);

  const Csg& c2 = std::get<Csg>(s.objects[1].shape);
  EXPECT_EQ(c2.nodes[0].op, CsgOp::Intersection);
  EXPECT_TRUE(std::holds_alternative<Cylinder>(c2.nodes[1].shape));
  EXPECT_TRUE(std::holds_alternative<Plane>(c2.nodes[2].shape));
}

// SPEC.md section 3's line, verbatim: the default unit box minus the default unit sphere.
TEST(CsgLoader, SpecExampleLoads) {
  Scene s = from_text(R"({"objects": [{"csg": {"op": "difference", "a": {"box": {}}, "b": {"sphere": {}}}}]})");
  const Csg& c = std::get<Csg>(s.objects[0].shape);
  ASSERT_EQ(c.nodes.size(), 3u);
  EXPECT_EQ(c.nodes[0].op, CsgOp::Difference);
  EXPECT_EQ(std::get<Box>(c.nodes[1].shape).min, glm::vec3(-1));
  EXPECT_EQ(std::get<Sphere>(c.nodes[2].shape).radius, 1.0f);
  EXPECT_EQ(s.objects[0].material, 0);
}

TEST(CsgLoader, ErrorsNameTheLine) {
  struct Case {
    const char* body;  // the object, on line 3 of the file
    int line;
    const char* words;
  };
  const Case cases[] = {
      {R"({"csg": {"op": "xor", "a": {"box": {}}, "b": {"sphere": {}}}})", 3, "'op' must be one of"},
      {R"({"csg": {"a": {"box": {}}, "b": {"sphere": {}}}})", 3, "needs 'op'"},
      {R"({"csg": {"op": "union", "a": {"box": {}}}})", 3, "both operands"},
      {"{\"csg\": {\"op\": \"union\",\n\"a\": {\"mesh\": \"x.obj\"}, \"b\": {\"sphere\": {}}}}", 4, "no solid"},
      {"{\"csg\": {\"op\": \"union\", \"a\": {\"box\": {}},\n\"b\": {\"sphere\": {\"radius\": -1}}}}", 4, "> 0"},
      {"{\"csg\": {\"op\": \"union\", \"a\": {\"box\": {}},\n\"b\": {}}}", 4, "no solid"},
      {"{\"csg\": {\"op\": \"union\", \"a\": {\"box\": {}},\n\"b\": {\"box\": {}, \"sphere\": {}}}}", 4, "two geometries"},
      {"{\"csg\": {\"op\": \"union\", \"a\": {\"box\": {},\n\"material\": \"nope\"}, \"b\": {\"sphere\": {}}}}", 4,
       "unknown material"},
      {R"({"csg": {"op": "union", "a": {"box": {}}, "b": {"sphere": {}}, "c": 1}})", 3, "'c'"},
      {R"({"csg": {"op": "union", "a": {"box": {}}, "b": {"sphere": {}}}, "tessellation": 8})", 3, "tessellation"},
      {R"({"csg": {"op": "union", "a": {"box": {"min": [1, 1, 1]}}, "b": {"sphere": {}}}})", 3, "below 'max'"},
  };
  for (const Case& c : cases) {
    Error e = error_of(std::string("{\"objects\": [\n\n") + c.body + "]}");
    EXPECT_EQ(e.line(), c.line) << c.body << "\n -> " << e.formatted();
    EXPECT_NE(e.message().find(c.words), std::string::npos) << c.body << "\n -> " << e.message();
  }
}

// Nesting to exactly kMaxCsgDepth operations loads; one more is refused (bounded recursion).
TEST(CsgLoader, NestingIsCapped) {
  auto nested = [](int depth) {
    std::string s = "{\"sphere\": {}}";
    for (int i = 0; i < depth; ++i) s = "{\"csg\": {\"op\": \"union\", \"a\": " + s + ", \"b\": {\"box\": {}}}}";
    return "{\"objects\": [" + s + "]}";
  };
  Scene ok = from_text(nested(kMaxCsgDepth));
  EXPECT_EQ(std::get<Csg>(ok.objects[0].shape).nodes.size(), size_t(2 * kMaxCsgDepth + 1));
  Error e = error_of(nested(kMaxCsgDepth + 1));
  EXPECT_NE(e.message().find("deeper than"), std::string::npos) << e.message();
  EXPECT_GT(e.line(), 0);
}

// A tree of kMaxCsgLeaves leaves (union chains of 64, 32 and 32 under two unions: 64
// operations deep at most) loads; one more leaf is refused.
TEST(CsgLoader, LeafCountIsCapped) {
  auto comb = [](int leaves) {  // a union chain of `leaves` solids, leaves - 1 operations deep
    std::string s = "{\"sphere\": {}}";
    for (int i = 1; i < leaves; ++i) s = "{\"csg\": {\"op\": \"union\", \"a\": " + s + ", \"b\": {\"box\": {}}}}";
    return s;
  };
  auto uni = [](const std::string& a, const std::string& b) {
    return "{\"csg\": {\"op\": \"union\", \"a\": " + a + ", \"b\": " + b + "}}";
  };
  const int q = kMaxCsgLeaves / 4;
  auto doc = [&](int extra) {
    return "{\"objects\": [" + uni(comb(2 * q), uni(comb(q), comb(q + extra))) + "]}";
  };
  Scene ok = from_text(doc(0));
  int leaves = 0;
  for (const CsgNode& n : std::get<Csg>(ok.objects[0].shape).nodes) leaves += n.leaf;
  EXPECT_EQ(leaves, kMaxCsgLeaves);
  Error e = error_of(doc(1));
  EXPECT_NE(e.message().find("more than"), std::string::npos) << e.message();
}

}  // namespace
