// Object File Format (Geomview's OFF, with the ST / C / N / 4 header prefixes): header,
// "nv nf ne", one vertex per line, then "n i0 .. in-1 [face color]" per face; '#' comments.
#include <fmt/format.h>

#include "cgpipe/mesh/mesh_io.hpp"
#include "text_scan.hpp"

namespace cgpipe::mesh {

using detail::parse_integer;
using detail::parse_number;
using detail::TextScanner;
using detail::Tokens;

namespace {
// The next line with content, comments removed; false at the end.
bool content_line(TextScanner& sc, std::string_view& line) {
  while (sc.next_line(line)) {
    size_t h = line.find('#');
    if (h != std::string_view::npos) line = line.substr(0, h);
    if (!Tokens(line).empty_rest()) return true;
  }
  return false;
}
}  // namespace

IndexedMesh read_off(std::string_view text) {
  TextScanner sc(text);
  std::string_view line, tok;
  if (!content_line(sc, line)) sc.error("OFF: empty file");
  bool st = false, col = false, nrm = false, four = false;
  Tokens head(line);
  head.next(tok);
  std::string_view counts_line = line;
  bool have_counts = false;
  if (tok.size() >= 3 && tok.substr(tok.size() - 3) == "OFF") {
    std::string_view pre = tok.substr(0, tok.size() - 3);
    if (pre.starts_with("ST")) st = true, pre.remove_prefix(2);
    if (pre.starts_with("C")) col = true, pre.remove_prefix(1);
    if (pre.starts_with("N")) nrm = true, pre.remove_prefix(1);
    if (pre.starts_with("4")) four = true, pre.remove_prefix(1);
    if (!pre.empty())
      sc.error(fmt::format("OFF: unknown header '{}' (nOFF and other dimensions are not 3D meshes)", tok));
    std::string_view rest_tok;
    Tokens rest(head.rest());
    if (rest.next(rest_tok)) {
      if (rest_tok == "BINARY") sc.error("OFF: binary OFF is not read (convert it to ASCII)");
      counts_line = head.rest();
      have_counts = true;
    }
  } else {
    have_counts = true;  // headerless: the first line holds the counts
  }
  if (!have_counts && !content_line(sc, counts_line)) sc.error("OFF: missing counts line");
  Tokens ct(counts_line);
  int64_t nv = -1, nf = -1, ne = 0;
  if (!ct.next(tok) || !parse_integer(tok, nv) || !ct.next(tok) || !parse_integer(tok, nf))
    sc.error("OFF: expected 'vertices faces edges' counts");
  if (ct.next(tok) && !parse_integer(tok, ne)) sc.error("OFF: bad edge count");
  if (nv < 0 || nf < 0) sc.error("OFF: negative count");
  // Every vertex and face line takes at least 2 bytes: refuse counts the file cannot hold.
  // (Compared one at a time: nv + nf overflows int64 for counts like 9223372036854775807.)
  const int64_t room = int64_t(sc.remaining() / 2 + 1);
  if (nv > room || nf > room - nv)
    sc.error(fmt::format("OFF: header claims {} vertices and {} faces, more than the {} bytes left can hold",
                         nv, nf, sc.remaining()));
  IndexedMesh m;
  m.positions.resize(size_t(nv));
  const int base = 3 + (four ? 1 : 0) + (nrm ? 3 : 0) + (st ? 2 : 0);
  if (nrm) m.normals.binding = Binding::PerVertex, m.normals.values.resize(size_t(nv));
  if (col) m.colors.binding = Binding::PerVertex, m.colors.values.resize(size_t(nv));
  if (st) m.uvs.binding = Binding::PerVertex, m.uvs.values.resize(size_t(nv));
  std::string_view toks[16];
  double vals[16];
  for (int64_t v = 0; v < nv; ++v) {
    if (!content_line(sc, line)) sc.error(fmt::format("OFF: file ends after {} of {} vertices", v, nv));
    Tokens t(line);
    int n = 0;
    while (n < 16 && t.next(toks[n])) ++n;
    int ncol = n - base;
    if (n < base || (col && ncol != 3 && ncol != 4) || (!col && ncol != 0))
      sc.error(fmt::format("OFF: vertex {} has {} values, expected {}{}", v, n, base, col ? " + 3 or 4 color" : ""));
    for (int i = 0; i < n; ++i) {
      if (!parse_number(toks[i], vals[i])) sc.error(fmt::format("OFF: '{}' is not a number", toks[i]));
      if (!std::isfinite(vals[i])) sc.error(fmt::format("OFF: value '{}' is not finite", toks[i]));
    }
    int k = 0;
    glm::vec3 p{float(vals[0]), float(vals[1]), float(vals[2])};
    k = 3;
    if (four) {
      if (vals[3] == 0) sc.error("OFF: homogeneous coordinate w = 0");
      p /= float(vals[3]);
      ++k;
    }
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      sc.error("OFF: vertex overflows float");
    m.positions[size_t(v)] = p;
    if (nrm) m.normals.values[size_t(v)] = {float(vals[k]), float(vals[k + 1]), float(vals[k + 2])}, k += 3;
    if (col) {
      // Integer colors are 0..255, floats 0..1 (alpha, if any, is dropped).
      bool ints = true;
      for (int i = k; i < k + ncol; ++i)
        if (toks[i].find_first_of(".eE") != std::string_view::npos) ints = false;
      float s = ints ? 1.0f / 255.0f : 1.0f;
      m.colors.values[size_t(v)] = {float(vals[k]) * s, float(vals[k + 1]) * s, float(vals[k + 2]) * s};
      k += ncol;
    }
    if (st) m.uvs.values[size_t(v)] = {float(vals[k]), float(vals[k + 1])};
  }
  m.face_offsets.reserve(size_t(nf) + 1);
  for (int64_t f = 0; f < nf; ++f) {
    if (!content_line(sc, line)) sc.error(fmt::format("OFF: file ends after {} of {} faces", f, nf));
    Tokens t(line);
    int64_t n;
    if (!t.next(tok) || !parse_integer(tok, n)) sc.error("OFF: face must start with its vertex count");
    if (n < 3) sc.error(fmt::format("OFF: face with {} vertices (at least 3 needed)", n));
    if (n > int64_t(line.size())) sc.error(fmt::format("OFF: face claims {} vertices", n));
    for (int64_t i = 0; i < n; ++i) {
      int64_t idx;
      if (!t.next(tok)) sc.error(fmt::format("OFF: face has fewer than {} indices", n));
      if (!parse_integer(tok, idx)) sc.error(fmt::format("OFF: bad index '{}'", tok));
      if (idx < 0 || idx >= nv) sc.error(fmt::format("OFF: vertex index {} out of range (0..{})", idx, nv - 1));
      m.face_vertices.push_back(uint32_t(idx));
    }
    // Anything after the indices is a face color: not kept.
    m.face_offsets.push_back(uint32_t(m.face_vertices.size()));
  }
  return m;
}

std::string write_off(const IndexedMesh& in) {
  IndexedMesh split;
  const IndexedMesh* mp = &in;
  if (in.normals.binding == Binding::PerCorner || in.uvs.binding == Binding::PerCorner ||
      in.colors.binding == Binding::PerCorner) {
    split = split_attribute_seams(in);
    mp = &split;
  }
  const IndexedMesh& m = *mp;
  std::string out;
  auto app = std::back_inserter(out);
  const bool st = m.uvs.present(), col = m.colors.present(), nrm = m.normals.present();
  fmt::format_to(app, "{}{}{}OFF\n{} {} 0\n", st ? "ST" : "", col ? "C" : "", nrm ? "N" : "",
                 m.num_vertices(), m.num_faces());
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    const glm::vec3& p = m.positions[v];
    fmt::format_to(app, "{} {} {}", p.x, p.y, p.z);
    if (nrm) {
      const glm::vec3& n = m.normals.values[v];
      fmt::format_to(app, " {} {} {}", n.x, n.y, n.z);
    }
    if (col) {
      const glm::vec3& c = m.colors.values[v];
      // Always with a decimal point, so readers take them as 0..1 floats.
      fmt::format_to(app, " {:#} {:#} {:#} 1.0", c.x, c.y, c.z);
    }
    if (st) fmt::format_to(app, " {} {}", m.uvs.values[v].x, m.uvs.values[v].y);
    out += '\n';
  }
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    fmt::format_to(app, "{}", m.face_offsets[f + 1] - m.face_offsets[f]);
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c)
      fmt::format_to(app, " {}", m.face_vertices[c]);
    out += '\n';
  }
  return out;
}

}  // namespace cgpipe::mesh
