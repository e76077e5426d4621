// Wavefront OBJ (Wavefront "Advanced Visualizer" appendix B1) and MTL.
// The OBJ geometry parser is ours: it reports the line of every error (tinyobjloader only
// warns about out-of-range indices, after the fact) and keeps polygons and the separate
// v/vt/vn index streams as they are. MTL files are parsed by tinyobjloader's LoadMtl.
#include <fmt/format.h>
#include <tiny_obj_loader.h>

#include <map>
#include <sstream>
#include <unordered_map>

#include "cgpipe/core/file.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "text_scan.hpp"

namespace cgpipe::mesh {

using detail::parse_integer;
using detail::parse_number;
using detail::TextScanner;
using detail::Tokens;

namespace {

void apply_mtl(const std::string& mtl_text, IndexedMesh& m,
               std::unordered_map<std::string, int32_t>& by_name) {
  std::map<std::string, int> map;
  std::vector<tinyobj::material_t> mats;
  std::string warn, err;
  std::istringstream in(mtl_text);
  tinyobj::LoadMtl(&map, &mats, &in, &warn, &err);
  for (const auto& t : mats) {
    auto it = by_name.find(t.name);
    int32_t id;
    if (it == by_name.end()) {
      id = int32_t(m.materials.size());
      by_name.emplace(t.name, id);
      m.materials.push_back({});
      m.materials.back().name = t.name;
    } else {
      id = it->second;
    }
    Material& mat = m.materials[size_t(id)];
    mat.ka = {t.ambient[0], t.ambient[1], t.ambient[2]};
    mat.kd = {t.diffuse[0], t.diffuse[1], t.diffuse[2]};
    mat.ks = {t.specular[0], t.specular[1], t.specular[2]};
    mat.shininess = float(t.shininess);
    mat.kd_map = t.diffuse_texname;
  }
}

struct ForwardRef {
  int64_t index;  // 0-based, into the stream of `kind`
  int kind;       // 0 v, 1 vt, 2 vn
  int line;
};

}  // namespace

IndexedMesh read_obj(std::string_view text, const ObjReadOptions& opt) {
  IndexedMesh m;
  std::vector<glm::vec2> vt;
  std::vector<glm::vec3> vn, vc;
  std::vector<uint32_t> uv_idx, n_idx;
  bool any_uv = false, any_n = false, all_colors = true;
  uint32_t uv_default = kInvalidIndex, n_default = kInvalidIndex;
  std::unordered_map<std::string, int32_t> mat_by_name;
  int32_t cur_mat = -1;
  bool any_mat = false;
  std::vector<std::string> mtllibs;
  std::vector<ForwardRef> forward;

  TextScanner sc(text);
  std::string_view line, tok;
  auto number = [&](Tokens& t, float& out, const char* what) {
    if (!t.next(tok)) sc.error(fmt::format("{}: missing coordinate", what));
    if (!parse_number(tok, out)) sc.error(fmt::format("{}: '{}' is not a number", what, tok));
    if (!std::isfinite(out)) sc.error(fmt::format("{}: coordinate '{}' is not finite", what, tok));
  };
  // Resolves an OBJ index (1-based, or negative = relative to the end so far).
  auto resolve = [&](std::string_view s, size_t count, int kind) -> uint32_t {
    int64_t i;
    if (!parse_integer(s, i)) sc.error(fmt::format("face: bad index '{}'", s));
    if (i == 0) sc.error("face: index 0 (OBJ indices start at 1)");
    if (i < 0) {
      if (-i > int64_t(count)) sc.error(fmt::format("face: relative index {} before the first element", i));
      return uint32_t(int64_t(count) + i);
    }
    if (i > int64_t(kInvalidIndex - 1)) sc.error(fmt::format("face: index {} out of range", i));
    if (i > int64_t(count)) forward.push_back({i - 1, kind, sc.line()});
    return uint32_t(i - 1);
  };

  while (sc.next_line(line)) {
    Tokens t(line);
    if (!t.next(tok) || tok[0] == '#') continue;
    if (tok == "v") {
      glm::vec3 p;
      number(t, p.x, "v");
      number(t, p.y, "v");
      number(t, p.z, "v");
      std::string_view extra[4];
      int n_extra = 0;
      while (n_extra < 4 && t.next(extra[n_extra])) ++n_extra;
      if (n_extra >= 3) {
        // "v x y z r g b" (common extension); "v x y z w r g b" is not a thing we can tell.
        glm::vec3 c;
        if (!parse_number(extra[0], c.x) || !parse_number(extra[1], c.y) || !parse_number(extra[2], c.z))
          sc.error("v: bad color");
        vc.push_back(c);
      } else {
        all_colors = false;
      }
      m.positions.push_back(p);
    } else if (tok == "vt") {
      glm::vec2 uv{0.0f};
      number(t, uv.x, "vt");
      if (!t.empty_rest()) number(t, uv.y, "vt");
      vt.push_back(uv);
    } else if (tok == "vn") {
      glm::vec3 n;
      number(t, n.x, "vn");
      number(t, n.y, "vn");
      number(t, n.z, "vn");
      vn.push_back(n);
    } else if (tok == "f" || tok == "fo") {
      size_t start = m.face_vertices.size();
      while (t.next(tok)) {
        size_t s1 = tok.find('/');
        std::string_view sv = tok.substr(0, s1), st, sn;
        if (s1 != std::string_view::npos) {
          std::string_view r = tok.substr(s1 + 1);
          size_t s2 = r.find('/');
          st = r.substr(0, s2);
          if (s2 != std::string_view::npos) sn = r.substr(s2 + 1);
        }
        m.face_vertices.push_back(resolve(sv, m.positions.size(), 0));
        uint32_t ti = kInvalidIndex, ni = kInvalidIndex;
        if (!st.empty()) ti = resolve(st, vt.size(), 1), any_uv = true;
        if (!sn.empty()) ni = resolve(sn, vn.size(), 2), any_n = true;
        uv_idx.push_back(ti);
        n_idx.push_back(ni);
      }
      size_t n = m.face_vertices.size() - start;
      if (n < 3) sc.error(fmt::format("face with {} vertices (at least 3 needed)", n));
      m.face_offsets.push_back(uint32_t(m.face_vertices.size()));
      m.face_materials.push_back(cur_mat);
      if (m.face_vertices.size() >= kInvalidIndex) sc.error("too many face corners");
    } else if (tok == "usemtl") {
      std::string_view r = t.rest();
      while (!r.empty() && detail::is_space(r.front())) r.remove_prefix(1);
      while (!r.empty() && detail::is_space(r.back())) r.remove_suffix(1);
      std::string name(r);
      auto it = mat_by_name.find(name);
      if (it == mat_by_name.end()) {
        cur_mat = int32_t(m.materials.size());
        mat_by_name.emplace(name, cur_mat);
        m.materials.push_back({});
        m.materials.back().name = name;
      } else {
        cur_mat = it->second;
      }
      any_mat = true;
    } else if (tok == "mtllib") {
      while (t.next(tok)) mtllibs.emplace_back(tok);
    }
    // g, o, s, l (polylines), p (points), curves and surfaces carry no polygons: skipped.
  }
  for (const ForwardRef& r : forward) {
    size_t count = r.kind == 0 ? m.positions.size() : r.kind == 1 ? vt.size() : vn.size();
    if (size_t(r.index) >= count)
      throw Error(fmt::format("face: {} index {} out of range (there are {})",
                              r.kind == 0 ? "vertex" : r.kind == 1 ? "texture" : "normal",
                              r.index + 1, count),
                  {}, r.line);
  }
  if (!any_mat) m.face_materials.clear();
  if (all_colors && !m.positions.empty()) {
    m.colors.binding = Binding::PerVertex;
    m.colors.values = std::move(vc);
  }
  auto finish = [&](auto& attr, auto& pool, std::vector<uint32_t>& idx, uint32_t& def) {
    for (uint32_t& i : idx)
      if (i == kInvalidIndex) {
        if (def == kInvalidIndex) {
          def = uint32_t(pool.size());
          pool.push_back({});
        }
        i = def;
      }
    attr.binding = Binding::PerCorner;
    attr.values = std::move(pool);
    attr.indices = std::move(idx);
  };
  if (any_uv) finish(m.uvs, vt, uv_idx, uv_default);
  if (any_n) finish(m.normals, vn, n_idx, n_default);
  if (!opt.mtl_text.empty()) {
    apply_mtl(opt.mtl_text, m, mat_by_name);
  } else if (!opt.base_dir.empty()) {
    for (const std::string& lib : mtllibs) {
      std::string path = opt.base_dir + "/" + lib;
      std::string mtl;
      try {
        mtl = read_file(path, size_t(64) << 20);
      } catch (const Error&) {
        continue;  // a missing MTL leaves the materials at their defaults, like most viewers
      }
      apply_mtl(mtl, m, mat_by_name);
    }
  }
  simplify_attribute_bindings(m);
  return m;
}

namespace {
void append_vec(std::string& out, const char* key, const float* v, int n) {
  out += key;
  for (int i = 0; i < n; ++i) fmt::format_to(std::back_inserter(out), " {}", v[i]);
  out += '\n';
}
}  // namespace

std::string write_obj(const IndexedMesh& in, const std::string& mtl_name) {
  // Per-corner colors have no OBJ form: split those vertices.
  IndexedMesh split;
  const IndexedMesh* mp = &in;
  if (in.colors.binding == Binding::PerCorner) {
    split = split_attribute_seams(in);
    mp = &split;
  }
  const IndexedMesh& m = *mp;
  std::string out;
  out.reserve(size_t(m.num_vertices()) * 40 + size_t(m.num_corners()) * 12);
  out += "# cgpipe\n";
  if (!m.materials.empty() && !mtl_name.empty()) out += fmt::format("mtllib {}\n", mtl_name);
  const bool vcol = m.colors.binding == Binding::PerVertex;
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    float buf[6] = {m.positions[v].x, m.positions[v].y, m.positions[v].z, 0, 0, 0};
    if (vcol) buf[3] = m.colors.values[v].x, buf[4] = m.colors.values[v].y, buf[5] = m.colors.values[v].z;
    append_vec(out, "v", buf, vcol ? 6 : 3);
  }
  for (const glm::vec2& t : m.uvs.values) append_vec(out, "vt", &t.x, 2);
  for (const glm::vec3& n : m.normals.values) append_vec(out, "vn", &n.x, 3);
  int32_t cur = -1;
  const bool mats = !m.face_materials.empty();
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    if (mats && m.face_materials[f] != cur && m.face_materials[f] >= 0) {
      cur = m.face_materials[f];
      out += fmt::format("usemtl {}\n", m.materials[size_t(cur)].name);
    }
    out += 'f';
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
      uint32_t v = m.face_vertices[c];
      fmt::format_to(std::back_inserter(out), " {}", v + 1);
      if (m.uvs.present() || m.normals.present()) {
        out += '/';
        if (m.uvs.present()) fmt::format_to(std::back_inserter(out), "{}", m.uvs.binding == Binding::PerVertex ? v + 1 : m.uvs.indices[c] + 1);
        if (m.normals.present())
          fmt::format_to(std::back_inserter(out), "/{}", m.normals.binding == Binding::PerVertex ? v + 1 : m.normals.indices[c] + 1);
      }
    }
    out += '\n';
  }
  return out;
}

std::string write_mtl(const IndexedMesh& m) {
  std::string out = "# cgpipe\n";
  for (const Material& mat : m.materials) {
    out += fmt::format("newmtl {}\nKa {} {} {}\nKd {} {} {}\nKs {} {} {}\nNs {}\n", mat.name,
                       mat.ka.x, mat.ka.y, mat.ka.z, mat.kd.x, mat.kd.y, mat.kd.z, mat.ks.x,
                       mat.ks.y, mat.ks.z, mat.shininess);
    if (!mat.kd_map.empty()) out += fmt::format("map_Kd {}\n", mat.kd_map);
    out += '\n';
  }
  return out;
}

}  // namespace cgpipe::mesh
