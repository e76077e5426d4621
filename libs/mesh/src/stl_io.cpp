// STL (3D Systems' StereoLithography format): binary (80-byte header, uint32 count, 50 bytes
// per triangle) and ASCII (solid / facet normal / outer loop / vertex / endloop / endfacet).
// Binary is told from ASCII by size: 84 + 50 n bytes for the header's n, even when the
// header starts with "solid" (many exporters write that).
#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <bit>
#include <cstring>

#include "cgpipe/mesh/mesh_io.hpp"
#include "text_scan.hpp"

namespace cgpipe::mesh {

namespace {

bool starts_with_solid(std::string_view d) {
  size_t i = 0;
  while (i < d.size() && detail::is_space(d[i])) ++i;
  return d.substr(i, 5) == "solid";
}

IndexedMesh read_binary(std::string_view data, uint32_t n) {
  static_assert(std::endian::native == std::endian::little, "STL reader assumes little endian");
  TriangleSoup soup;
  soup.positions.resize(size_t(n) * 3);
  const char* p = data.data() + 84;
  for (uint32_t t = 0; t < n; ++t, p += 50) {
    std::memcpy(&soup.positions[3 * size_t(t)], p + 12, 36);
    for (int k = 0; k < 3; ++k) {
      const glm::vec3& q = soup.positions[3 * size_t(t) + size_t(k)];
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
        fail("STL: triangle {} has a non-finite coordinate", t);
    }
  }
  return from_soup(soup);
}

IndexedMesh read_ascii(std::string_view data) {
  detail::TokenStream ts(data);
  std::string_view tok;
  TriangleSoup soup;
  auto expect = [&](std::string_view word) {
    if (!ts.next(tok)) ts.error(fmt::format("STL: file ends, expected '{}'", word));
    if (tok != word) ts.error(fmt::format("STL: expected '{}', found '{}'", word, tok));
  };
  auto number = [&] {
    float v;
    if (!ts.next(tok)) ts.error("STL: file ends inside a number triple");
    if (!detail::parse_number(tok, v)) ts.error(fmt::format("STL: '{}' is not a number", tok));
    return v;
  };
  if (!ts.next(tok) || tok != "solid") ts.error("STL: ASCII file must begin with 'solid'");
  ts.skip_rest_of_line();  // the solid's name
  bool in_solid = true;
  while (ts.next(tok)) {
    if (tok == "solid") {
      if (in_solid) ts.error("STL: 'solid' inside a solid");
      in_solid = true;
      ts.skip_rest_of_line();
      continue;
    }
    if (tok == "endsolid") {
      if (!in_solid) ts.error("STL: 'endsolid' outside a solid");
      in_solid = false;
      ts.skip_rest_of_line();
      continue;
    }
    if (tok != "facet") ts.error(fmt::format("STL: expected 'facet' or 'endsolid', found '{}'", tok));
    if (!in_solid) ts.error("STL: facet outside a solid");
    expect("normal");
    number(), number(), number();
    expect("outer");
    expect("loop");
    for (int k = 0; k < 3; ++k) {
      expect("vertex");
      glm::vec3 q;
      q.x = number(), q.y = number(), q.z = number();
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
        ts.error("STL: vertex coordinate is not finite");
      soup.positions.push_back(q);
    }
    expect("endloop");
    expect("endfacet");
  }
  if (in_solid) ts.error("STL: missing 'endsolid'");
  return from_soup(soup);
}

glm::vec3 tri_normal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  glm::vec3 n = glm::cross(b - a, c - a);
  float l = glm::length(n);
  return l > 0 ? n / l : glm::vec3(0.0f);
}

}  // namespace

IndexedMesh read_stl(std::string_view data) {
  if (data.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    const uint64_t need = 84 + 50 * uint64_t(n);
    if (need == data.size()) return read_binary(data, n);
    if (!starts_with_solid(data)) {
      if (need > data.size())
        fail("STL: binary header claims {} triangles ({} bytes), the file has {} bytes", n, need, data.size());
      return read_binary(data, n);  // trailing bytes after the triangles are ignored
    }
  } else if (!starts_with_solid(data)) {
    fail("STL: too short for a binary STL ({} bytes) and not ASCII ('solid')", data.size());
  }
  return read_ascii(data);
}

std::string write_stl(const IndexedMesh& mesh, const WriteOptions& opt) {
  IndexedMesh tri = triangulate(mesh);
  const uint32_t n = tri.num_faces();
  std::string out;
  if (opt.binary) {
    out.assign(84 + 50 * size_t(n), '\0');
    std::string header = "cgpipe binary STL";
    std::memcpy(out.data(), header.data(), header.size());
    std::memcpy(out.data() + 80, &n, 4);
    char* p = out.data() + 84;
    for (uint32_t f = 0; f < n; ++f, p += 50) {
      const uint32_t* v = tri.face_vertices.data() + 3 * size_t(f);
      glm::vec3 q[4] = {{}, tri.positions[v[0]], tri.positions[v[1]], tri.positions[v[2]]};
      q[0] = tri_normal(q[1], q[2], q[3]);
      std::memcpy(p, q, 48);
    }
    return out;
  }
  auto app = std::back_inserter(out);
  out += "solid cgpipe\n";
  for (uint32_t f = 0; f < n; ++f) {
    const uint32_t* v = tri.face_vertices.data() + 3 * size_t(f);
    const glm::vec3 &a = tri.positions[v[0]], &b = tri.positions[v[1]], &c = tri.positions[v[2]];
    glm::vec3 nn = tri_normal(a, b, c);
    fmt::format_to(app, "facet normal {} {} {}\n outer loop\n", nn.x, nn.y, nn.z);
    for (const glm::vec3* q : {&a, &b, &c}) fmt::format_to(app, "  vertex {} {} {}\n", q->x, q->y, q->z);
    out += " endloop\nendfacet\n";
  }
  out += "endsolid cgpipe\n";
  return out;
}

}  // namespace cgpipe::mesh
