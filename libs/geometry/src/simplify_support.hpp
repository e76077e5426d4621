// Shared machinery of the two decimation methods: the half-edge mesh with its attribute
// properties, the vertex classification that keeps boundaries and seams, and a binary heap
// with lazy deletion (entries carry a version stamp; stale ones are skipped when popped).
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

#include "cgpipe/core/default_init.hpp"
#include "cgpipe/geometry/simplify.hpp"
#include "cgpipe/mesh/half_edge.hpp"

namespace cgpipe::geometry::detail {

using mesh::FaceHandle;
using mesh::HalfedgeHandle;
using mesh::HalfEdgeMesh;
using mesh::VertexHandle;

enum class VertexKind : uint8_t {
  Interior,  // may be removed / collapsed into any neighbour
  Boundary,  // on one boundary loop, no seam: moves along the boundary only
  Seam,      // inside, two attribute wedges: moves along its seam only
  Locked,    // never moves (seam corner, seam meets boundary, keep_boundary, isolated)
};

// The attribute values seen at one corner (the half-edge pointing to the corner's vertex).
struct CornerValue {
  glm::vec2 uv{0.0f};
  glm::vec3 normal{0.0f}, color{0.0f};
};

// A fixed-size array of trivially copyable elements that are left unwritten when it is made:
// the loops that fill it (in parallel, each element by its own index) are the first to touch
// its pages, instead of a serial fill that is overwritten anyway (on 1M-triangle meshes the
// set-up's arrays are ~100 MB: that fill was a good part of its serial time).
template <class T>
class UninitializedArray {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);
  static constexpr size_t kAlign = alignof(T) < 64 ? 64 : alignof(T);  // whole cache lines

 public:
  void reset(size_t n) {
    if (n > size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    // (large arrays on transparent huge pages: core's allocate_array)
    data_.reset(n ? static_cast<T*>(allocate_array(n * sizeof(T), kAlign)) : nullptr);
    size_ = n;
  }
  T& operator[](size_t i) { return data_.get()[i]; }
  const T& operator[](size_t i) const { return data_.get()[i]; }
  T* data() { return data_.get(); }
  size_t size() const { return size_; }

 private:
  struct Free {
    void operator()(T* p) const { free_array(p); }
  };
  std::unique_ptr<T, Free> data_;
  size_t size_ = 0;
};

// Phase timer for profiling decimation: when the environment variable CGPIPE_SIMPLIFY_PHASES is
// set (read once per simplify call), mark(name) prints to stderr the wall and process CPU time
// since the previous mark. Off, a mark is one branch.
class PhaseTimer {
 public:
  PhaseTimer();
  void mark(const char* name);
  bool on() const { return on_; }

 private:
  static double wall_ms();
  static double cpu_ms();
  bool on_ = false;
  double wall_ = 0, cpu_ = 0;
};

class DecimationMesh {
 public:
  // `phases` (optional) is marked after the half-edge build and after the set-up.
  DecimationMesh(const mesh::IndexedMesh& input, const SimplifyOptions& opt,
                 PhaseTimer* phases = nullptr);

  HalfEdgeMesh mesh;
  ArrayVector<VertexKind> kind;
  // Per vertex: the area-weighted normal sum of the input surface the vertex stands for (its
  // input faces' area vectors, summed as vertices merge: a collapse adds the removed vertex's
  // sum to the kept one, a removal shares it among the ring). A face's reference normal is the
  // sum over its three corners: the mean input normal of the region under it, smooth where
  // the input is noisy. Every face a step makes or moves must face within 90 degrees of its
  // reference (region_ok), so no face turns against the input surface, whatever number of
  // steps built it (the test against the face's current normal alone lets folds accumulate).
  ArrayVector<glm::vec3> region_normal;
  glm::dvec3 face_area_vector(FaceHandle f) const;
  // face_area_vector of every input face, computed once (the region normals and QEM's face
  // quadrics both sum them around each vertex); stale once the mesh changes.
  UninitializedArray<glm::dvec3> input_face_area;
  uint32_t faces = 0;

  bool has_corner_attributes() const { return huv_ || hnormal_ || hcolor_; }
  // Whether a vertex's kind can change when a collapse next to it changes its ring: only
  // through seams (the link condition keeps every neighbour on or off the boundary, and never
  // isolates one).
  bool kinds_follow_rings() const { return keep_seams_ && has_corner_attributes(); }
  CornerValue corner(HalfedgeHandle h) const;
  void set_corner(HalfedgeHandle h, const CornerValue& v);
  bool same_corner(HalfedgeHandle a, HalfedgeHandle b) const;
  bool same(const CornerValue& a, const CornerValue& b) const;
  CornerValue lerp(const CornerValue& a, const CornerValue& b, float t) const;
  // Per-vertex attributes of `keep` become the interpolation toward `gone` by t.
  void lerp_vertex(VertexHandle keep, VertexHandle gone, float t);

  // An interior edge whose two faces see different corner values at either end.
  bool is_seam_edge(HalfedgeHandle h) const;
  void classify(VertexHandle v);
  // One corner of vertex v: a half-edge pointing to v in a face (invalid when isolated).
  HalfedgeHandle some_corner(VertexHandle v) const;

  // Garbage-collects and converts back (unreferenced vertices removed).
  mesh::IndexedMesh to_indexed();

 private:
  bool keep_boundary_, keep_seams_;
  mesh::HalfedgeProperty<glm::vec2> huv_;
  mesh::HalfedgeProperty<glm::vec3> hnormal_, hcolor_;
  mesh::VertexProperty<glm::vec2> vuv_;
  mesh::VertexProperty<glm::vec3> vnormal_, vcolor_;
};

// Heap entry: smaller cost first, then smaller element index (a deterministic order).
struct HeapEntry {
  float cost;
  uint32_t element;
  uint32_t version;
};

class LazyHeap {
 public:
  void reserve(size_t n) { heap_.reserve(n); }
  void push(float cost, uint32_t element, uint32_t version) {
    heap_.push_back({cost, element, version});
    std::push_heap(heap_.begin(), heap_.end(), later);
  }
  bool empty() const { return heap_.empty(); }
  HeapEntry pop() {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    HeapEntry e = heap_.back();
    heap_.pop_back();
    return e;
  }

 private:
  static bool later(const HeapEntry& a, const HeapEntry& b) {
    return a.cost > b.cost || (a.cost == b.cost && a.element > b.element);
  }
  std::vector<HeapEntry> heap_;
};

// Twice the triangle's area vector.
inline glm::dvec3 area_vector(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  return glm::cross(b - a, c - a);
}

// The normal test shared by both methods: the new triangle has non-zero area (relative to its
// longest edge) and turns by at most acos(min_cos) from `reference`.
bool triangle_ok(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                 const glm::dvec3& reference, double min_cos);

// The new triangle normal n faces the same side as the region reference `ref` (the sum of its
// corners' region normals): strictly positive dot product, with a margin of kRegionCos of the
// product of the lengths (about 89.9 degrees).
constexpr double kRegionCos = 1e-3;
inline bool region_ok(const glm::dvec3& n, const glm::dvec3& ref) {
  double d = glm::dot(n, ref);
  return d > 0 && d * d >= kRegionCos * kRegionCos * glm::dot(n, n) * glm::dot(ref, ref);
}

SimplifyResult simplify_qem(DecimationMesh& dm, uint32_t target, const SimplifyOptions& opt,
                            PhaseTimer& phases);
SimplifyResult simplify_vertex_removal(DecimationMesh& dm, uint32_t target,
                                       const SimplifyOptions& opt);

}  // namespace cgpipe::geometry::detail
