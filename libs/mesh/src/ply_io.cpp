// Stanford PLY (Greg Turk, "The PLY Polygon File Format", 1994): ASCII and binary little /
// big endian bodies; every element and property of the header is read or skipped, lists
// with any count and item type; both type-name families (char/uchar/... and int8/uint8/...).
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstring>

#include "cgpipe/mesh/mesh_io.hpp"
#include "text_scan.hpp"

namespace cgpipe::mesh {

using detail::parse_integer;
using detail::parse_number;
using detail::Tokens;

namespace {

enum class PType : uint8_t { I8, U8, I16, U16, I32, U32, F32, F64 };
constexpr int kSize[] = {1, 1, 2, 2, 4, 4, 4, 8};
constexpr double kColorScale[] = {1 / 127.0, 1 / 255.0, 1 / 32767.0, 1 / 65535.0,
                                  1 / 2147483647.0, 1 / 4294967295.0, 1, 1};

bool parse_type(std::string_view s, PType& t) {
  struct Name {
    const char* a;
    const char* b;
    PType t;
  };
  static constexpr Name kNames[] = {{"char", "int8", PType::I8},      {"uchar", "uint8", PType::U8},
                                    {"short", "int16", PType::I16},   {"ushort", "uint16", PType::U16},
                                    {"int", "int32", PType::I32},     {"uint", "uint32", PType::U32},
                                    {"float", "float32", PType::F32}, {"double", "float64", PType::F64}};
  for (const Name& n : kNames)
    if (s == n.a || s == n.b) {
      t = n.t;
      return true;
    }
  return false;
}

// Where a vertex / face property goes.
enum class Slot : uint8_t { None, X, Y, Z, NX, NY, NZ, R, G, B, U, V, Indices, TexCoords };

struct Property {
  std::string name;
  PType type = PType::F32;
  bool list = false;
  PType count_type = PType::U8;
  Slot slot = Slot::None;
};

struct Element {
  std::string name;
  int64_t count = 0;
  std::vector<Property> props;
  int line = 0;
};

enum class Body { Ascii, BinaryLE, BinaryBE };

template <class T>
T load(const uint8_t* p, bool swap) {
  T v;
  if (!swap) {
    std::memcpy(&v, p, sizeof(T));
  } else {
    uint8_t b[sizeof(T)];
    for (size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}

double load_value(const uint8_t* p, PType t, bool swap) {
  switch (t) {
    case PType::I8: return double(int8_t(p[0]));
    case PType::U8: return double(p[0]);
    case PType::I16: return double(load<int16_t>(p, swap));
    case PType::U16: return double(load<uint16_t>(p, swap));
    case PType::I32: return double(load<int32_t>(p, swap));
    case PType::U32: return double(load<uint32_t>(p, swap));
    case PType::F32: return double(load<float>(p, swap));
    case PType::F64: return load<double>(p, swap);
  }
  return 0;
}

bool is_integer_type(PType t) { return t != PType::F32 && t != PType::F64; }

Slot vertex_slot(std::string_view n) {
  if (n == "x") return Slot::X;
  if (n == "y") return Slot::Y;
  if (n == "z") return Slot::Z;
  if (n == "nx") return Slot::NX;
  if (n == "ny") return Slot::NY;
  if (n == "nz") return Slot::NZ;
  if (n == "red" || n == "r" || n == "diffuse_red") return Slot::R;
  if (n == "green" || n == "g" || n == "diffuse_green") return Slot::G;
  if (n == "blue" || n == "b" || n == "diffuse_blue") return Slot::B;
  if (n == "u" || n == "s" || n == "texture_u" || n == "texture_s") return Slot::U;
  if (n == "v" || n == "t" || n == "texture_v" || n == "texture_t") return Slot::V;
  return Slot::None;
}

// Receives values by slot; shared by the ASCII and binary bodies.
struct Builder {
  IndexedMesh& m;
  int64_t nv;
  bool has_n = false, has_c = false, has_uv = false, has_tc = false;
  std::vector<glm::vec2> tc;  // per-corner texcoords from a face "texcoord" list
  float vals[12] = {};

  void vertex_value(Slot s, double v, PType t) {
    int i = int(s) - int(Slot::X);
    if (s >= Slot::R && s <= Slot::B && is_integer_type(t)) v *= kColorScale[int(t)];
    vals[i] = float(v);
  }
  void finish_vertex(int64_t i) {
    m.positions[size_t(i)] = {vals[0], vals[1], vals[2]};
    if (has_n) m.normals.values[size_t(i)] = {vals[3], vals[4], vals[5]};
    if (has_c) m.colors.values[size_t(i)] = {vals[6], vals[7], vals[8]};
    if (has_uv) m.uvs.values[size_t(i)] = {vals[9], vals[10]};
  }
};

[[noreturn]] void fail_line(int line, std::string msg) { throw Error(std::move(msg), {}, line); }

void check_finite_vertex(const glm::vec3& p, int64_t i, int line) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
    fail_line(line, fmt::format("PLY: vertex {} has a non-finite coordinate", i));
}

}  // namespace

IndexedMesh read_ply(std::string_view data) {
  // ---- header ----
  detail::TextScanner sc(data);
  std::string_view line, tok;
  if (!sc.next_line(line) || line != "ply") sc.error("PLY: file must begin with 'ply'");
  Body body = Body::Ascii;
  bool have_format = false;
  std::vector<Element> elems;
  for (;;) {
    if (!sc.next_line(line)) sc.error("PLY: header without end_header");
    Tokens t(line);
    if (!t.next(tok)) continue;
    if (tok == "end_header") break;
    if (tok == "comment" || tok == "obj_info") continue;
    if (tok == "format") {
      std::string_view f, ver;
      if (!t.next(f) || !t.next(ver)) sc.error("PLY: format line needs a type and version");
      if (f == "ascii") body = Body::Ascii;
      else if (f == "binary_little_endian") body = Body::BinaryLE;
      else if (f == "binary_big_endian") body = Body::BinaryBE;
      else sc.error(fmt::format("PLY: unknown format '{}'", f));
      if (ver != "1.0") sc.error(fmt::format("PLY: unknown version '{}'", ver));
      have_format = true;
    } else if (tok == "element") {
      Element e;
      std::string_view name, cnt;
      if (!t.next(name) || !t.next(cnt) || !parse_integer(cnt, e.count) || e.count < 0)
        sc.error("PLY: element line needs a name and a count");
      e.name = std::string(name);
      e.line = sc.line();
      elems.push_back(std::move(e));
    } else if (tok == "property") {
      if (elems.empty()) sc.error("PLY: property before any element");
      Property p;
      std::string_view ty, name;
      if (!t.next(ty)) sc.error("PLY: property needs a type");
      if (ty == "list") {
        std::string_view ct, it;
        if (!t.next(ct) || !t.next(it) || !parse_type(ct, p.count_type) || !parse_type(it, p.type))
          sc.error("PLY: list property needs count and item types");
        if (!is_integer_type(p.count_type)) sc.error("PLY: list count type must be an integer type");
        p.list = true;
      } else if (!parse_type(ty, p.type)) {
        sc.error(fmt::format("PLY: unknown property type '{}'", ty));
      }
      if (!t.next(name)) sc.error("PLY: property needs a name");
      p.name = std::string(name);
      elems.back().props.push_back(std::move(p));
    } else {
      sc.error(fmt::format("PLY: unknown header keyword '{}'", tok));
    }
  }
  if (!have_format) sc.error("PLY: missing format line");
  const size_t body_start = sc.position() > data.size() ? data.size() : sc.position();
  const size_t body_bytes = data.size() - body_start;

  // ---- map properties ----
  IndexedMesh m;
  int64_t nv = 0;
  const Element* vert = nullptr;
  Builder b{m, 0};
  for (Element& e : elems) {
    if (e.name == "vertex") {
      if (vert) fail_line(e.line, "PLY: two vertex elements");
      vert = &e;
      nv = e.count;
      bool xyz[3] = {false, false, false};
      for (Property& p : e.props) {
        if (p.list) continue;
        p.slot = vertex_slot(p.name);
        if (p.slot >= Slot::X && p.slot <= Slot::Z) xyz[int(p.slot) - int(Slot::X)] = true;
        if (p.slot >= Slot::NX && p.slot <= Slot::NZ) b.has_n = true;
        if (p.slot >= Slot::R && p.slot <= Slot::B) b.has_c = true;
        if (p.slot == Slot::U || p.slot == Slot::V) b.has_uv = true;
      }
      if (!xyz[0] || !xyz[1] || !xyz[2]) fail_line(e.line, "PLY: vertex element needs x, y and z");
    } else if (e.name == "face") {
      for (Property& p : e.props) {
        if (p.list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
          if (!is_integer_type(p.type)) fail_line(e.line, "PLY: vertex indices must be integers");
          p.slot = Slot::Indices;
        } else if (p.list && p.name == "texcoord") {
          p.slot = Slot::TexCoords;
          b.has_tc = true;
        }
      }
    }
  }
  b.nv = nv;
  // Never allocate more than the body can hold: an element takes at least its fixed bytes
  // (binary) or 2 characters per value (ASCII).
  size_t total_min = 0;
  for (const Element& e : elems) {
    size_t per = 0;
    for (const Property& p : e.props)
      per += body == Body::Ascii ? 2 : size_t(p.list ? kSize[int(p.count_type)] : kSize[int(p.type)]);
    if (per > 0 && size_t(e.count) > (body_bytes + 1) / per)
      fail_line(e.line, fmt::format("PLY: header claims {} {} elements, more than the {} bytes of data can hold",
                                    e.count, e.name, body_bytes));
    total_min += per * size_t(e.count);
    if (total_min > body_bytes + 1)
      fail_line(e.line, fmt::format("PLY: header claims more elements than the {} bytes of data can hold", body_bytes));
  }
  if (nv >= int64_t(kInvalidIndex)) fail_line(vert->line, "PLY: too many vertices");
  m.positions.resize(size_t(nv));
  if (b.has_n) m.normals.binding = Binding::PerVertex, m.normals.values.resize(size_t(nv));
  if (b.has_c) m.colors.binding = Binding::PerVertex, m.colors.values.resize(size_t(nv));
  if (b.has_uv) m.uvs.binding = Binding::PerVertex, m.uvs.values.resize(size_t(nv));

  auto add_index = [&](double v, int64_t f, int at) {
    if (!(v >= 0 && v < double(nv)))
      fail_line(at, fmt::format("PLY: face {} has vertex index {} out of range (0..{})", f, v, nv - 1));
    m.face_vertices.push_back(uint32_t(v));
  };
  auto end_face = [&](int64_t f, int at) {
    size_t n = m.face_vertices.size() - m.face_offsets.back();
    if (n < 3) fail_line(at, fmt::format("PLY: face {} has {} vertices (at least 3 needed)", f, n));
    if (b.has_tc && b.tc.size() != m.face_vertices.size())
      fail_line(at, fmt::format("PLY: face {} has {} texcoords for {} corners", f,
                                  b.tc.size() - (m.face_offsets.back()), n));
    m.face_offsets.push_back(uint32_t(m.face_vertices.size()));
  };

  if (body == Body::Ascii) {
    detail::TextScanner body_sc(data.substr(body_start));
    int line_base = sc.line();
    std::string_view bl;
    Tokens t("");
    auto next_tok = [&](std::string_view& out) -> bool {
      while (!t.next(out)) {
        if (!body_sc.next_line(bl)) return false;
        t = Tokens(bl);
      }
      return true;
    };
    auto cur_line = [&] { return line_base + body_sc.line(); };
    auto value = [&](const char* what) {
      std::string_view s;
      if (!next_tok(s)) fail_line(cur_line(), fmt::format("PLY: file ends inside {}", what));
      double d;
      if (!parse_number(s, d)) fail_line(cur_line(), fmt::format("PLY: '{}' is not a number", s));
      return d;
    };
    for (const Element& e : elems) {
      const bool is_v = &e == vert, is_f = e.name == "face";
      if (e.props.empty()) continue;  // nothing to read, whatever the count
      for (int64_t i = 0; i < e.count; ++i) {
        for (const Property& p : e.props) {
          if (!p.list) {
            double d = value(e.name.c_str());
            if (is_v && p.slot != Slot::None) b.vertex_value(p.slot, d, p.type);
            continue;
          }
          double cnt = value(e.name.c_str());
          if (!(cnt >= 0) || cnt != std::floor(cnt) || cnt > double(body_bytes))
            fail_line(cur_line(), fmt::format("PLY: bad list count {}", cnt));
          for (int64_t k = 0; k < int64_t(cnt); ++k) {
            double d = value(e.name.c_str());
            if (is_f && p.slot == Slot::Indices) {
              if (d != std::floor(d)) fail_line(cur_line(), "PLY: vertex index is not an integer");
              add_index(d, i, cur_line());
            } else if (is_f && p.slot == Slot::TexCoords) {
              if (k % 2 == 0) b.tc.push_back({float(d), 0.0f});
              else b.tc.back().y = float(d);
            }
          }
        }
        if (is_v) {
          b.finish_vertex(i);
          check_finite_vertex(m.positions[size_t(i)], i, cur_line());
        }
        if (is_f) end_face(i, cur_line());
      }
    }
  } else {
    const bool swap = (body == Body::BinaryBE) != (std::endian::native == std::endian::big);
    const uint8_t* p = reinterpret_cast<const uint8_t*>(data.data()) + body_start;
    const uint8_t* end = reinterpret_cast<const uint8_t*>(data.data()) + data.size();
    for (const Element& e : elems) {
      const bool is_v = &e == vert, is_f = e.name == "face";
      bool fixed = true;
      size_t rec = 0;
      for (const Property& q : e.props) {
        if (q.list) fixed = false;
        rec += size_t(kSize[int(q.type)]);
      }
      if (fixed && !is_v) {  // skipped in one step
        if (size_t(end - p) / (rec ? rec : 1) < size_t(e.count))
          fail_line(0, fmt::format("PLY: file ends inside element '{}'", e.name));
        p += rec * size_t(e.count);
        continue;
      }
      if (is_f) {
        m.face_vertices.reserve(size_t(e.count) * 3 <= size_t(end - p) ? size_t(e.count) * 3 : 0);
        m.face_offsets.reserve(size_t(e.count) + 1);
      }
      for (int64_t i = 0; i < e.count; ++i) {
        for (const Property& q : e.props) {
          if (!q.list) {
            if (end - p < kSize[int(q.type)])
              fail_line(0, fmt::format("PLY: file ends inside {} {}", e.name, i));
            if (is_v && q.slot != Slot::None) b.vertex_value(q.slot, load_value(p, q.type, swap), q.type);
            p += kSize[int(q.type)];
            continue;
          }
          const int cs = kSize[int(q.count_type)], is = kSize[int(q.type)];
          if (end - p < cs) fail_line(0, fmt::format("PLY: file ends inside {} {}", e.name, i));
          double cnt = load_value(p, q.count_type, swap);
          p += cs;
          if (cnt < 0 || cnt * is > double(end - p))
            fail_line(0, fmt::format("PLY: {} {} has a list of {} items, beyond the end of the file", e.name, i, cnt));
          const int64_t n = int64_t(cnt);
          if (is_f && q.slot == Slot::Indices) {
            if (!swap && (q.type == PType::I32 || q.type == PType::U32)) {
              for (int64_t k = 0; k < n; ++k) {
                uint32_t u;
                std::memcpy(&u, p + 4 * k, 4);
                if (u >= uint64_t(nv))
                  fail_line(0, fmt::format("PLY: face {} has vertex index {} out of range (0..{})", i,
                                           q.type == PType::I32 ? int64_t(int32_t(u)) : int64_t(u), nv - 1));
                m.face_vertices.push_back(u);
              }
            } else {
              for (int64_t k = 0; k < n; ++k) add_index(load_value(p + is * k, q.type, swap), i, 0);
            }
          } else if (is_f && q.slot == Slot::TexCoords) {
            for (int64_t k = 0; k < n; ++k) {
              float d = float(load_value(p + is * k, q.type, swap));
              if (k % 2 == 0) b.tc.push_back({d, 0.0f});
              else b.tc.back().y = d;
            }
          }
          p += size_t(n) * size_t(is);
        }
        if (is_v) {
          b.finish_vertex(i);
          check_finite_vertex(m.positions[size_t(i)], i, 0);
        }
        if (is_f) end_face(i, 0);
      }
    }
  }
  if (b.has_tc && !b.tc.empty()) {
    m.uvs.binding = Binding::PerCorner;
    m.uvs.values = std::move(b.tc);
    m.uvs.indices.resize(m.uvs.values.size());
    for (uint32_t c = 0; c < m.uvs.indices.size(); ++c) m.uvs.indices[c] = c;
  }
  return m;
}

std::string write_ply(const IndexedMesh& in, const WriteOptions& opt) {
  IndexedMesh split;
  const IndexedMesh* mp = &in;
  if (in.normals.binding == Binding::PerCorner || in.uvs.binding == Binding::PerCorner ||
      in.colors.binding == Binding::PerCorner) {
    split = split_attribute_seams(in);
    mp = &split;
  }
  const IndexedMesh& m = *mp;
  const bool nrm = m.normals.present(), col = m.colors.present(), uv = m.uvs.present();
  uint32_t max_face = 0;
  for (uint32_t f = 0; f < m.num_faces(); ++f) max_face = std::max(max_face, m.face_offsets[f + 1] - m.face_offsets[f]);
  const bool big_faces = max_face > 255;
  std::string out;
  auto app = std::back_inserter(out);
  fmt::format_to(app, "ply\nformat {} 1.0\ncomment cgpipe\nelement vertex {}\n",
                 opt.binary ? "binary_little_endian" : "ascii", m.num_vertices());
  out += "property float x\nproperty float y\nproperty float z\n";
  if (nrm) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (col) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (uv) out += "property float u\nproperty float v\n";
  fmt::format_to(app, "element face {}\nproperty list {} int vertex_indices\nend_header\n",
                 m.num_faces(), big_faces ? "uint" : "uchar");
  auto c8 = [](float c) {
    float v = std::clamp(c, 0.0f, 1.0f) * 255.0f + 0.5f;
    return uint8_t(v);
  };
  if (opt.binary) {
    static_assert(std::endian::native == std::endian::little, "writer assumes a little-endian host");
    size_t vsize = 12 + (nrm ? 12 : 0) + (col ? 3 : 0) + (uv ? 8 : 0);
    size_t start = out.size();
    out.resize(start + vsize * m.num_vertices() + size_t(m.num_faces()) * (big_faces ? 4 : 1) +
               size_t(m.num_corners()) * 4);
    char* p = out.data() + start;
    for (uint32_t v = 0; v < m.num_vertices(); ++v) {
      std::memcpy(p, &m.positions[v], 12), p += 12;
      if (nrm) std::memcpy(p, &m.normals.values[v], 12), p += 12;
      if (col)
        for (int k = 0; k < 3; ++k) *p++ = char(c8(m.colors.values[v][k]));
      if (uv) std::memcpy(p, &m.uvs.values[v], 8), p += 8;
    }
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
      uint32_t n = m.face_offsets[f + 1] - m.face_offsets[f];
      if (big_faces) std::memcpy(p, &n, 4), p += 4;
      else *p++ = char(uint8_t(n));
      std::memcpy(p, m.face_vertices.data() + m.face_offsets[f], 4 * size_t(n));
      p += 4 * size_t(n);
    }
    return out;
  }
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    const glm::vec3& q = m.positions[v];
    fmt::format_to(app, "{} {} {}", q.x, q.y, q.z);
    if (nrm) fmt::format_to(app, " {} {} {}", m.normals.values[v].x, m.normals.values[v].y, m.normals.values[v].z);
    if (col)
      fmt::format_to(app, " {} {} {}", c8(m.colors.values[v].x), c8(m.colors.values[v].y), c8(m.colors.values[v].z));
    if (uv) fmt::format_to(app, " {} {}", m.uvs.values[v].x, m.uvs.values[v].y);
    out += '\n';
  }
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    fmt::format_to(app, "{}", m.face_offsets[f + 1] - m.face_offsets[f]);
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) fmt::format_to(app, " {}", m.face_vertices[c]);
    out += '\n';
  }
  return out;
}

}  // namespace cgpipe::mesh
