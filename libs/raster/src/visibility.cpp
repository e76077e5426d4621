// Drawing orders for visibility without a depth buffer: the painter's depth sort and the
// BSP tree (painter.hpp, bsp.hpp).
#include <glm/geometric.hpp>

#include <algorithm>
#include <mutex>
#include <cmath>
#include <limits>

#include "cgpipe/raster/bsp.hpp"
#include "cgpipe/raster/painter.hpp"

namespace cgpipe::raster {

std::vector<DrawPrimitive> painter_order(const RasterScene& scene, const glm::mat4& view_from_world) {
  struct Keyed {
    float key;
    DrawPrimitive prim;
  };
  std::vector<Keyed> keyed;
  keyed.reserve(size_t(scene.num_triangles()));
  for (uint32_t m = 0; m < scene.meshes.size(); ++m) {
    const RasterMesh& mesh = scene.meshes[m];
    glm::mat4 view_from_object = view_from_world * mesh.world_from_object;
    for (uint32_t t = 0; t < mesh.num_triangles(); ++t) {
      float far_depth = -std::numeric_limits<float>::infinity();
      for (int k = 0; k < 3; ++k) {
        glm::vec4 pv = view_from_object * glm::vec4(mesh.positions[mesh.indices[3 * t + k]], 1.0f);
        far_depth = std::max(far_depth, -pv.z);
      }
      if (std::isnan(far_depth)) far_depth = -std::numeric_limits<float>::infinity();
      keyed.push_back({far_depth, {m, t, -1}});
    }
  }
  std::stable_sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) { return a.key > b.key; });
  std::vector<DrawPrimitive> out;
  out.reserve(keyed.size());
  for (const auto& k : keyed) out.push_back(k.prim);
  return out;
}

namespace {

inline float side(const glm::vec4& plane, const glm::vec3& p) { return glm::dot(glm::vec3(plane), p) + plane.w; }

}  // namespace

BspTree BspTree::build(const RasterScene& scene) {
  BspTree tree;
  std::vector<Polygon> input;
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (uint32_t m = 0; m < scene.meshes.size(); ++m) {
    const RasterMesh& mesh = scene.meshes[m];
    for (uint32_t t = 0; t < mesh.num_triangles(); ++t) {
      Polygon p{m, t, true, {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)}, {}};
      bool finite = true;
      for (int k = 0; k < 3; ++k) {
        glm::vec4 w = mesh.world_from_object * glm::vec4(mesh.positions[mesh.indices[3 * t + k]], 1.0f);
        p.p[k] = glm::vec3(w) / w.w;
        finite = finite && std::isfinite(p.p[k].x) && std::isfinite(p.p[k].y) && std::isfinite(p.p[k].z);
      }
      glm::vec3 n = glm::cross(p.p[1] - p.p[0], p.p[2] - p.p[0]);
      if (!finite || !(glm::length(n) > 0.0f)) continue;  // degenerate: draws nothing
      for (int k = 0; k < 3; ++k) {
        lo = glm::min(lo, p.p[k]);
        hi = glm::max(hi, p.p[k]);
      }
      input.push_back(p);
    }
  }
  if (input.empty()) return tree;
  const float eps = 1e-5f * std::max(glm::length(hi - lo), 1e-30f);

  struct Work {
    int32_t node;
    std::vector<Polygon> polys;
  };
  std::vector<Work> stack;
  tree.nodes_.push_back({});
  stack.push_back({0, std::move(input)});
  while (!stack.empty()) {
    Work w = std::move(stack.back());
    stack.pop_back();
    std::vector<Polygon>& polys = w.polys;
    // Candidate splitters: up to 5 evenly spread polygons; the one causing the fewest splits.
    size_t best = 0;
    if (polys.size() > 1) {
      size_t best_splits = std::numeric_limits<size_t>::max();
      const size_t candidates = std::min<size_t>(5, polys.size());
      for (size_t c = 0; c < candidates; ++c) {
        size_t idx = c * polys.size() / candidates;
        const Polygon& s = polys[idx];
        glm::vec3 n = glm::normalize(glm::cross(s.p[1] - s.p[0], s.p[2] - s.p[0]));
        glm::vec4 plane(n, -glm::dot(n, s.p[0]));
        size_t splits = 0;
        for (const Polygon& q : polys) {
          bool f = false, b = false;
          for (int k = 0; k < 3; ++k) {
            float d = side(plane, q.p[k]);
            f = f || d > eps;
            b = b || d < -eps;
          }
          splits += (f && b) ? 1 : 0;
        }
        if (splits < best_splits) {
          best_splits = splits;
          best = idx;
        }
      }
    }
    const Polygon& s = polys[best];
    glm::vec3 n = glm::normalize(glm::cross(s.p[1] - s.p[0], s.p[2] - s.p[0]));
    glm::vec4 plane(n, -glm::dot(n, s.p[0]));
    std::vector<Polygon> front, back;
    const uint32_t first = uint32_t(tree.polys_.size());
    for (const Polygon& q : polys) {
      float d[3];
      bool f = false, b = false;
      for (int k = 0; k < 3; ++k) {
        d[k] = side(plane, q.p[k]);
        if (std::fabs(d[k]) <= eps) d[k] = 0;
        f = f || d[k] > 0;
        b = b || d[k] < 0;
      }
      if (!f && !b) {
        tree.polys_.push_back(q);
      } else if (!b) {
        front.push_back(q);
      } else if (!f) {
        back.push_back(q);
      } else {
        // Split the triangle by the plane (Sutherland-Hodgman on both sides), then fan the
        // two pieces into triangles. Crossings are interpolated from the corner of lower
        // index, so both sides get the same new point.
        ++tree.splits_;
        glm::vec3 fp[4], fb[4], bp[4], bb[4];
        int nf = 0, nb = 0;
        for (int k = 0; k < 3; ++k) {
          int j = (k + 1) % 3;
          if (d[k] >= 0) { fp[nf] = q.p[k]; fb[nf++] = q.bary[k]; }
          if (d[k] <= 0) { bp[nb] = q.p[k]; bb[nb++] = q.bary[k]; }
          if ((d[k] > 0 && d[j] < 0) || (d[k] < 0 && d[j] > 0)) {
            int a = std::min(k, j), c = std::max(k, j);
            float t = d[a] / (d[a] - d[c]);
            glm::vec3 x = q.p[a] + t * (q.p[c] - q.p[a]);
            glm::vec3 xb = q.bary[a] + t * (q.bary[c] - q.bary[a]);
            fp[nf] = x; fb[nf++] = xb;
            bp[nb] = x; bb[nb++] = xb;
          }
        }
        auto emit = [&](const glm::vec3* pp, const glm::vec3* pb, int cnt, std::vector<Polygon>& dst) {
          for (int k = 1; k + 1 < cnt; ++k) {
            Polygon piece{q.mesh, q.triangle, false, {pb[0], pb[k], pb[k + 1]}, {pp[0], pp[k], pp[k + 1]}};
            if (glm::length(glm::cross(piece.p[1] - piece.p[0], piece.p[2] - piece.p[0])) > 0.0f)
              dst.push_back(piece);
          }
        };
        emit(fp, fb, nf, front);
        emit(bp, bb, nb, back);
      }
    }
    Node& node = tree.nodes_[size_t(w.node)];
    node.plane = plane;
    node.first = first;
    node.count = uint32_t(tree.polys_.size()) - first;
    std::vector<Polygon>().swap(polys);
    if (!front.empty()) {
      int32_t id = int32_t(tree.nodes_.size());
      tree.nodes_[size_t(w.node)].front = id;
      tree.nodes_.push_back({});
      stack.push_back({id, std::move(front)});
    }
    if (!back.empty()) {
      int32_t id = int32_t(tree.nodes_.size());
      tree.nodes_[size_t(w.node)].back = id;
      tree.nodes_.push_back({});
      stack.push_back({id, std::move(back)});
    }
  }
  return tree;
}

void BspTree::back_to_front(glm::vec3 eye, std::vector<DrawPrimitive>& out, std::vector<Piece>& pieces) const {
  if (nodes_.empty()) return;
  // In-order walk with an explicit stack: stage 0 = visit the far side, 1 = emit this
  // node's polygons and visit the near side.
  struct Item {
    int32_t node;
    int stage;
  };
  std::vector<Item> stack{{0, 0}};
  while (!stack.empty()) {
    Item it = stack.back();
    stack.pop_back();
    const Node& n = nodes_[size_t(it.node)];
    bool eye_front = side(n.plane, eye) >= 0;
    int32_t far_child = eye_front ? n.back : n.front;
    int32_t near_child = eye_front ? n.front : n.back;
    if (it.stage == 0) {
      stack.push_back({it.node, 1});
      if (far_child >= 0) stack.push_back({far_child, 0});
    } else {
      for (uint32_t k = n.first; k < n.first + n.count; ++k) {
        const Polygon& p = polys_[k];
        int32_t piece = -1;
        if (!p.whole) {
          piece = int32_t(pieces.size());
          pieces.push_back(p.bary);
        }
        out.push_back({p.mesh, p.triangle, piece});
      }
      if (near_child >= 0) stack.push_back({near_child, 0});
    }
  }
}

const BspTree& RasterScene::bsp() const {
  static std::mutex build;  // built once even when frames of one scene render concurrently
  std::lock_guard lock(build);
  if (!bsp_) bsp_ = std::make_unique<BspTree>(BspTree::build(*this));
  return *bsp_;
}

std::vector<DrawPrimitive> draw_order(const RasterScene& scene, scene::Visibility visibility,
                                      const glm::mat4& view_from_world, std::vector<Piece>& pieces) {
  pieces.clear();
  std::vector<DrawPrimitive> out;
  if (visibility == scene::Visibility::Painter) return painter_order(scene, view_from_world);
  if (visibility == scene::Visibility::Bsp) {
    glm::mat4 world_from_view = glm::inverse(view_from_world);
    glm::vec3 eye(world_from_view[3]);
    // An orthographic viewer sees along parallel rays: the side of each plane it is on is
    // that of a point far back along the view direction, not of the eye position itself.
    if (scene.camera.projection == scene::Projection::Orthographic)
      eye -= 1e6f * glm::normalize(glm::vec3(world_from_view[2]) * -1.0f);
    scene.bsp().back_to_front(eye, out, pieces);
    return out;
  }
  out.reserve(size_t(scene.num_triangles()));
  for (uint32_t m = 0; m < scene.meshes.size(); ++m)
    for (uint32_t t = 0; t < scene.meshes[m].num_triangles(); ++t) out.push_back({m, t, -1});
  return out;
}

}  // namespace cgpipe::raster
