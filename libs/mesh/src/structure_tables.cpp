// Aligned plain-text tables: every column as wide as its widest cell, numbers right-aligned.
#include "cgpipe/mesh/structure_tables.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace cgpipe::mesh {

namespace {

class Table {
 public:
  Table(std::string title, std::vector<std::string> header)
      : title_(std::move(title)), rows_{std::move(header)} {}
  void row(std::vector<std::string> r) { rows_.push_back(std::move(r)); }
  void append_to(std::string& out) const {
    std::vector<size_t> w(rows_[0].size(), 0);
    for (auto& r : rows_)
      for (size_t i = 0; i < r.size(); ++i) w[i] = std::max(w[i], r[i].size());
    out += title_ + "\n";
    for (size_t k = 0; k < rows_.size(); ++k) {
      std::string line;
      for (size_t i = 0; i < rows_[k].size(); ++i) {
        if (i) line += "  ";
        line += fmt::format("{:>{}}", rows_[k][i], w[i]);
      }
      out += line + "\n";
      if (k == 0) {
        size_t total = 0;
        for (size_t x : w) total += x;
        out += std::string(total + 2 * (w.size() - 1), '-') + "\n";
      }
    }
    out += "\n";
  }

 private:
  std::string title_;
  std::vector<std::vector<std::string>> rows_;
};

std::string name(char prefix, uint32_t i) {
  return i == kInvalidIndex ? "-" : fmt::format("{}{}", prefix, i);
}
std::string coord(float x) { return fmt::format("{:g}", x); }
std::vector<std::string> position_cells(char prefix, uint32_t v, const glm::vec3& p) {
  return {name(prefix, v), coord(p.x), coord(p.y), coord(p.z)};
}

}  // namespace

std::string indexed_tables(const IndexedMesh& m) {
  std::string out;
  Table vt("vertex table", {"vertex", "x", "y", "z"});
  for (uint32_t v = 0; v < m.num_vertices(); ++v) vt.row(position_cells('v', v, m.positions[v]));
  vt.append_to(out);
  Table ft("face table", {"face", "vertices"});
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    std::string list;
    for (uint32_t v : m.face(FaceHandle(f))) list += (list.empty() ? "" : " ") + name('v', v);
    ft.row({name('f', f), list});
  }
  ft.append_to(out);
  return out;
}

std::string triangle_neighbor_tables(const TriangleNeighborMesh& m) {
  std::string out;
  Table vt("vertex table", {"vertex", "x", "y", "z", "triangle"});
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    auto r = position_cells('v', v, m.positions[v]);
    r.push_back(name('t', m.vertex_triangle[v]));
    vt.row(r);
  }
  vt.append_to(out);
  Table tt("triangle table (neighbour i lies across the edge opposite vertex i)",
           {"triangle", "vertex 0", "vertex 1", "vertex 2", "neighbor 0", "neighbor 1",
            "neighbor 2"});
  for (uint32_t t = 0; t < m.num_triangles(); ++t) {
    auto& x = m.triangles[t];
    tt.row({name('t', t), name('v', x.vertex[0]), name('v', x.vertex[1]), name('v', x.vertex[2]),
            name('t', x.neighbor[0]), name('t', x.neighbor[1]), name('t', x.neighbor[2])});
  }
  tt.append_to(out);
  return out;
}

std::string winged_edge_tables(const WingedEdgeMesh& m) {
  std::string out;
  Table vt("vertex table", {"vertex", "x", "y", "z", "edge"});
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    auto r = position_cells('v', v, m.positions[v]);
    r.push_back(name('e', m.vertex_edge[v]));
    vt.row(r);
  }
  vt.append_to(out);
  Table ft("face table", {"face", "edge"});
  for (uint32_t f = 0; f < m.num_faces(); ++f) ft.row({name('f', f), name('e', m.face_edge[f])});
  ft.append_to(out);
  Table et("edge table", {"edge", "start", "end", "left face", "right face", "left pred",
                          "left succ", "right pred", "right succ"});
  for (uint32_t e = 0; e < m.num_edges(); ++e) {
    auto& x = m.edges[e];
    et.row({name('e', e), name('v', x.vertex_start), name('v', x.vertex_end),
            name('f', x.face_left), name('f', x.face_right), name('e', x.left_pred),
            name('e', x.left_succ), name('e', x.right_pred), name('e', x.right_succ)});
  }
  et.append_to(out);
  return out;
}

std::string half_edge_tables(const HalfEdgeMesh& m) {
  std::string out;
  Table vt("vertex table", {"vertex", "x", "y", "z", "half-edge"});
  for (VertexHandle v : m.vertices()) {
    auto r = position_cells('v', v.idx, m.position(v));
    r.push_back(name('h', m.halfedge(v).idx));
    vt.row(r);
  }
  vt.append_to(out);
  Table ft("face table", {"face", "half-edge"});
  for (FaceHandle f : m.faces()) ft.row({name('f', f.idx), name('h', m.halfedge(f).idx)});
  ft.append_to(out);
  Table ht("half-edge table", {"half-edge", "twin", "next", "prev", "vertex", "face", "edge"});
  for (HalfedgeHandle h : m.halfedges())
    ht.row({name('h', h.idx), name('h', m.twin(h).idx), name('h', m.next(h).idx),
            name('h', m.prev(h).idx), name('v', m.to_vertex(h).idx), name('f', m.face(h).idx),
            name('e', m.edge(h).idx)});
  ht.append_to(out);
  return out;
}

}  // namespace cgpipe::mesh
