// Primitive tessellations: closed, oriented manifolds of the right genus (mesh::mesh_info),
// unit outward normals, area and volume against the analytic values within the tessellation
// error (and converging), points on the exact surface, UV layouts as documented.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <cmath>

#include "cgpipe/mesh/topology.hpp"
#include "cgpipe/scene/primitives.hpp"

using namespace cgpipe;
using namespace cgpipe::scene;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Every corner's normal is unit and on the outer side of its face.
void check_normals(const mesh::IndexedMesh& m) {
  ASSERT_TRUE(m.normals.present());
  ASSERT_TRUE(m.uvs.present());
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    glm::vec3 fn = mesh::face_normal(m, mesh::FaceHandle(f));
    ASSERT_NEAR(glm::length(fn), 1.0f, 1e-4f) << "degenerate face " << f;
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
      glm::vec3 n = m.normals.at(c, m.face_vertices[c]);
      ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
      ASSERT_GT(glm::dot(n, fn), 0.5f) << "face " << f;
    }
  }
}

void check_closed(const mesh::IndexedMesh& m, int64_t genus) {
  m.check();
  mesh::MeshInfo info = mesh::mesh_info(m);
  EXPECT_TRUE(info.closed);
  EXPECT_TRUE(info.manifold);
  EXPECT_TRUE(info.oriented);
  EXPECT_EQ(info.components, 1u);
  EXPECT_EQ(info.degenerate_faces, 0u);
  ASSERT_TRUE(info.genus.has_value());
  EXPECT_EQ(*info.genus, genus);
  ASSERT_TRUE(info.volume.has_value());
  EXPECT_GT(*info.volume, 0.0);  // counter-clockwise from outside
}

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

}  // namespace

TEST(Primitives, FrameFromAxis) {
  glm::mat3 f = frame_from_axis({0, 1, 0});
  EXPECT_EQ(f[0], glm::vec3(1, 0, 0));
  EXPECT_EQ(f[1], glm::vec3(0, 0, -1));
  for (glm::vec3 a : {glm::vec3(0, 0, 1), glm::vec3(0, 0, -3), glm::vec3(1, 2, 3), glm::vec3(-1, 0, 0)}) {
    glm::mat3 g = frame_from_axis(a);
    EXPECT_NEAR(glm::length(g[0]), 1, 1e-6);
    EXPECT_NEAR(glm::length(g[1]), 1, 1e-6);
    EXPECT_NEAR(glm::dot(g[0], g[1]), 0, 1e-6);
    glm::vec3 c = glm::cross(g[0], g[1]);
    EXPECT_NEAR(glm::distance(c, glm::normalize(a)), 0, 1e-6);
    EXPECT_NEAR(glm::distance(g[2], glm::normalize(a)), 0, 1e-6);
  }
}

TEST(Primitives, SphereClosedOutwardAndConverging) {
  Sphere s{{1, -2, 0.5f}, 1.5f};
  double prev_area_err = 1, prev_vol_err = 1;
  for (int n : {8, 16, 64, 128}) {
    mesh::IndexedMesh m = tessellate(s, n);
    check_closed(m, 0);
    check_normals(m);
    for (uint32_t v = 0; v < m.num_vertices(); ++v) {
      EXPECT_NEAR(glm::distance(m.positions[v], s.center), s.radius, 1e-5f);
      EXPECT_NEAR(glm::distance(m.normals.values[v], (m.positions[v] - s.center) / s.radius), 0, 1e-5f);
    }
    mesh::MeshInfo info = mesh::mesh_info(m);
    double area_err = rel(info.area, 4 * kPi * s.radius * s.radius);
    double vol_err = rel(*info.volume, 4.0 / 3.0 * kPi * std::pow(s.radius, 3));
    EXPECT_LT(area_err, prev_area_err);
    EXPECT_LT(vol_err, prev_vol_err);
    if (n >= 64) {
      EXPECT_LT(area_err, 0.005);
      EXPECT_LT(vol_err, 0.01);
    }
    prev_area_err = area_err, prev_vol_err = vol_err;
    EXPECT_EQ(m.num_faces(), uint32_t(n * (n / 2) * 2 - 2 * n));
  }
  // UV layout: u = phi / 2pi from +x toward -z, v from the south pole up.
  mesh::IndexedMesh m = tessellate(Sphere{}, 16);
  for (uint32_t c = 0; c < m.num_corners(); ++c) {
    glm::vec3 p = m.positions[m.face_vertices[c]];
    glm::vec2 uv = m.uvs.at(c, m.face_vertices[c]);
    ASSERT_GE(uv.x, 0);
    ASSERT_LE(uv.x, 1);
    EXPECT_NEAR(uv.y, std::asin(std::clamp(p.y, -1.0f, 1.0f)) / kPi + 0.5, 1e-5);
    if (std::fabs(p.y) < 0.999f) {
      double phi = std::atan2(-p.z, p.x);
      if (phi < 0) phi += 2 * kPi;
      double u = phi / (2 * kPi);
      // the seam column has u = 0 on one side and 1 on the other
      EXPECT_TRUE(std::fabs(uv.x - u) < 1e-5 || std::fabs(std::fabs(uv.x - u) - 1) < 1e-5) << uv.x << " " << u;
    }
  }
}

TEST(Primitives, BoxExactAreaVolumeAndFaceUVs) {
  Box b{{-1, -0.5f, 2}, {2, 1.5f, 2.5f}};
  for (int n : {3, 16, 64}) {
    mesh::IndexedMesh m = tessellate(b, n);
    check_closed(m, 0);
    check_normals(m);
    mesh::MeshInfo info = mesh::mesh_info(m);
    glm::vec3 e = b.max - b.min;
    EXPECT_NEAR(info.area, 2 * (e.x * e.y + e.y * e.z + e.z * e.x), 1e-4);
    EXPECT_NEAR(*info.volume, e.x * e.y * e.z, 1e-4);
    int k = std::max(1, n / 8);
    EXPECT_EQ(m.num_faces(), uint32_t(6 * k * k * 2));
    // Per corner normal = the axis the corner's face is perpendicular to; UVs as documented.
    for (uint32_t c = 0; c < m.num_corners(); ++c) {
      glm::vec3 p = m.positions[m.face_vertices[c]];
      glm::vec3 nn = m.normals.at(c, m.face_vertices[c]);
      glm::vec2 uv = m.uvs.at(c, m.face_vertices[c]);
      glm::vec3 t = (p - b.min) / e;
      if (nn.x > 0.5f) {
        EXPECT_NEAR(glm::distance(uv, glm::vec2(1 - t.z, t.y)), 0, 1e-5);
      }
      if (nn.x < -0.5f) {
        EXPECT_NEAR(glm::distance(uv, glm::vec2(t.z, t.y)), 0, 1e-5);
      }
      if (nn.y > 0.5f) {
        EXPECT_NEAR(glm::distance(uv, glm::vec2(t.x, 1 - t.z)), 0, 1e-5);
      }
      if (nn.y < -0.5f) {
        EXPECT_NEAR(glm::distance(uv, glm::vec2(t.x, t.z)), 0, 1e-5);
      }
      if (nn.z > 0.5f) {
        EXPECT_NEAR(glm::distance(uv, glm::vec2(t.x, t.y)), 0, 1e-5);
      }
      if (nn.z < -0.5f) {
        EXPECT_NEAR(glm::distance(uv, glm::vec2(1 - t.x, t.y)), 0, 1e-5);
      }
      // the corner lies on the face its normal names
      float coord = glm::dot(p, glm::abs(nn));
      float face = glm::dot(nn.x + nn.y + nn.z > 0 ? b.max : b.min, glm::abs(nn));
      EXPECT_EQ(coord, face);
    }
  }
}

TEST(Primitives, CylinderClosedAndOnItsSurface) {
  Cylinder c{{0.5f, 1, -1}, glm::normalize(glm::vec3(1, 2, 2)), 0.7f, 2.5f};
  double prev = 1;
  for (int n : {8, 32, 64, 256}) {
    mesh::IndexedMesh m = tessellate(c, n);
    check_closed(m, 0);
    check_normals(m);
    mesh::MeshInfo info = mesh::mesh_info(m);
    double r = c.radius, h = c.height;
    double vol_err = rel(*info.volume, kPi * r * r * h);
    double area_err = rel(info.area, 2 * kPi * r * h + 2 * kPi * r * r);
    EXPECT_LT(vol_err, prev);
    prev = vol_err;
    if (n >= 64) {
      EXPECT_LT(vol_err, 0.005);
      EXPECT_LT(area_err, 0.005);
    }
    for (uint32_t v = 0; v < m.num_vertices(); ++v) {
      glm::vec3 d = m.positions[v] - c.base;
      float along = glm::dot(d, c.axis);
      float radial = glm::length(d - along * c.axis);
      EXPECT_GE(along, -1e-5f);
      EXPECT_LE(along, c.height + 1e-5f);
      EXPECT_LE(radial, c.radius + 1e-5f);
      // on the side or on a cap
      EXPECT_TRUE(std::fabs(radial - c.radius) < 1e-5f || std::fabs(along) < 1e-5f ||
                  std::fabs(along - c.height) < 1e-5f);
    }
  }
}

TEST(Primitives, TorusGenusOneAndConverging) {
  Torus t{{0, 1, 0}, glm::normalize(glm::vec3(0, 1, 1)), 1.2f, 0.35f};
  double prev = 1;
  for (int n : {8, 32, 64, 128}) {
    mesh::IndexedMesh m = tessellate(t, n);
    check_closed(m, 1);
    check_normals(m);
    mesh::MeshInfo info = mesh::mesh_info(m);
    double vol_err = rel(*info.volume, 2 * kPi * kPi * t.major * t.minor * t.minor);
    double area_err = rel(info.area, 4 * kPi * kPi * t.major * t.minor);
    EXPECT_LT(vol_err, prev);
    prev = vol_err;
    if (n >= 64) {
      EXPECT_LT(vol_err, 0.01);
      EXPECT_LT(area_err, 0.01);
    }
    for (uint32_t v = 0; v < m.num_vertices(); ++v) {
      glm::vec3 d = m.positions[v] - t.center;
      float along = glm::dot(d, t.axis);
      float radial = glm::length(d - along * t.axis);
      EXPECT_NEAR(std::hypot(radial - t.major, along), t.minor, 1e-5f);
    }
  }
}

TEST(Primitives, PlaneSquareWithWorldUnitUVs) {
  Plane p{{0, -1, 0}, {0, 1, 0}};
  PlaneExtent ext = plane_extent_for_camera(p, glm::mat4(1.0f), {3, 2, 4}, 50.0f);
  EXPECT_NEAR(glm::distance(ext.center, glm::vec3(3, -1, 4)), 0, 1e-6);
  EXPECT_GE(ext.half_size, 50.0f);
  mesh::IndexedMesh m = tessellate(p, ext, 16);
  m.check();
  mesh::MeshInfo info = mesh::mesh_info(m);
  EXPECT_TRUE(info.manifold);
  EXPECT_TRUE(info.oriented);
  EXPECT_EQ(info.boundary_loops, 1u);
  EXPECT_EQ(info.degenerate_faces, 0u);
  EXPECT_NEAR(info.area, 4.0 * ext.half_size * ext.half_size, 1e-3 * info.area);
  check_normals(m);
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    glm::vec3 q = m.positions[v];
    EXPECT_NEAR(q.y, -1.0f, 1e-5f);
    glm::vec2 uv = m.uvs.values[v];
    EXPECT_NEAR(uv.x, q.x, 1e-3f);    // u along +x
    EXPECT_NEAR(uv.y, -q.z, 1e-3f);   // v along -z
    EXPECT_LE(std::fabs(q.x - ext.center.x), ext.half_size * 1.0001f);
  }
  // A scaled object: the extent, in object units, still reaches the far distance in world.
  glm::mat4 object_from_world(0.5f);
  object_from_world[3][3] = 1.0f;
  PlaneExtent e2 = plane_extent_for_camera(p, object_from_world, {0, 4, 0}, 10.0f);
  EXPECT_GE(e2.half_size * 2.0f, 10.0f);
}

TEST(Primitives, TessellationLevelIsClamped) {
  EXPECT_EQ(tessellate(Sphere{}, 1).num_faces(), tessellate(Sphere{}, kMinTessellation).num_faces());
  EXPECT_EQ(tessellate(Torus{}, -5).num_faces(), tessellate(Torus{}, kMinTessellation).num_faces());
}
