// glTF 2.0 and GLB (Khronos glTF 2.0 specification) through tinygltf: every mesh primitive
// of mode TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN in the default scene, node transforms
// flattened into positions and normals. Geometry only: images are neither decoded nor
// written (so no stb symbols are defined here; libs/image owns stb).
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <tiny_gltf.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include <fmt/format.h>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <utility>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "cgpipe/mesh/mesh_io.hpp"

namespace cgpipe::mesh {

namespace {

// ---- tinygltf callbacks: no image decoding; files only below base_dir ----
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

struct FsContext {
  std::string base_dir;
};
bool fs_exists(const std::string& path, void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  if (ctx->base_dir.empty()) return false;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  std::fclose(f);
  return true;
}
std::string fs_expand(const std::string& path, void*) { return path; }
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  if (ctx->base_dir.empty()) {
    if (err) *err += "external files are not read from memory\n";
    return false;
  }
  try {
    std::string d = read_file(path);
    out->assign(d.begin(), d.end());
    return true;
  } catch (const Error& e) {
    if (err) *err += e.formatted() + "\n";
    return false;
  }
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing through tinygltf is not used\n";
  return false;
}

size_t component_size(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
    default: return 0;
  }
}

int type_components(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}

double read_component(const unsigned char* p, int ct, bool normalized) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      double v = double(int8_t(p[0]));
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t s;
      std::memcpy(&s, p, 2);
      return normalized ? std::max(s / 32767.0, -1.0) : s;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t s;
      std::memcpy(&s, p, 2);
      return normalized ? s / 65535.0 : s;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t s;
      std::memcpy(&s, p, 4);
      return s;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t s;
      std::memcpy(&s, p, 4);
      return s;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: {
      double d;
      std::memcpy(&d, p, 8);
      return d;
    }
  }
  return 0;
}

// The bytes of `count` elements of `elem` bytes from a buffer view, bounds-checked.
struct View {
  const unsigned char* base = nullptr;
  size_t stride = 0;
};
View buffer_view(const tinygltf::Model& m, int bv_index, size_t offset, size_t count, size_t elem,
                 const std::string& what) {
  if (bv_index < 0 || size_t(bv_index) >= m.bufferViews.size())
    fail("glTF: {} refers to buffer view {} of {}", what, bv_index, m.bufferViews.size());
  const tinygltf::BufferView& bv = m.bufferViews[size_t(bv_index)];
  if (bv.buffer < 0 || size_t(bv.buffer) >= m.buffers.size())
    fail("glTF: buffer view {} refers to buffer {} of {}", bv_index, bv.buffer, m.buffers.size());
  const auto& data = m.buffers[size_t(bv.buffer)].data;
  if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
    fail("glTF: buffer view {} lies outside its buffer", bv_index);
  size_t stride = bv.byteStride ? bv.byteStride : elem;
  if (stride < elem) fail("glTF: {}: byte stride {} smaller than its element ({} bytes)", what, stride, elem);
  if (count > 0) {
    if (offset > bv.byteLength || (count - 1) > (bv.byteLength - offset) / stride ||
        (count - 1) * stride + elem > bv.byteLength - offset)
      fail("glTF: {}: {} elements do not fit its buffer view", what, count);
  }
  return {data.data() + bv.byteOffset + offset, stride};
}

// Reads an accessor as `n` floats per element (fewer components are zero-filled, more are
// dropped), sparse substitution included.
void read_floats(const tinygltf::Model& m, int index, int n, size_t input_size,
                 std::vector<float>& out, const std::string& what) {
  if (index < 0 || size_t(index) >= m.accessors.size())
    fail("glTF: {} refers to accessor {} of {}", what, index, m.accessors.size());
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  const int comps = type_components(a.type);
  const size_t cs = component_size(a.componentType);
  if (comps == 0 || cs == 0) fail("glTF: {}: accessor {} has an unknown type", what, index);
  const size_t elem = cs * size_t(comps);
  if (a.bufferView < 0 && a.count > input_size)
    fail("glTF: {}: accessor {} claims {} elements without data", what, index, a.count);
  out.assign(a.count * size_t(n), 0.0f);
  if (a.bufferView >= 0) {
    View v = buffer_view(m, a.bufferView, a.byteOffset, a.count, elem, what);
    for (size_t i = 0; i < a.count; ++i) {
      const unsigned char* p = v.base + i * v.stride;
      for (int k = 0; k < std::min(n, comps); ++k)
        out[i * size_t(n) + size_t(k)] = float(read_component(p + size_t(k) * cs, a.componentType, a.normalized));
    }
  }
  if (a.sparse.isSparse) {
    const size_t sc = size_t(std::max(a.sparse.count, 0));
    const int ict = a.sparse.indices.componentType;
    const size_t ics = component_size(ict);
    if (ics == 0 || ict == TINYGLTF_COMPONENT_TYPE_FLOAT || ict == TINYGLTF_COMPONENT_TYPE_BYTE ||
        ict == TINYGLTF_COMPONENT_TYPE_SHORT)
      fail("glTF: {}: sparse indices must be unsigned integers", what);
    View iv = buffer_view(m, a.sparse.indices.bufferView, size_t(std::max(a.sparse.indices.byteOffset, 0)),
                          sc, ics, what + " sparse indices");
    View vv = buffer_view(m, a.sparse.values.bufferView, size_t(std::max(a.sparse.values.byteOffset, 0)),
                          sc, elem, what + " sparse values");
    iv.stride = ics;
    vv.stride = elem;
    for (size_t i = 0; i < sc; ++i) {
      double t = read_component(iv.base + i * ics, ict, false);
      if (t >= double(a.count)) fail("glTF: {}: sparse index {} out of range", what, t);
      for (int k = 0; k < std::min(n, comps); ++k)
        out[size_t(t) * size_t(n) + size_t(k)] =
            float(read_component(vv.base + i * elem + size_t(k) * cs, a.componentType, a.normalized));
    }
  }
}

void read_indices(const tinygltf::Model& m, int index, std::vector<uint32_t>& out) {
  if (index < 0 || size_t(index) >= m.accessors.size())
    fail("glTF: indices refer to accessor {} of {}", index, m.accessors.size());
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  const int ct = a.componentType;
  if (a.type != TINYGLTF_TYPE_SCALAR ||
      (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
       ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
    fail("glTF: indices must be unsigned byte, short or int scalars");
  if (a.sparse.isSparse) fail("glTF: sparse index accessors are invalid glTF");
  const size_t cs = component_size(ct);
  View v = buffer_view(m, a.bufferView, a.byteOffset, a.count, cs, "indices");
  out.resize(a.count);
  for (size_t i = 0; i < a.count; ++i) out[i] = uint32_t(read_component(v.base + i * v.stride, ct, false));
}

glm::mat4 local_matrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    glm::mat4 m;
    for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = float(n.matrix[size_t(i)]);
    return m;
  }
  glm::mat4 t(1.0f), r(1.0f), s(1.0f);
  if (n.translation.size() == 3)
    t = glm::translate(glm::mat4(1.0f), glm::vec3(float(n.translation[0]), float(n.translation[1]), float(n.translation[2])));
  if (n.rotation.size() == 4)
    r = glm::mat4_cast(glm::quat(float(n.rotation[3]), float(n.rotation[0]), float(n.rotation[1]), float(n.rotation[2])));
  if (n.scale.size() == 3)
    s = glm::scale(glm::mat4(1.0f), glm::vec3(float(n.scale[0]), float(n.scale[1]), float(n.scale[2])));
  return t * r * s;
}

struct Collector {
  const tinygltf::Model& model;
  size_t input_size;
  IndexedMesh out;
  std::vector<glm::vec3> normals, colors;
  std::vector<glm::vec2> uvs;
  bool all_n = true, all_uv = true, all_c = true, any_prim = false, any_mat = false;

  void add_mesh(int mesh_index, const glm::mat4& world) {
    if (mesh_index < 0 || size_t(mesh_index) >= model.meshes.size())
      fail("glTF: node refers to mesh {} of {}", mesh_index, model.meshes.size());
    const glm::mat3 nmat = glm::inverseTranspose(glm::mat3(world));
    const bool flip = glm::determinant(glm::mat3(world)) < 0;
    std::vector<float> tmp;
    std::vector<uint32_t> idx;
    for (const tinygltf::Primitive& prim : model.meshes[size_t(mesh_index)].primitives) {
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          prim.mode != TINYGLTF_MODE_TRIANGLE_FAN)
        continue;  // points and lines have no faces
      auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) fail("glTF: a primitive of mesh {} has no POSITION", mesh_index);
      read_floats(model, pos_it->second, 3, input_size, tmp, "POSITION");
      const size_t nv = tmp.size() / 3;
      const uint32_t base = out.num_vertices();
      if (nv + base >= kInvalidIndex) fail("glTF: too many vertices");
      for (size_t i = 0; i < nv; ++i) {
        glm::vec4 p = world * glm::vec4(tmp[3 * i], tmp[3 * i + 1], tmp[3 * i + 2], 1.0f);
        glm::vec3 q(p);
        if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
          fail("glTF: mesh {} vertex {} is not finite", mesh_index, i);
        out.positions.push_back(q);
      }
      any_prim = true;
      auto attr = [&](const char* name, int n, auto&& store) -> bool {
        auto it = prim.attributes.find(name);
        if (it == prim.attributes.end()) return false;
        read_floats(model, it->second, n, input_size, tmp, name);
        if (tmp.size() / size_t(n) != nv) fail("glTF: {} has {} elements for {} positions", name, tmp.size() / size_t(n), nv);
        for (size_t i = 0; i < nv; ++i) store(&tmp[i * size_t(n)]);
        return true;
      };
      normals.resize(base), uvs.resize(base), colors.resize(base);
      all_n &= attr("NORMAL", 3, [&](const float* f) {
        glm::vec3 n = nmat * glm::vec3(f[0], f[1], f[2]);
        float l = glm::length(n);
        normals.push_back(l > 0 ? n / l : n);
      });
      all_uv &= attr("TEXCOORD_0", 2, [&](const float* f) { uvs.push_back({f[0], 1.0f - f[1]}); });
      all_c &= attr("COLOR_0", 3, [&](const float* f) { colors.push_back({f[0], f[1], f[2]}); });
      if (prim.indices >= 0) {
        read_indices(model, prim.indices, idx);
      } else {
        idx.resize(nv);
        for (size_t i = 0; i < nv; ++i) idx[i] = uint32_t(i);
      }
      for (uint32_t i : idx)
        if (i >= nv) fail("glTF: index {} out of range ({} vertices)", i, nv);
      auto tri = [&](uint32_t a, uint32_t b, uint32_t c) {
        if (a == b || b == c || a == c) return;  // strip restarts / degenerate triangles
        if (flip) std::swap(b, c);
        out.face_vertices.push_back(base + a);
        out.face_vertices.push_back(base + b);
        out.face_vertices.push_back(base + c);
        out.face_offsets.push_back(uint32_t(out.face_vertices.size()));
        out.face_materials.push_back(prim.material >= 0 && size_t(prim.material) < model.materials.size() ? prim.material : -1);
      };
      if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t i = 0; i + 2 < idx.size(); i += 3) tri(idx[i], idx[i + 1], idx[i + 2]);
      } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (size_t i = 0; i + 2 < idx.size(); ++i)
          if (i % 2 == 0) tri(idx[i], idx[i + 1], idx[i + 2]);
          else tri(idx[i + 1], idx[i], idx[i + 2]);
      } else {
        for (size_t i = 1; i + 1 < idx.size(); ++i) tri(idx[0], idx[i], idx[i + 1]);
      }
      if (prim.material >= 0) any_mat = true;
    }
  }
};

// Node instancing makes the output quadratic in the file (every node may repeat a large mesh,
// and accessors without a buffer view are zeros that cost no bytes), so the flattened total
// is capped before anything is copied, from the accessors' declared counts.
constexpr uint64_t kMaxFlattenedVertices = uint64_t(1) << 24;
constexpr uint64_t kMaxFlattenedTriangles = uint64_t(1) << 25;

// Upper bounds of mesh `mi`'s vertices and triangles (invalid references count 0: reading
// them fails later with its own message).
std::pair<uint64_t, uint64_t> mesh_size(const tinygltf::Model& model, int mi) {
  uint64_t nv = 0, nt = 0;
  if (mi < 0 || size_t(mi) >= model.meshes.size()) return {0, 0};
  auto count = [&](int a) -> uint64_t {  // clamped so that sums cannot wrap
    if (a < 0 || size_t(a) >= model.accessors.size()) return 0;
    return std::min<uint64_t>(model.accessors[size_t(a)].count, uint64_t(1) << 40);
  };
  for (const tinygltf::Primitive& prim : model.meshes[size_t(mi)].primitives) {
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        prim.mode != TINYGLTF_MODE_TRIANGLE_FAN)
      continue;
    auto pos = prim.attributes.find("POSITION");
    const uint64_t v = pos == prim.attributes.end() ? 0 : count(pos->second);
    const uint64_t c = prim.indices >= 0 ? count(prim.indices) : v;
    nv += v;
    nt += prim.mode == TINYGLTF_MODE_TRIANGLES ? c / 3 : (c >= 2 ? c - 2 : 0);
  }
  return {nv, nt};
}

void check_instanced_size(const tinygltf::Model& model, const std::vector<int>& roots, bool has_scene) {
  std::vector<std::pair<uint64_t, uint64_t>> sizes(model.meshes.size(), {~uint64_t(0), 0});
  uint64_t nv = 0, nt = 0, instances = 0;
  auto add = [&](int mi) {
    if (mi < 0 || size_t(mi) >= model.meshes.size()) return;
    auto& sz = sizes[size_t(mi)];
    if (sz.first == ~uint64_t(0)) sz = mesh_size(model, mi);
    nv += sz.first;
    nt += sz.second;
    ++instances;
    if (nv > kMaxFlattenedVertices || nt > kMaxFlattenedTriangles)
      fail("glTF: the scene's {} mesh instances (so far) flatten to {} vertices and {} triangles; the "
           "limits are {} and {}",
           instances, nv, nt, kMaxFlattenedVertices, kMaxFlattenedTriangles);
  };
  if (!has_scene) {
    for (size_t i = 0; i < model.meshes.size(); ++i) add(int(i));
    return;
  }
  // The same walk as the reader's (a node reached twice is its error, not counted twice).
  std::vector<bool> visited(model.nodes.size(), false);
  std::vector<int> stack(roots.rbegin(), roots.rend());
  while (!stack.empty()) {
    int ni = stack.back();
    stack.pop_back();
    if (ni < 0 || size_t(ni) >= model.nodes.size() || visited[size_t(ni)]) continue;
    visited[size_t(ni)] = true;
    const tinygltf::Node& n = model.nodes[size_t(ni)];
    if (n.mesh >= 0) add(n.mesh);
    stack.insert(stack.end(), n.children.rbegin(), n.children.rend());
  }
}

}  // namespace

IndexedMesh read_gltf(std::string_view data, const GltfReadOptions& opt) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skip_image, nullptr);
  FsContext fs_ctx{opt.base_dir};
  loader.SetFsCallbacks({fs_exists, fs_expand, fs_read, fs_write, &fs_ctx});
  tinygltf::Model model;
  std::string err, warn;
  const bool glb = data.size() >= 4 && std::memcmp(data.data(), "glTF", 4) == 0;
  if (data.size() > 0xffffffffu) fail("glTF: file too large");
  bool ok;
  try {
    if (glb) {
      // tinygltf trusts the chunk header more than we do: check it first.
      if (data.size() < 20) fail("GLB: truncated header");
      uint32_t version, length, json_len;
      std::memcpy(&version, data.data() + 4, 4);
      std::memcpy(&length, data.data() + 8, 4);
      std::memcpy(&json_len, data.data() + 12, 4);
      if (version != 2) fail("GLB: version {} (only 2 is glTF 2.0)", version);
      if (length > data.size()) fail("GLB: header length {} beyond the file's {} bytes", length, data.size());
      if (uint64_t(json_len) + 20 > length) fail("GLB: JSON chunk of {} bytes beyond the file", json_len);
      if (std::memcmp(data.data() + 16, "JSON", 4) != 0) fail("GLB: first chunk is not JSON");
      if (uint64_t(json_len) + 20 < length) {
        if (uint64_t(json_len) + 28 > length) fail("GLB: truncated binary chunk header");
        uint32_t bin_len;
        std::memcpy(&bin_len, data.data() + 20 + json_len, 4);
        if (uint64_t(bin_len) + json_len + 28 > length) fail("GLB: binary chunk of {} bytes beyond the file", bin_len);
      }
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(data.data()),
                                       unsigned(data.size()), opt.base_dir);
    } else {
      ok = loader.LoadASCIIFromString(&model, &err, &warn, data.data(), unsigned(data.size()), opt.base_dir);
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail("glTF: {}", e.what());
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    for (char& c : err)
      if (c == '\n') c = ' ';
    fail("glTF: {}", err.empty() ? "cannot parse" : err);
  }
  Collector col{model, data.size()};
  std::vector<int> roots;
  int scene = model.defaultScene >= 0 ? model.defaultScene : (model.scenes.empty() ? -1 : 0);
  if (scene >= int(model.scenes.size())) fail("glTF: default scene {} of {}", scene, model.scenes.size());
  if (scene >= 0) {
    roots = model.scenes[size_t(scene)].nodes;
  } else {
    for (size_t i = 0; i < model.meshes.size(); ++i) col.add_mesh(int(i), glm::mat4(1.0f));
  }
  check_instanced_size(model, roots, scene >= 0);
  std::vector<bool> visited(model.nodes.size(), false);
  std::vector<std::pair<int, glm::mat4>> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, glm::mat4(1.0f)});
  while (!stack.empty()) {
    auto [ni, parent] = stack.back();
    stack.pop_back();
    if (ni < 0 || size_t(ni) >= model.nodes.size()) fail("glTF: node {} of {}", ni, model.nodes.size());
    if (visited[size_t(ni)]) fail("glTF: node {} is reached twice (node graphs must be trees)", ni);
    visited[size_t(ni)] = true;
    const tinygltf::Node& n = model.nodes[size_t(ni)];
    glm::mat4 world = parent * local_matrix(n);
    if (n.mesh >= 0) col.add_mesh(n.mesh, world);
    for (auto it = n.children.rbegin(); it != n.children.rend(); ++it) stack.push_back({*it, world});
  }
  IndexedMesh& m = col.out;
  const bool has = col.any_prim;
  if (has && col.all_n) m.normals.binding = Binding::PerVertex, m.normals.values = std::move(col.normals);
  if (has && col.all_uv) m.uvs.binding = Binding::PerVertex, m.uvs.values = std::move(col.uvs);
  if (has && col.all_c) m.colors.binding = Binding::PerVertex, m.colors.values = std::move(col.colors);
  if (col.any_mat) {
    for (const tinygltf::Material& gm : model.materials) {
      Material mat;
      mat.name = gm.name;
      const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
      if (f.size() >= 3) mat.kd = {float(f[0]), float(f[1]), float(f[2])};
      m.materials.push_back(mat);
    }
  } else {
    m.face_materials.clear();
  }
  return m;
}

std::string write_gltf(const IndexedMesh& in, bool binary) {
  IndexedMesh tri = triangulate(split_attribute_seams(in));
  const uint32_t nv = tri.num_vertices();
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "cgpipe";
  tinygltf::Buffer buffer;
  auto& bytes = buffer.data;
  auto add_view = [&](const void* src, size_t n, int target) {
    while (bytes.size() % 4) bytes.push_back(0);
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = bytes.size();
    bv.byteLength = n;
    bv.target = target;
    const auto* p = static_cast<const unsigned char*>(src);
    bytes.insert(bytes.end(), p, p + n);
    model.bufferViews.push_back(bv);
    return int(model.bufferViews.size() - 1);
  };
  auto add_accessor = [&](int view, int ct, int type, size_t count) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.byteOffset = 0;
    a.componentType = ct;
    a.type = type;
    a.count = count;
    model.accessors.push_back(a);
    return int(model.accessors.size() - 1);
  };
  tinygltf::Primitive proto;
  proto.mode = TINYGLTF_MODE_TRIANGLES;
  if (nv > 0) {
    int pos = add_accessor(add_view(tri.positions.data(), 12 * size_t(nv), TINYGLTF_TARGET_ARRAY_BUFFER),
                           TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
    glm::vec3 lo(tri.positions[0]), hi(tri.positions[0]);
    for (const glm::vec3& p : tri.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    model.accessors[size_t(pos)].minValues = {lo.x, lo.y, lo.z};
    model.accessors[size_t(pos)].maxValues = {hi.x, hi.y, hi.z};
    proto.attributes["POSITION"] = pos;
    if (tri.normals.present())
      proto.attributes["NORMAL"] = add_accessor(add_view(tri.normals.values.data(), 12 * size_t(nv), TINYGLTF_TARGET_ARRAY_BUFFER),
                                                TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
    if (tri.uvs.present()) {
      std::vector<glm::vec2> flipped(tri.uvs.values);
      for (glm::vec2& t : flipped) t.y = 1.0f - t.y;  // glTF's v runs down the image
      proto.attributes["TEXCOORD_0"] = add_accessor(add_view(flipped.data(), 8 * size_t(nv), TINYGLTF_TARGET_ARRAY_BUFFER),
                                                    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, nv);
    }
    if (tri.colors.present())
      proto.attributes["COLOR_0"] = add_accessor(add_view(tri.colors.values.data(), 12 * size_t(nv), TINYGLTF_TARGET_ARRAY_BUFFER),
                                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
  }
  for (const Material& mat : tri.materials) {
    tinygltf::Material gm;
    gm.name = mat.name;
    gm.pbrMetallicRoughness.baseColorFactor = {mat.kd.x, mat.kd.y, mat.kd.z, 1.0};
    model.materials.push_back(gm);
  }
  // One primitive per material (in order of first use), each with uint32 indices.
  tinygltf::Mesh gmesh;
  const uint32_t nf = tri.num_faces();
  std::vector<int32_t> order;
  std::vector<bool> seen(tri.materials.size() + 1, false);
  auto mat_of = [&](uint32_t f) { return tri.face_materials.empty() ? -1 : tri.face_materials[f]; };
  for (uint32_t f = 0; f < nf; ++f)
    if (!seen[size_t(mat_of(f) + 1)]) seen[size_t(mat_of(f) + 1)] = true, order.push_back(mat_of(f));
  std::vector<uint32_t> idx;
  for (int32_t mat : order) {
    idx.clear();
    for (uint32_t f = 0; f < nf; ++f)
      if (mat_of(f) == mat) idx.insert(idx.end(), tri.face_vertices.begin() + 3 * f, tri.face_vertices.begin() + 3 * f + 3);
    tinygltf::Primitive prim = proto;
    prim.material = mat;
    prim.indices = add_accessor(add_view(idx.data(), 4 * idx.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, idx.size());
    gmesh.primitives.push_back(prim);
  }
  if (gmesh.primitives.empty()) gmesh.primitives.push_back(proto);  // no faces
  model.meshes.push_back(gmesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  if (!bytes.empty()) model.buffers.push_back(std::move(buffer));
  tinygltf::TinyGLTF writer;
  std::ostringstream os;
  if (!writer.WriteGltfSceneToStream(&model, os, false, binary)) fail("glTF: writing failed");
  return os.str();
}

}  // namespace cgpipe::mesh
