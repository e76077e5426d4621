// glTF node instancing is capped (gltf_io.cpp: 2^24 vertices, 2^25 triangles flattened): a small
// file whose nodes repeat a mesh of zero-filled accessors (no bytes in the file) asks for ~2·10^7
// vertices and is refused with a clean error before anything is copied; below the cap every
// instance is still flattened (counted against the instances written out by hand).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/mesh/mesh_io.hpp"

namespace cgpipe::mesh {
namespace {

// `nodes` nodes in the scene, each an instance of one mesh whose POSITION accessor has `count`
// elements and no buffer view (zeros); padded with spaces so the reader accepts the count.
std::string instanced(int nodes, int count) {
  std::string list, node_list;
  for (int i = 0; i < nodes; ++i) {
    list += fmt::format("{}{}", i ? "," : "", i);
    node_list += fmt::format("{}{{\"mesh\":0,\"translation\":[{},0,0]}}", i ? "," : "", i);
  }
  std::string j = fmt::format(
      R"({{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[{}]}}],"nodes":[{}],)"
      R"("meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],)"
      R"("accessors":[{{"componentType":5126,"count":{},"type":"VEC3"}}]}})",
      list, node_list, count);
  if (j.size() < size_t(count)) j += std::string(size_t(count) - j.size(), ' ');
  return j;
}

TEST(GltfInstancing, AbsurdInstancedSizeIsRefused) {
  const std::string bomb = instanced(600, 30000);  // 1.8e7 vertices from ~30 KB
  ASSERT_LT(bomb.size(), 40000u);
  try {
    read_gltf(bomb);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("mesh instances"), std::string::npos) << msg;
    EXPECT_NE(msg.find("the limits are 16777216 and 33554432"), std::string::npos) << msg;
  }
}

TEST(GltfInstancing, InstancesBelowTheCapAreAllFlattened) {
  IndexedMesh m = read_gltf(instanced(5, 300));
  EXPECT_EQ(m.num_vertices(), 5u * 300u);
  EXPECT_EQ(m.num_faces(), 5u * 100u);
  EXPECT_EQ(m.positions[4 * 300].x, 4.0f);  // the fifth node's translation
}

}  // namespace
}  // namespace cgpipe::mesh
