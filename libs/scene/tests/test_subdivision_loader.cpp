// The scene's `subdivision` object with sharp edges ("creases", "corners", "crease_angle") makes
// exactly the mesh geometry::subdivide makes with the same options; malformed entries, unknown
// keys and bad vertices are errors at their lines; an absurd `sweep` object is refused at its
// line before anything is allocated.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/geometry/subdivision.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/scene/scene_loader.hpp"

using namespace cgpipe;
using namespace cgpipe::scene;

namespace {

const std::string kDir = std::string(CGPIPE_DATA_DIR) + "/scene/";

Scene from_text(const std::string& text) { return load_scene_text(text, {.path = kDir + "inline.json"}); }

Error error_of(const std::string& text) {
  try {
    from_text(text);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error for: " << text;
  return Error("none");
}

TEST(SceneSubdivision, CreasesReachTheGeometryModule) {
  Scene s = from_text(R"({"objects": [{"subdivision": {"mesh": "tetra.off", "scheme": "loop", "levels": 2,
      "creases": [[0, 1, 2.5], [1, 2]], "corners": [[3, 0.5]]}},
      {"subdivision": {"mesh": "tetra.off", "scheme": "loop", "levels": 2, "crease_angle": 60}}]})");
  ASSERT_EQ(s.objects.size(), 2u);
  mesh::IndexedMesh tetra = mesh::read_mesh(kDir + "tetra.off");
  geometry::SubdivideOptions opt{.scheme = geometry::SubdivisionScheme::Loop, .levels = 2};
  opt.creases = {{0, 1, 2.5f}, {1, 2, geometry::kInfiniteSharpness}};
  opt.corners = {{3, 0.5f}};
  EXPECT_EQ(s.objects[0].mesh.positions, geometry::subdivide(tetra, opt).positions);
  geometry::SubdivideOptions angle{.scheme = geometry::SubdivisionScheme::Loop, .levels = 2, .crease_angle_deg = 60};
  EXPECT_EQ(s.objects[1].mesh.positions, geometry::subdivide(tetra, angle).positions);
  // The tags change the surface (the tetrahedron's faces meet at ~70-110 degrees).
  EXPECT_NE(s.objects[1].mesh.positions,
            geometry::subdivide(tetra, {.scheme = geometry::SubdivisionScheme::Loop, .levels = 2}).positions);
}

TEST(SceneSubdivision, BadTagsAreErrorsAtTheirLines) {
  const std::string head = "{\"objects\": [\n{\"subdivision\": {\"mesh\": \"tetra.off\",\n";
  auto with = [&](const char* rest) { return head + rest; };
  Error a = error_of(with("\"creases\": [\n[0]]}}]}"));
  EXPECT_EQ(a.line(), 4);
  EXPECT_NE(a.message().find("[v0, v1] or [v0, v1, sharpness]"), std::string::npos) << a.formatted();
  Error b = error_of(with("\"creases\": [[0, 1,\n-2]]}}]}"));
  EXPECT_EQ(b.line(), 4);
  EXPECT_NE(b.message().find(">= 0"), std::string::npos) << b.formatted();
  Error c = error_of(with("\"crease\": [[0, 1]]}}]}"));  // unknown key
  EXPECT_NE(c.message().find("crease"), std::string::npos) << c.formatted();
  Error d = error_of(with("\"creases\": [[0, 9]]}}]}"));  // not a vertex of the cage
  EXPECT_EQ(d.line(), 2);
  EXPECT_NE(d.message().find("beyond the mesh's 4 vertices"), std::string::npos) << d.formatted();
  Error e = error_of(with("\"corners\": [[0, 1, 2]]}}]}"));
  EXPECT_NE(e.message().find("[v] or [v, sharpness]"), std::string::npos) << e.formatted();
  Error f = error_of(with("\"crease_angle\": 181}}]}"));
  EXPECT_NE(f.message().find("crease_angle"), std::string::npos) << f.formatted();
  Error g = error_of(with("\"scheme\": \"butterfly\", \"crease_angle\": 20}}]}"));
  EXPECT_NE(g.message().find("butterfly"), std::string::npos) << g.formatted();
}

TEST(SceneSubdivision, AbsurdSweepIsRefusedAtItsLine) {
  std::string section;
  for (int i = 0; i < 1000; ++i)
    section += fmt::format("{}[{:.5f},{:.5f}]", i ? "," : "", std::cos(0.00628 * i), std::sin(0.00628 * i));
  Error e = error_of(fmt::format(
      "{{\"objects\": [\n\n{{\"sweep\": {{\"section\": [{}], \"spine\": {{\"bspline\": "
      "[[0,0,0],[1,1,0],[2,0,0],[3,1,0]]}}, \"samples\": 100000}}}}]}}",
      section));
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(e.message().find("the limit is"), std::string::npos) << e.formatted();
}

}  // namespace
