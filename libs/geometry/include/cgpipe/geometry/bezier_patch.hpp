// Tensor-product Bezier patches of any degree m x n: evaluation (de Casteljau in u then v —
// the CB(CB(...), s) form of Foley et al., "Computer Graphics: Principles and Practice" 2nd ed.,
// 11.3 — and Bernstein sums), partial derivatives and normals (with degenerate edges such as
// the Utah teapot's poles), uniform and adaptive crack-free tessellation into an IndexedMesh,
// and the .bpt patch file (Newell's teapot, 1975).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cgpipe/geometry/curves.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::geometry {

// Control point (i, j), 0 <= i <= degree_u, 0 <= j <= degree_v, is control[j·(degree_u+1) + i]:
// rows of constant v, i running along u (the .bpt file order).
struct BezierPatch {
  int degree_u = 3, degree_v = 3;
  std::vector<Point> control;

  const Point& at(int i, int j) const { return control[size_t(j) * size_t(degree_u + 1) + size_t(i)]; }
};

// S(u, v): de Casteljau along each row in u, then along the resulting column in v.
Point patch_de_casteljau(const BezierPatch& p, double u, double v);
// S(u, v) = Σ_i Σ_j B_{i,m}(u) B_{j,n}(v) P_ij.
Point patch_bernstein(const BezierPatch& p, double u, double v);

struct PatchDerivatives {
  Point position, du, dv, duv;
};
// Position and ∂S/∂u, ∂S/∂v, ∂²S/∂u∂v (through the hodographs of the control net).
PatchDerivatives patch_derivatives(const BezierPatch& p, double u, double v);
// Unit normal along ∂S/∂u × ∂S/∂v. Where one partial vanishes (an edge collapsed to a point,
// like the teapot's lid and bottom poles) it is replaced by its limit direction ±∂²S/∂u∂v;
// where that fails too (the net is degenerate there) the normal is taken a little way toward
// the patch centre. Zero only for a patch with no area near (u, v).
Point patch_normal(const BezierPatch& p, double u, double v);

// .bpt text: the patch count, then per patch a line "m n" (degrees) and (m+1)(n+1) lines
// "x y z" (rows of constant v). Strict: counts must match the file (no extra tokens, no
// missing points), degrees 1..kMaxPatchDegree, numbers finite; errors carry the line.
inline constexpr int kMaxPatchDegree = 16;
std::vector<BezierPatch> read_bpt(std::string_view text);
std::vector<BezierPatch> read_bpt_file(const std::string& path);  // errors carry the file

struct PatchTessellationOptions {
  // Uniform: level x level quads per patch (split into triangles).
  int level = 16;
  // > 0: adaptive. Each border gets the fewest uniform steps whose chord error bound
  // n(n−1)·max|Δ²E|/(8 N²) is within tolerance (a rule depending only on the border's control
  // points, so neighbours agree and share vertices); the interior grid gets counts from the
  // same bound on the rows, columns and mixed differences of the net; a ring of triangles
  // stitches the interior grid to the borders.
  double tolerance = 0;
  int max_level = 64;  // cap on any count in adaptive mode
};

// One patch as triangles with per-vertex normals and UVs (u, v) of the patch. Border vertices
// are evaluated from the border's own control points in a canonical direction, so two patches
// sharing a border produce bit-identical border vertices.
mesh::IndexedMesh tessellate_patch(const BezierPatch& p, const PatchTessellationOptions& opt = {});

struct PatchSetStats {
  size_t welded_vertices = 0;      // vertices merged across patch borders
  size_t degenerate_triangles = 0; // dropped after welding (at poles)
};
// All patches, welded into one mesh (exactly equal positions merged; triangles that collapse at
// poles dropped). Normals and UVs stay per corner (patch seams).
mesh::IndexedMesh tessellate_patches(std::span<const BezierPatch> patches,
                                     const PatchTessellationOptions& opt = {},
                                     PatchSetStats* stats = nullptr);

}  // namespace cgpipe::geometry
