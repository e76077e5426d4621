// The half-edge data structure (Mäntylä, "An Introduction to Solid Modeling", 1988; Botsch
// et al., "Polygon Mesh Processing", sec. 2.2; Kettner, "Using generic programming for
// designing a data structure for polyhedral surfaces", 1999): twin/next/prev/vertex/face per
// half-edge, Euler operators (edge split, flip, collapse with the link condition of Dey,
// Edelsbrunner, Guha & Nekhayev, "Topology preserving edge contraction", 1999).
//
// Layout:
// - Half-edges come in pairs: half-edge 2e and 2e+1 form edge e, so twin(h) = h ^ 1 is implicit
//   and O(1). Each half-edge stores the vertex it points to, its next and prev in its loop and
//   its face (invalid for boundary half-edges, which form the boundary loops).
// - Faces are counter-clockwise loops of any length >= 3; a vertex stores one outgoing
//   half-edge, a boundary one when the vertex is on the boundary (so is_boundary(v) is O(1)).
// - Vertex rotation `ccw_rotated(h) = twin(prev(h))` walks a vertex's outgoing half-edges in
//   counter-clockwise order; circulators are cheap range-for iterables.
// - Deleted elements are flagged and skipped by the element ranges until garbage_collection()
//   compacts the arrays (handles change; properties follow).
// - Typed properties per vertex / half-edge / edge / face (add_vertex_property<T>(name) ...);
//   positions are the vertex property "v:point". A property object refers to the array of the
//   mesh that made it (like pmp); after copying a mesh, fetch it again by name.
#pragma once

#include <glm/vec3.hpp>

#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <typeinfo>
#include <vector>

#include "cgpipe/core/check.hpp"
#include "cgpipe/core/default_init.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::mesh {

struct HalfedgeTag {};
struct EdgeTag {};
using HalfedgeHandle = Handle<HalfedgeTag>;
using EdgeHandle = Handle<EdgeTag>;

// ---- properties ------------------------------------------------------------------------
namespace detail {
class BasePropertyArray {
 public:
  explicit BasePropertyArray(std::string name) : name_(std::move(name)) {}
  virtual ~BasePropertyArray() = default;
  virtual void resize(size_t n) = 0;
  virtual void copy_element(size_t from, size_t to) = 0;
  // Keeps elements kept[0], kept[1], ... (ascending) at positions 0, 1, ...
  virtual void compact(const std::vector<uint32_t>& kept) = 0;
  virtual std::unique_ptr<BasePropertyArray> clone() const = 0;
  virtual const std::type_info& type() const = 0;
  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

template <class T>
class PropertyArray final : public BasePropertyArray {
  static_assert(!std::is_same_v<T, bool>, "use uint8_t instead of bool (std::vector<bool>)");

 public:
  PropertyArray(std::string name, T default_value)
      : BasePropertyArray(std::move(name)), default_(std::move(default_value)) {}
  void resize(size_t n) override {
    reserve_huge(data_, n);  // (large arrays on transparent huge pages)
    data_.resize(n, default_);
  }
  void copy_element(size_t from, size_t to) override { data_[to] = data_[from]; }
  void compact(const std::vector<uint32_t>& kept) override {
    for (size_t i = 0; i < kept.size(); ++i)
      if (kept[i] != i) data_[i] = data_[kept[i]];
    data_.resize(kept.size());
  }
  std::unique_ptr<BasePropertyArray> clone() const override {
    return std::make_unique<PropertyArray<T>>(*this);
  }
  const std::type_info& type() const override { return typeid(T); }
  std::vector<T> data_;
  T default_;
};

class PropertyContainer {
 public:
  PropertyContainer() = default;
  PropertyContainer(const PropertyContainer& o);
  PropertyContainer& operator=(const PropertyContainer& o);
  PropertyContainer(PropertyContainer&&) = default;
  PropertyContainer& operator=(PropertyContainer&&) = default;

  template <class T>
  PropertyArray<T>* add(const std::string& name, T default_value) {
    CGPIPE_CHECK_MSG(find(name) == nullptr, "property name already in use");
    auto a = std::make_unique<PropertyArray<T>>(name, std::move(default_value));
    a->resize(size_);
    auto* p = a.get();
    arrays_.push_back(std::move(a));
    return p;
  }
  template <class T>
  PropertyArray<T>* get(std::string_view name) const {
    BasePropertyArray* a = find(name);
    if (a == nullptr || a->type() != typeid(T)) return nullptr;
    return static_cast<PropertyArray<T>*>(a);
  }
  BasePropertyArray* find(std::string_view name) const;
  void remove(const BasePropertyArray* a);
  std::vector<std::string> names() const;
  size_t size() const { return size_; }
  void resize(size_t n);
  void push_back() { resize(size_ + 1); }
  void copy_element(size_t from, size_t to);
  void compact(const std::vector<uint32_t>& kept);

 private:
  std::vector<std::unique_ptr<BasePropertyArray>> arrays_;
  size_t size_ = 0;
};
}  // namespace detail

// A typed view of one property array: prop[handle] is the value of that element.
template <class Tag, class T>
class Property {
 public:
  Property() = default;
  explicit Property(detail::PropertyArray<T>* a) : array_(a) {}
  bool valid() const { return array_ != nullptr; }
  explicit operator bool() const { return valid(); }
  T& operator[](Handle<Tag> h) { return array_->data_[h.idx]; }
  const T& operator[](Handle<Tag> h) const { return array_->data_[h.idx]; }
  std::vector<T>& vector() { return array_->data_; }
  const std::vector<T>& vector() const { return array_->data_; }
  const std::string& name() const { return array_->name(); }
  detail::PropertyArray<T>* array() const { return array_; }

 private:
  detail::PropertyArray<T>* array_ = nullptr;
};
template <class T> using VertexProperty = Property<VertexTag, T>;
template <class T> using HalfedgeProperty = Property<HalfedgeTag, T>;
template <class T> using EdgeProperty = Property<EdgeTag, T>;
template <class T> using FaceProperty = Property<FaceTag, T>;

// Property names used by the conversions from and to IndexedMesh.
inline constexpr const char* kPointProperty = "v:point";
inline constexpr const char* kVertexNormalProperty = "v:normal";      // glm::vec3
inline constexpr const char* kVertexUvProperty = "v:uv";              // glm::vec2
inline constexpr const char* kVertexColorProperty = "v:color";        // glm::vec3
inline constexpr const char* kHalfedgeNormalProperty = "h:normal";    // corner attributes:
inline constexpr const char* kHalfedgeUvProperty = "h:uv";            // stored at the half-edge
inline constexpr const char* kHalfedgeColorProperty = "h:color";      // pointing TO the corner
inline constexpr const char* kFaceMaterialProperty = "f:material";    // int32_t, -1 = none

class HalfEdgeMesh;

// ---- circulators -----------------------------------------------------------------------
enum class CirculatorKind : uint8_t {
  VertexOutgoing,  // outgoing half-edges of a vertex, counter-clockwise
  VertexVertices,  // the one-ring neighbours (to_vertex of each outgoing half-edge)
  VertexFaces,     // the faces around a vertex (boundary gaps skipped)
  FaceHalfedges,   // the half-edges of a face loop
  FaceVertices,    // the vertices of a face, in order
};

template <CirculatorKind K>
class Circulator {
 public:
  using Value = std::conditional_t<
      K == CirculatorKind::VertexOutgoing || K == CirculatorKind::FaceHalfedges,
      HalfedgeHandle,
      std::conditional_t<K == CirculatorKind::VertexFaces, FaceHandle, VertexHandle>>;
  struct Sentinel {};
  class Iterator {
   public:
    Iterator(const HalfEdgeMesh* m, HalfedgeHandle start);
    Value operator*() const;
    Iterator& operator++();
    bool operator==(Sentinel) const { return !h_.valid() || (lapped_ && h_ == start_); }

   private:
    void step();
    const HalfEdgeMesh* mesh_;
    HalfedgeHandle start_, h_;
    bool lapped_ = false;
  };
  Circulator(const HalfEdgeMesh* m, HalfedgeHandle start) : mesh_(m), start_(start) {}
  Iterator begin() const { return Iterator(mesh_, start_); }
  Sentinel end() const { return {}; }

 private:
  const HalfEdgeMesh* mesh_;
  HalfedgeHandle start_;
};

// Range over the non-deleted elements of one kind.
template <class H>
class ElementRange {
 public:
  struct Sentinel {};
  class Iterator {
   public:
    Iterator(const ArrayVector<uint8_t>* deleted, uint32_t i, uint32_t n, uint32_t shift)
        : deleted_(deleted), i_(i), n_(n), shift_(shift) {
      skip();
    }
    H operator*() const { return H(i_); }
    Iterator& operator++() {
      ++i_;
      skip();
      return *this;
    }
    bool operator==(Sentinel) const { return i_ >= n_; }

   private:
    void skip() {
      while (i_ < n_ && (*deleted_)[i_ >> shift_]) ++i_;
    }
    const ArrayVector<uint8_t>* deleted_;
    uint32_t i_, n_, shift_;
  };
  ElementRange(const ArrayVector<uint8_t>* deleted, uint32_t n, uint32_t shift)
      : deleted_(deleted), n_(n), shift_(shift) {}
  Iterator begin() const { return Iterator(deleted_, 0, n_, shift_); }
  Sentinel end() const { return {}; }

 private:
  const ArrayVector<uint8_t>* deleted_;
  uint32_t n_, shift_;
};

struct HalfEdgeFromIndexedOptions {
  // false: non-manifold or inconsistently oriented input is refused (cgpipe::Error naming
  // the edge "(a, b)" by its two vertex indices, or the vertex). true: repaired, exactly so:
  //  1. faces with fewer than 3 vertices or using a vertex twice are dropped;
  //  2. for each undirected edge used by more than two face sides, or by two sides in the
  //     same direction, the first side (in face order) is paired with the first later side
  //     running the other way; every other face using the edge is detached along it: that
  //     face gets its own copies of the edge's two vertices (one new vertex per face corner,
  //     shared by all edges along which that face is detached), so the edge becomes boundary
  //     for it (this also cuts a Möbius strip open);
  //  3. every vertex whose faces form more than one fan (a bowtie) keeps the fan of its
  //     lowest outgoing corner and gets one new vertex per other fan.
  // New vertices are appended after the input's (in creation order) and copy its per-vertex
  // attributes; face indices shift down past dropped faces.
  bool repair = false;
};

class HalfEdgeMesh {
 public:
  HalfEdgeMesh();
  HalfEdgeMesh(const HalfEdgeMesh& o);
  HalfEdgeMesh& operator=(const HalfEdgeMesh& o);
  HalfEdgeMesh(HalfEdgeMesh&&) noexcept = default;
  HalfEdgeMesh& operator=(HalfEdgeMesh&&) noexcept = default;

  // Builds the structure from positions and polygons (any sizes). Per-vertex attributes
  // become vertex properties, per-corner ones half-edge properties (at the half-edge that
  // points to the corner's vertex), materials the face property "f:material". Unreferenced
  // vertices stay as isolated vertices. Face f's halfedge points to its first corner, so
  // to_indexed() gives every face back with its vertex list in the same order.
  static HalfEdgeMesh from_indexed(const IndexedMesh& mesh,
                                   const HalfEdgeFromIndexedOptions& opt = {});
  // Non-deleted vertices and faces in handle order (indices compacted); vertex / half-edge
  // properties with the names above become PerVertex / PerCorner attributes (values
  // deduplicated exactly).
  IndexedMesh to_indexed() const;

  // ---- sizes (n_* count live elements; *_size() include deleted ones) ----
  uint32_t n_vertices() const { return uint32_t(vertex_outgoing_.size()) - deleted_vertices_; }
  uint32_t n_edges() const { return uint32_t(edge_deleted_.size()) - deleted_edges_; }
  uint32_t n_halfedges() const { return 2 * n_edges(); }
  uint32_t n_faces() const { return uint32_t(face_halfedge_.size()) - deleted_faces_; }
  uint32_t vertices_size() const { return uint32_t(vertex_outgoing_.size()); }
  uint32_t edges_size() const { return uint32_t(edge_deleted_.size()); }
  uint32_t halfedges_size() const { return uint32_t(halfedge_vertex_.size()); }
  uint32_t faces_size() const { return uint32_t(face_halfedge_.size()); }
  bool has_garbage() const { return deleted_vertices_ + deleted_edges_ + deleted_faces_ > 0; }

  // ---- connectivity, O(1) ----
  static HalfedgeHandle twin(HalfedgeHandle h) { return HalfedgeHandle(h.idx ^ 1u); }
  static EdgeHandle edge(HalfedgeHandle h) { return EdgeHandle(h.idx >> 1); }
  static HalfedgeHandle halfedge(EdgeHandle e, int i) { return HalfedgeHandle(2 * e.idx + i); }
  HalfedgeHandle next(HalfedgeHandle h) const { return HalfedgeHandle(halfedge_next_[h.idx]); }
  HalfedgeHandle prev(HalfedgeHandle h) const { return HalfedgeHandle(halfedge_prev_[h.idx]); }
  VertexHandle to_vertex(HalfedgeHandle h) const {
    return VertexHandle(halfedge_vertex_[h.idx]);
  }
  VertexHandle from_vertex(HalfedgeHandle h) const { return to_vertex(twin(h)); }
  FaceHandle face(HalfedgeHandle h) const { return FaceHandle(halfedge_face_[h.idx]); }
  HalfedgeHandle halfedge(VertexHandle v) const {
    return HalfedgeHandle(vertex_outgoing_[v.idx]);
  }
  HalfedgeHandle halfedge(FaceHandle f) const { return HalfedgeHandle(face_halfedge_[f.idx]); }
  // Next outgoing half-edge of from_vertex(h), counter-clockwise / clockwise.
  HalfedgeHandle ccw_rotated(HalfedgeHandle h) const { return twin(prev(h)); }
  HalfedgeHandle cw_rotated(HalfedgeHandle h) const { return next(twin(h)); }

  bool is_boundary(HalfedgeHandle h) const { return !face(h).valid(); }
  bool is_boundary(EdgeHandle e) const {
    return is_boundary(halfedge(e, 0)) || is_boundary(halfedge(e, 1));
  }
  bool is_boundary(VertexHandle v) const {
    HalfedgeHandle h = halfedge(v);
    return !h.valid() || is_boundary(h);
  }
  bool is_isolated(VertexHandle v) const { return !halfedge(v).valid(); }
  bool is_deleted(VertexHandle v) const { return vertex_deleted_[v.idx] != 0; }
  bool is_deleted(EdgeHandle e) const { return edge_deleted_[e.idx] != 0; }
  bool is_deleted(HalfedgeHandle h) const { return edge_deleted_[h.idx >> 1] != 0; }
  bool is_deleted(FaceHandle f) const { return face_deleted_[f.idx] != 0; }

  uint32_t valence(VertexHandle v) const;  // number of incident edges
  uint32_t valence(FaceHandle f) const;    // number of face vertices
  bool is_triangle_mesh() const;
  // The half-edge from a to b, invalid when a and b are not adjacent.
  HalfedgeHandle find_halfedge(VertexHandle a, VertexHandle b) const;
  // One boundary half-edge per boundary loop, in handle order of the loops' lowest member.
  std::vector<HalfedgeHandle> boundary_loops() const;

  // ---- geometry ----
  glm::vec3& position(VertexHandle v) { return points_[v]; }
  const glm::vec3& position(VertexHandle v) const { return points_[v]; }
  VertexProperty<glm::vec3> points() const { return points_; }

  // ---- circulators and element ranges ----
  Circulator<CirculatorKind::VertexOutgoing> outgoing_halfedges(VertexHandle v) const {
    return {this, halfedge(v)};
  }
  Circulator<CirculatorKind::VertexVertices> vertices(VertexHandle v) const {
    return {this, halfedge(v)};
  }
  Circulator<CirculatorKind::VertexFaces> faces(VertexHandle v) const {
    return {this, halfedge(v)};
  }
  Circulator<CirculatorKind::FaceHalfedges> halfedges(FaceHandle f) const {
    return {this, halfedge(f)};
  }
  Circulator<CirculatorKind::FaceVertices> vertices(FaceHandle f) const {
    return {this, halfedge(f)};
  }
  ElementRange<VertexHandle> vertices() const {
    return {&vertex_deleted_, vertices_size(), 0};
  }
  ElementRange<EdgeHandle> edges() const { return {&edge_deleted_, edges_size(), 0}; }
  ElementRange<HalfedgeHandle> halfedges() const {
    return {&edge_deleted_, halfedges_size(), 1};
  }
  ElementRange<FaceHandle> faces() const { return {&face_deleted_, faces_size(), 0}; }

  // ---- Euler operators ----
  // Adds an isolated vertex.
  VertexHandle add_vertex(const glm::vec3& p);

  // Splits edge e at a new vertex with position p; every incident triangle is split in two
  // by an edge from the new vertex to its opposite vertex, larger incident polygons just gain
  // the vertex. Keeps V - E + F. New elements get default (or copied, for faces and for the
  // corner attributes of new half-edges: the value of the neighbouring corner) properties.
  // Returns the new vertex; halfedge(new vertex) runs along the old edge direction.
  VertexHandle split_edge(EdgeHandle e, const glm::vec3& p);

  // An interior edge between two triangles (a, b, c) and (b, a, d) can be replaced by the
  // edge (c, d) when c != d and c, d are not already adjacent.
  bool is_flip_ok(EdgeHandle e) const;
  void flip_edge(EdgeHandle e);  // requires is_flip_ok(e)

  // The link condition of Dey et al. for collapsing h = (v0 -> v1) into v1, with boundary
  // loops coned to a dummy vertex: Lk(v0) ∩ Lk(v1) = Lk(e). For polygon meshes, faces next to
  // e that are not triangles contribute no opposite vertex, and the collapse is refused when
  // another face holds both v0 and v1. Also refused: an edge whose faces would degenerate
  // into an isolated edge (an isolated triangle).
  bool is_collapse_ok(HalfedgeHandle h) const;
  // Collapses from_vertex(h) into to_vertex(h) (which keeps its position); incident triangles
  // disappear, larger faces lose one vertex. Requires is_collapse_ok(h). Deleted elements are
  // flagged until garbage_collection().
  void collapse(HalfedgeHandle h);
  // Counts of deleted elements, for collapses made concurrently on disjoint neighbourhoods:
  // collapse(h, counts) is collapse(h) but adds to `counts` instead of the mesh's own totals
  // (the one shared thing every collapse writes); add_deleted(counts) adds them in later.
  // Until then n_vertices(), n_edges() and n_faces() still count those elements.
  struct DeletedCounts {
    uint32_t vertices = 0, edges = 0, faces = 0;
  };
  void collapse(HalfedgeHandle h, DeletedCounts& counts);
  void add_deleted(const DeletedCounts& counts) {
    deleted_vertices_ += counts.vertices;
    deleted_edges_ += counts.edges;
    deleted_faces_ += counts.faces;
  }

  // Removes deleted elements; handles are renumbered in order, properties follow.
  void garbage_collection();

  // Throws cgpipe::Error naming the first broken invariant: array sizes; for every live
  // half-edge h: twin(twin(h)) == h, both live, next/prev live and inverse
  // (prev(next(h)) == h, next(prev(h)) == h), face(next(h)) == face(h), from_vertex(next(h))
  // == to_vertex(h), no self-loop edges, not both sides boundary (no isolated edges); every
  // live face: its halfedge is live and in it, its loop closes with >= 3 distinct vertices;
  // every half-edge lies in exactly one loop; every live vertex: its outgoing half-edge starts
  // at it, the counter-clockwise rotation visits all its outgoing half-edges (one fan: the
  // vertex is manifold), the outgoing half-edge is a boundary one if any is, no two edges join
  // the same two vertices; isolated vertices have no half-edges; deleted counts match.
  void check() const;

  // ---- properties ----
  template <class T>
  VertexProperty<T> add_vertex_property(const std::string& name, T def = T()) {
    return VertexProperty<T>(vprops_.add<T>(name, std::move(def)));
  }
  template <class T>
  HalfedgeProperty<T> add_halfedge_property(const std::string& name, T def = T()) {
    return HalfedgeProperty<T>(hprops_.add<T>(name, std::move(def)));
  }
  template <class T>
  EdgeProperty<T> add_edge_property(const std::string& name, T def = T()) {
    return EdgeProperty<T>(eprops_.add<T>(name, std::move(def)));
  }
  template <class T>
  FaceProperty<T> add_face_property(const std::string& name, T def = T()) {
    return FaceProperty<T>(fprops_.add<T>(name, std::move(def)));
  }
  // Invalid (operator bool false) when absent or of another type.
  template <class T>
  VertexProperty<T> get_vertex_property(std::string_view name) const {
    return VertexProperty<T>(vprops_.get<T>(name));
  }
  template <class T>
  HalfedgeProperty<T> get_halfedge_property(std::string_view name) const {
    return HalfedgeProperty<T>(hprops_.get<T>(name));
  }
  template <class T>
  EdgeProperty<T> get_edge_property(std::string_view name) const {
    return EdgeProperty<T>(eprops_.get<T>(name));
  }
  template <class T>
  FaceProperty<T> get_face_property(std::string_view name) const {
    return FaceProperty<T>(fprops_.get<T>(name));
  }
  template <class Tag, class T>
  void remove_property(Property<Tag, T>& p) {
    CGPIPE_CHECK_MSG(p.name() != kPointProperty, "positions cannot be removed");
    container(Tag{}).remove(p.array());
    p = Property<Tag, T>();
  }
  std::vector<std::string> vertex_property_names() const { return vprops_.names(); }
  std::vector<std::string> halfedge_property_names() const { return hprops_.names(); }
  std::vector<std::string> face_property_names() const { return fprops_.names(); }

  // Materials carried through from/to IndexedMesh (indexed by "f:material").
  std::vector<Material> materials;

 private:
  friend struct HalfEdgeBuilder;
  detail::PropertyContainer& container(VertexTag) { return vprops_; }
  detail::PropertyContainer& container(HalfedgeTag) { return hprops_; }
  detail::PropertyContainer& container(EdgeTag) { return eprops_; }
  detail::PropertyContainer& container(FaceTag) { return fprops_; }

  void set_next(HalfedgeHandle h, HalfedgeHandle n) {
    halfedge_next_[h.idx] = n.idx;
    halfedge_prev_[n.idx] = h.idx;
  }
  void set_vertex(HalfedgeHandle h, VertexHandle v) { halfedge_vertex_[h.idx] = v.idx; }
  void set_face(HalfedgeHandle h, FaceHandle f) { halfedge_face_[h.idx] = f.idx; }
  void set_halfedge(VertexHandle v, HalfedgeHandle h) { vertex_outgoing_[v.idx] = h.idx; }
  void set_halfedge(FaceHandle f, HalfedgeHandle h) { face_halfedge_[f.idx] = h.idx; }
  // Makes halfedge(v) a boundary half-edge when v has one.
  void adjust_outgoing(VertexHandle v);
  HalfedgeHandle new_edge(VertexHandle from, VertexHandle to);
  FaceHandle new_face();
  // Removes the 2-gon face of h (h and next(h)) left by a collapse, merging its two edges.
  // `kept` is the collapse's surviving vertex (one of the loop's two), which adjust_outgoing
  // needs only when `kept_boundary`; the other one needs it only when it is on the boundary.
  void remove_loop(HalfedgeHandle h, VertexHandle kept, bool kept_boundary, DeletedCounts& counts);
  void resize(uint32_t nv, uint32_t ne, uint32_t nf);
  void rebind();

  // (ArrayVectors: large ones on transparent huge pages)
  ArrayVector<uint32_t> halfedge_vertex_, halfedge_next_, halfedge_prev_, halfedge_face_;
  ArrayVector<uint32_t> vertex_outgoing_, face_halfedge_;
  ArrayVector<uint8_t> vertex_deleted_, edge_deleted_, face_deleted_;
  uint32_t deleted_vertices_ = 0, deleted_edges_ = 0, deleted_faces_ = 0;
  detail::PropertyContainer vprops_, hprops_, eprops_, fprops_;
  VertexProperty<glm::vec3> points_;
};

// ---- circulator implementation (inline: these are the hot loops of mesh processing) ----
template <CirculatorKind K>
inline Circulator<K>::Iterator::Iterator(const HalfEdgeMesh* m, HalfedgeHandle start)
    : mesh_(m), start_(start), h_(start) {
  if constexpr (K == CirculatorKind::VertexFaces) {
    if (h_.valid() && mesh_->is_boundary(h_)) step();
  }
}

template <CirculatorKind K>
inline void Circulator<K>::Iterator::step() {
  do {
    if constexpr (K == CirculatorKind::FaceHalfedges || K == CirculatorKind::FaceVertices)
      h_ = mesh_->next(h_);
    else
      h_ = mesh_->ccw_rotated(h_);
    lapped_ = true;
  } while (K == CirculatorKind::VertexFaces && h_ != start_ && mesh_->is_boundary(h_));
}

template <CirculatorKind K>
inline typename Circulator<K>::Iterator& Circulator<K>::Iterator::operator++() {
  step();
  return *this;
}

template <CirculatorKind K>
inline typename Circulator<K>::Value Circulator<K>::Iterator::operator*() const {
  if constexpr (K == CirculatorKind::VertexOutgoing || K == CirculatorKind::FaceHalfedges)
    return h_;
  else if constexpr (K == CirculatorKind::VertexFaces)
    return mesh_->face(h_);
  else
    return mesh_->to_vertex(h_);
}

}  // namespace cgpipe::mesh
