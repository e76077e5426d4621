// Binary space-partitioning tree for visibility (Fuchs, Kedem & Naylor, "On Visible Surface
// Generation by A Priori Tree Structures", SIGGRAPH 1980; Foley et al., CGPP 2nd ed.,
// 15.5.2): built once per scene in world space, each node's plane taken from one of its
// triangles, the other triangles sorted to its front or back and split where they cross it;
// traversed back to front from any eye (far side, the node's own polygons, near side), which
// gives the painter's algorithm a correct order for every viewpoint.
#pragma once

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <vector>

#include "cgpipe/raster/pipeline.hpp"

namespace cgpipe::raster {

class BspTree {
 public:
  // Builds the tree from every non-degenerate triangle of the scene. The splitting plane of
  // a node is the best of a few candidate triangles (fewest splits), chosen deterministically.
  static BspTree build(const RasterScene& scene);

  // Appends the back-to-front drawing order seen from `eye` to `out`; split triangles refer
  // to pieces appended to `pieces` (whole triangles have piece -1).
  void back_to_front(glm::vec3 eye, std::vector<DrawPrimitive>& out, std::vector<Piece>& pieces) const;

  size_t num_nodes() const { return nodes_.size(); }
  size_t num_polygons() const { return polys_.size(); }
  size_t num_splits() const { return splits_; }

 private:
  struct Polygon {  // a triangle or a piece of one
    uint32_t mesh, triangle;
    bool whole;
    Piece bary;                 // barycentric corners in the source triangle
    std::array<glm::vec3, 3> p;  // world positions of the corners
  };
  struct Node {
    glm::vec4 plane;  // n·x + d, n unit; front = positive side
    int32_t front = -1, back = -1;
    uint32_t first = 0, count = 0;  // its coplanar polygons: polys_[first, first + count)
  };
  std::vector<Node> nodes_;
  std::vector<Polygon> polys_;
  size_t splits_ = 0;
};

}  // namespace cgpipe::raster
