// File formats: round trips through every format, the known format traps as data files,
// malformed input -> cgpipe::Error with line, and the bunny against tinyobjloader.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <tiny_obj_loader.h>

#include <cstring>
#include <filesystem>
#include <random>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/topology.hpp"
#include "shapes.hpp"

namespace cgpipe::mesh {

namespace {

std::string data(const std::string& name) { return std::string(CGPIPE_DATA_DIR) + "/mesh/" + name; }

std::string out_dir() {
  const char* e = std::getenv("CGPIPE_TEST_OUT");
  std::string d = std::string(e ? e : "/tmp") + "/mesh";
  std::filesystem::create_directories(d);
  return d;
}

// The test mesh: grid quads + a cube, per-vertex normals / UVs / colors.
IndexedMesh sample(bool attributes) {
  IndexedMesh m = test::grid(4, 3, attributes);
  if (attributes) {
    IndexedMesh c = test::cube(0.5f, {3, 0, 0});
    uint32_t base = m.num_vertices();
    for (uint32_t v = 0; v < c.num_vertices(); ++v) {
      m.positions.push_back(c.positions[v]);
      m.normals.values.push_back(glm::vec3(0.0f, 0.0f, 1.0f));
      m.uvs.values.push_back({0.125f * float(v), 0.5f});
      m.colors.values.push_back({1.0f, 0.0f, float(v) / 7.0f});
    }
    for (uint32_t f = 0; f < c.num_faces(); ++f) {
      std::vector<uint32_t> vs(c.face(FaceHandle(f)).begin(), c.face(FaceHandle(f)).end());
      for (auto& v : vs) v += base;
      m.add_face(vs);
    }
  }
  return m;
}

void expect_same_corners(const IndexedMesh& a, const IndexedMesh& b, bool normals, bool uvs, float color_tol,
                         bool colors) {
  TriangleSoup sa = to_soup(a), sb = to_soup(b);
  ASSERT_EQ(sa.positions.size(), sb.positions.size());
  for (size_t c = 0; c < sa.positions.size(); ++c) {
    ASSERT_EQ(sa.positions[c], sb.positions[c]) << "corner " << c;
    if (normals) {
      ASSERT_EQ(sb.normals.size(), sa.normals.size());
      ASSERT_NEAR(glm::length(sa.normals[c] - sb.normals[c]), 0.0f, 1e-6f);
    }
    if (uvs) {
      ASSERT_EQ(sb.uvs.size(), sa.uvs.size());
      ASSERT_NEAR(glm::length(sa.uvs[c] - sb.uvs[c]), 0.0f, 1e-6f);
    }
    if (colors) {
      ASSERT_EQ(sb.colors.size(), sa.colors.size());
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(sa.colors[c][k], sb.colors[c][k], color_tol);
    }
  }
}

Error error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error thrown";
  return Error("");
}

}  // namespace

TEST(MeshIO, RoundTripKeepsPolygonsAndAttributes) {
  for (bool attr : {false, true}) {
    IndexedMesh m = sample(attr);
    m.check();
    struct Case {
      MeshFormat f;
      bool binary;
    };
    for (Case c : {Case{MeshFormat::Obj, false}, Case{MeshFormat::Ply, false}, Case{MeshFormat::Ply, true},
                   Case{MeshFormat::Off, false}}) {
      SCOPED_TRACE(std::string(format_name(c.f)) + (c.binary ? " binary" : "") + (attr ? " attributes" : ""));
      IndexedMesh r = read_mesh_memory(write_mesh_memory(m, c.f, {.binary = c.binary}), c.f);
      r.check();
      // Polygon formats keep vertices and faces exactly as they were.
      EXPECT_EQ(r.positions, m.positions);
      EXPECT_EQ(r.face_offsets, m.face_offsets);
      EXPECT_EQ(r.face_vertices, m.face_vertices);
      const bool colors_8bit = c.f == MeshFormat::Ply;
      expect_same_corners(m, r, attr, attr, colors_8bit ? 0.5f / 255 + 1e-6f : 1e-6f, attr);
      EXPECT_EQ(r.normals.present(), attr);
      EXPECT_EQ(r.colors.present(), attr);
    }
    for (Case c : {Case{MeshFormat::Stl, false}, Case{MeshFormat::Stl, true}, Case{MeshFormat::Gltf, false},
                   Case{MeshFormat::Glb, false}}) {
      SCOPED_TRACE(std::string(format_name(c.f)) + (c.binary ? " binary" : "") + (attr ? " attributes" : ""));
      IndexedMesh r = read_mesh_memory(write_mesh_memory(m, c.f, {.binary = c.binary}), c.f);
      r.check();
      // Triangle formats: the fan triangulation, same corners; STL welds back to the same
      // vertex count, glTF keeps the vertices.
      EXPECT_TRUE(r.is_triangle_mesh());
      EXPECT_EQ(r.num_vertices(), m.num_vertices());
      bool g = c.f != MeshFormat::Stl;
      expect_same_corners(m, r, g && attr, g && attr, 1e-6f, g && attr);
      MeshInfo a = mesh_info(m), b = mesh_info(r);
      EXPECT_EQ(a.components, b.components);
      EXPECT_EQ(a.boundary_loops, b.boundary_loops);
      EXPECT_EQ(a.euler_characteristic, b.euler_characteristic);
    }
  }
}

TEST(MeshIO, PerCornerSeamsSurviveObjAndSplitElsewhere) {
  IndexedMesh m = test::cube();
  m.uvs.binding = Binding::PerCorner;
  for (uint32_t c = 0; c < m.num_corners(); ++c) {
    m.uvs.indices.push_back(c % 4);
  }
  m.uvs.values = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  IndexedMesh obj = read_obj(write_obj(m));
  EXPECT_EQ(obj.uvs.binding, Binding::PerCorner);
  EXPECT_EQ(obj.num_vertices(), 8u);  // topology kept: still one closed surface
  EXPECT_TRUE(mesh_info(obj).closed);
  expect_same_corners(m, obj, false, true, 0, false);
  for (MeshFormat f : {MeshFormat::Ply, MeshFormat::Off, MeshFormat::Glb}) {
    IndexedMesh r = read_mesh_memory(write_mesh_memory(m, f), f);
    EXPECT_GT(r.num_vertices(), 8u);  // seams split for per-vertex formats
    expect_same_corners(m, r, false, true, 0, false);
  }
}

TEST(MeshIO, ObjMaterialsWithMtl) {
  IndexedMesh m = test::cube();
  m.materials = {{.name = "red", .kd = {1, 0, 0}}, {.name = "blue", .kd = {0, 0, 1}, .kd_map = "b.png"}};
  m.face_materials = {0, 0, 1, 1, -1, 0};
  std::string dir = out_dir();
  write_mesh(dir + "/mat_cube.obj", m);
  IndexedMesh r = read_mesh(dir + "/mat_cube.obj");
  ASSERT_EQ(r.materials.size(), 2u);
  EXPECT_EQ(r.materials[1].name, "blue");
  EXPECT_EQ(r.materials[1].kd, glm::vec3(0, 0, 1));
  EXPECT_EQ(r.materials[1].kd_map, "b.png");
  EXPECT_EQ(r.materials[0].kd, glm::vec3(1, 0, 0));
  // Face 4 had no material; OBJ keeps the previous usemtl, so it reads back as material 1.
  EXPECT_EQ(r.face_materials, (std::vector<int32_t>{0, 0, 1, 1, 1, 0}));
  IndexedMesh g = read_gltf(write_gltf(m, true));
  ASSERT_EQ(g.materials.size(), 2u);
  EXPECT_EQ(g.materials[0].kd, glm::vec3(1, 0, 0));
  ASSERT_EQ(g.face_materials.size(), 12u);
}

TEST(MeshIO, BunnyCountsAgreeWithTinyObjLoader) {
  std::string path = std::string(CGPIPE_DATA_DIR) + "/bunny.obj";
  IndexedMesh m = read_mesh(path);
  EXPECT_EQ(m.num_vertices(), 1839u);
  EXPECT_EQ(m.num_faces(), 3674u);
  tinyobj::ObjReader ref;
  ASSERT_TRUE(ref.ParseFromFile(path));
  const auto& at = ref.GetAttrib();
  ASSERT_EQ(at.vertices.size(), 3 * size_t(m.num_vertices()));
  for (uint32_t v = 0; v < m.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(at.vertices[3 * v + size_t(k)], m.positions[v][k]);
  size_t c = 0;
  for (const auto& s : ref.GetShapes())
    for (const auto& idx : s.mesh.indices) ASSERT_EQ(uint32_t(idx.vertex_index), m.face_vertices[c++]);
  EXPECT_EQ(c, m.num_corners());
  MeshInfo i = mesh_info(m);
  EXPECT_EQ(i.euler_characteristic, 2);
  EXPECT_TRUE(i.closed && i.manifold && i.oriented);
}

TEST(MeshIO, ObjNegativeIndicesNgonsInterleaved) {
  IndexedMesh m = read_mesh(data("negative_ngon.obj"));
  ASSERT_EQ(m.num_faces(), 3u);
  EXPECT_EQ(m.face_size(FaceHandle(0)), 5u);
  EXPECT_EQ(std::vector<uint32_t>(m.face(FaceHandle(0)).begin(), m.face(FaceHandle(0)).end()),
            (std::vector<uint32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(std::vector<uint32_t>(m.face(FaceHandle(1)).begin(), m.face(FaceHandle(1)).end()),
            (std::vector<uint32_t>{0, 1, 6, 5}));
  EXPECT_EQ(std::vector<uint32_t>(m.face(FaceHandle(2)).begin(), m.face(FaceHandle(2)).end()),
            (std::vector<uint32_t>{6, 1, 2}));
  ASSERT_EQ(m.uvs.binding, Binding::PerCorner);
  EXPECT_EQ(m.uvs.at(4, 4), glm::vec2(0.5f, 0.5f));
  EXPECT_EQ(m.uvs.at(0, 0), glm::vec2(0, 0));
}

TEST(MeshIO, BinaryStlWithSolidHeader) {
  IndexedMesh m = read_mesh(data("binary_solid_header.stl"));
  EXPECT_EQ(m.num_faces(), 4u);
  EXPECT_EQ(m.num_vertices(), 4u);  // welded
  MeshInfo i = mesh_info(m);
  EXPECT_TRUE(i.closed && i.oriented);
  EXPECT_NEAR(*i.volume, 1.0 / 6.0, 1e-7);
  Error e = error_of([] { read_mesh(data("truncated.stl")); });
  EXPECT_NE(e.message().find("claims 4 triangles"), std::string::npos) << e.message();
  EXPECT_NE(e.file().find("truncated.stl"), std::string::npos);
}

TEST(MeshIO, PlyTypeNamesListCountsEndiansExtraProperties) {
  IndexedMesh a = read_mesh(data("types_ascii.ply"));
  EXPECT_EQ(a.num_vertices(), 4u);
  EXPECT_EQ(a.num_faces(), 4u);
  ASSERT_TRUE(a.colors.present());
  EXPECT_EQ(a.colors.values[1], glm::vec3(0, 1, 0));
  EXPECT_NEAR(*mesh_info(a).volume, 1.0 / 6.0, 1e-7);
  IndexedMesh le = read_mesh(data("little_endian.ply"));
  IndexedMesh be = read_mesh(data("big_endian.ply"));
  for (const IndexedMesh* m : {&le, &be}) {
    EXPECT_EQ(m->positions, a.positions);
    EXPECT_EQ(m->face_vertices, a.face_vertices);
    ASSERT_EQ(m->normals.binding, Binding::PerVertex);
    EXPECT_EQ(m->normals.values[2], glm::vec3(0, 0, 1));
    // The face texcoord list wins over the vertex UVs: per corner.
    ASSERT_EQ(m->uvs.binding, Binding::PerCorner);
    EXPECT_EQ(m->uvs.at(1, 0), glm::vec2(0.3f, 0.4f));
  }
}

TEST(MeshIO, OffVariantsAndComments) {
  IndexedMesh c = read_mesh(data("coff_comments.off"));
  EXPECT_EQ(c.num_vertices(), 4u);
  EXPECT_EQ(c.num_faces(), 4u);
  ASSERT_TRUE(c.colors.present());
  EXPECT_EQ(c.colors.values[0], glm::vec3(1, 0, 0));
  IndexedMesh n = read_mesh(data("noff.off"));
  EXPECT_EQ(n.face_size(FaceHandle(0)), 4u);
  ASSERT_TRUE(n.normals.present());
  EXPECT_EQ(n.normals.values[3], glm::vec3(0, 0, 1));
}

TEST(MeshIO, MalformedFilesGiveErrorsWithLines) {
  struct Case {
    const char* file;
    int line;
    const char* words;
  };
  for (Case c : {Case{"bad_index.obj", 5, "out of range"}, Case{"nan.obj", 2, "not finite"},
                 Case{"zero_index.obj", 4, "index 0"}, Case{"bad_index.ply", 13, "out of range"},
                 Case{"huge_count.ply", 3, "4000000000"}, Case{"truncated.off", 5, "ends after 3 of 4"}}) {
    SCOPED_TRACE(c.file);
    Error e = error_of([&] { read_mesh(data(c.file)); });
    EXPECT_EQ(e.line(), c.line) << e.formatted();
    EXPECT_NE(e.message().find(c.words), std::string::npos) << e.formatted();
    EXPECT_NE(e.file().find(c.file), std::string::npos);
  }
}

// Every proper prefix of every valid file is either read or refused with an Error.
TEST(MeshIO, TruncationsNeverCrash) {
  IndexedMesh m = sample(true);
  for (MeshFormat f : {MeshFormat::Obj, MeshFormat::Ply, MeshFormat::Stl, MeshFormat::Off, MeshFormat::Glb,
                       MeshFormat::Gltf}) {
    for (bool binary : {false, true}) {
      std::string full = write_mesh_memory(test::cube(), f, {.binary = binary});
      for (size_t n = 0; n < full.size(); n += 1 + n / 64) {
        try {
          IndexedMesh r = read_mesh_memory(std::string_view(full).substr(0, n), f);
          r.check();
        } catch (const Error&) {
        }
      }
    }
  }
  (void)m;
}

// Random byte flips of valid binary files: errors or valid meshes, never crashes.
TEST(MeshIO, RandomCorruptionNeverCrashes) {
  std::mt19937 rng(5);
  for (MeshFormat f : {MeshFormat::Ply, MeshFormat::Stl, MeshFormat::Glb, MeshFormat::Obj, MeshFormat::Off}) {
    std::string full = write_mesh_memory(sample(true), f, {.binary = true});
    for (int iter = 0; iter < 300; ++iter) {
      std::string s = full;
      for (int k = 0; k < 4; ++k) s[rng() % s.size()] = char(rng());
      try {
        read_mesh_memory(s, f).check();
      } catch (const Error&) {
      }
    }
  }
}

TEST(MeshIO, GltfNodeTransformsAreFlattened) {
  // A hand-written glTF: one triangle, node scaled by 2 and translated by (10, 0, 0), and a
  // mirrored node (scale -1 in x) whose winding must be flipped back.
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::string b64;
  {
    static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const auto* p = reinterpret_cast<const unsigned char*>(pos);
    for (size_t i = 0; i < 36; i += 3) {
      uint32_t v = uint32_t(p[i]) << 16 | uint32_t(p[i + 1]) << 8 | p[i + 2];
      for (int k = 3; k >= 0; --k) b64 += tbl[(v >> (6 * k)) & 63];
    }
  }
  std::string j = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],
    "nodes":[{"mesh":0,"translation":[10,0,0],"scale":[2,2,2]},{"mesh":0,"scale":[-1,1,1]}],
    "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
    "bufferViews":[{"buffer":0,"byteLength":36}],
    "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)" + b64 + R"("}]})";
  IndexedMesh m = read_gltf(j);
  ASSERT_EQ(m.num_faces(), 2u);
  EXPECT_EQ(m.positions[1], glm::vec3(12, 0, 0));
  EXPECT_EQ(m.positions[2], glm::vec3(10, 2, 0));
  EXPECT_EQ(m.positions[4], glm::vec3(-1, 0, 0));
  EXPECT_GT(face_normal(m, FaceHandle(0)).z, 0.99f);
  EXPECT_GT(face_normal(m, FaceHandle(1)).z, 0.99f);  // mirrored, winding flipped
  // External buffers are refused from memory.
  std::string ext = j;
  ext.replace(ext.find("data:"), ext.find("\"}]}") - ext.find("data:"), "other.bin");
  EXPECT_THROW(read_gltf(ext), Error);
}

TEST(MeshIO, WritesAreAtomicAndFailuresLeaveNoFile) {
  std::string dir = out_dir();
  std::string path = dir + "/atomic.ply";
  std::filesystem::remove(path);
  IndexedMesh bad = test::cube();
  bad.face_vertices[0] = 1000;
  EXPECT_THROW(write_mesh(path, bad), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
  write_mesh(path, test::cube(), {.binary = true});
  EXPECT_EQ(read_mesh(path).num_faces(), 6u);
  EXPECT_THROW(write_mesh(dir + "/x.xyz", test::cube()), Error);
}

}  // namespace cgpipe::mesh
