// Bezier patches: evaluation, normals, .bpt reading and crack-free tessellation
// (bezier_patch.hpp).
#include "cgpipe/geometry/bezier_patch.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

#include "cgpipe/core/check.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"

namespace cgpipe::geometry {
namespace {

constexpr size_t kMaxSide = size_t(kMaxPatchDegree) + 1;

size_t side_u(const BezierPatch& p) { return size_t(p.degree_u) + 1; }
size_t side_v(const BezierPatch& p) { return size_t(p.degree_v) + 1; }

void check_patch(const BezierPatch& p) {
  CGPIPE_CHECK(p.degree_u >= 0 && p.degree_v >= 0 && p.degree_u <= kMaxPatchDegree &&
               p.degree_v <= kMaxPatchDegree);
  CGPIPE_CHECK(p.control.size() == side_u(p) * side_v(p));
}

// de Casteljau on n points in place (b[0] receives the value), in the lerp form a + t(b − a)
// so that equal points stay exactly equal (collapsed borders evaluate to the pole itself).
Point casteljau_inplace(Point* b, size_t n, double t) {
  if (t == 1.0) return b[n - 1];  // exact at both ends (the lerp form is exact at t = 0)
  for (size_t r = n - 1; r > 0; --r)
    for (size_t i = 0; i < r; ++i) b[i] = b[i] + t * (b[i + 1] - b[i]);
  return b[0];
}

// Value and first derivative of a 1D Bezier of n points at t (n >= 1).
void casteljau_d1(const Point* ctrl, size_t n, double t, Point& value, Point& d1) {
  std::array<Point, kMaxSide> b;
  std::copy(ctrl, ctrl + n, b.begin());
  if (n == 1) {
    value = b[0];
    d1 = Point(0.0);
    return;
  }
  for (size_t r = n - 1; r > 1; --r)
    for (size_t i = 0; i < r; ++i) b[i] = b[i] + t * (b[i + 1] - b[i]);
  d1 = double(n - 1) * (b[1] - b[0]);
  value = b[0] + t * (b[1] - b[0]);
}

}  // namespace

Point patch_de_casteljau(const BezierPatch& p, double u, double v) {
  check_patch(p);
  const size_t nu = side_u(p), nv = side_v(p);
  std::array<Point, kMaxSide> col, row;
  for (size_t j = 0; j < nv; ++j) {
    std::copy_n(p.control.begin() + long(j * nu), nu, row.begin());
    col[j] = casteljau_inplace(row.data(), nu, u);  // CB(row_j, u)
  }
  return casteljau_inplace(col.data(), nv, v);  // CB(CB(...), v)
}

Point patch_bernstein(const BezierPatch& p, double u, double v) {
  check_patch(p);
  Point s(0.0);
  for (int j = 0; j <= p.degree_v; ++j) {
    const double bv = bernstein(p.degree_v, j, v);
    for (int i = 0; i <= p.degree_u; ++i) s += bernstein(p.degree_u, i, u) * bv * p.at(i, j);
  }
  return s;
}

PatchDerivatives patch_derivatives(const BezierPatch& p, double u, double v) {
  check_patch(p);
  const size_t nu = side_u(p), nv = side_v(p);
  // Along u for every row: value and ∂/∂u; then along v for both columns.
  std::array<Point, kMaxSide> val, du;
  for (size_t j = 0; j < nv; ++j) casteljau_d1(&p.control[j * nu], nu, u, val[j], du[j]);
  PatchDerivatives d;
  casteljau_d1(val.data(), nv, v, d.position, d.dv);
  casteljau_d1(du.data(), nv, v, d.du, d.duv);
  return d;
}

Point patch_normal(const BezierPatch& p, double u, double v) {
  check_patch(p);
  double scale = 0.0;
  for (const Point& c : p.control) scale = std::max({scale, std::abs(c.x), std::abs(c.y), std::abs(c.z)});
  if (scale == 0) return Point(0.0);
  const double eps = 1e-9 * scale;
  for (int attempt = 0; attempt < 8; ++attempt) {
    PatchDerivatives d = patch_derivatives(p, u, v);
    Point su = d.du, sv = d.dv;
    // A collapsed border v = const makes ∂S/∂u vanish there; near it ∂S/∂u ≈ δ ∂²S/∂u∂v with
    // δ pointing into the patch (likewise for u = const).
    if (glm::length(su) <= eps) su = (v < 0.5 ? 1.0 : -1.0) * d.duv;
    if (glm::length(sv) <= eps) sv = (u < 0.5 ? 1.0 : -1.0) * d.duv;
    const Point n = glm::cross(su, sv);
    const double len = glm::length(n);
    if (len > 1e-12 * glm::length(su) * glm::length(sv) && len > eps * eps) return n / len;
    // Still degenerate: step toward the centre (the limit from inside the patch).
    const double step = 1e-6 * double(1 << (2 * attempt));
    u += step * (0.5 - u) * 2.0;
    v += step * (0.5 - v) * 2.0;
  }
  return Point(0.0);
}

// ---- .bpt -------------------------------------------------------------------------------------

std::vector<BezierPatch> read_bpt(std::string_view text) {
  size_t pos = 0;
  int line_no = 0;
  // Next non-blank line split into tokens; false at the end of the text.
  std::vector<std::string_view> tok;
  auto next_line = [&]() -> bool {
    while (pos < text.size()) {
      size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      std::string_view line = text.substr(pos, end - pos);
      pos = end + 1;
      ++line_no;
      tok.clear();
      size_t i = 0;
      while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        size_t j = i;
        while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
        if (j > i) tok.push_back(line.substr(i, j - i));
        i = j;
      }
      if (!tok.empty()) return true;
    }
    return false;
  };
  auto integer = [&](std::string_view s, long lo, long hi, const char* what) {
    long v = 0;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || ptr != s.data() + s.size())
      fail_at({}, line_no, "{} must be an integer, got '{}'", what, s);
    if (v < lo || v > hi) fail_at({}, line_no, "{} must be in [{}, {}], got {}", what, lo, hi, v);
    return v;
  };
  auto number = [&](std::string_view s) {
    double v = 0;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || ptr != s.data() + s.size())
      fail_at({}, line_no, "expected a number, got '{}'", s);
    if (!std::isfinite(v)) fail_at({}, line_no, "control point coordinate '{}' is not finite", s);
    return v;
  };
  if (!next_line()) fail_at({}, 1, "empty .bpt file: expected the patch count");
  if (tok.size() != 1) fail_at({}, line_no, "the first line must hold only the patch count");
  // Each patch needs at least a header and 4 points: ~28 bytes. Larger counts cannot be true.
  const long count = integer(tok[0], 1, long(text.size() / 28 + 1), "patch count");
  std::vector<BezierPatch> patches;
  patches.reserve(size_t(count));
  for (long k = 0; k < count; ++k) {
    if (!next_line())
      fail_at({}, line_no, "the file ends after {} of {} patches", k, count);
    if (tok.size() != 2)
      fail_at({}, line_no, "patch {} must start with a line 'degree_u degree_v'", k + 1);
    BezierPatch p;
    p.degree_u = int(integer(tok[0], 1, kMaxPatchDegree, "patch degree"));
    p.degree_v = int(integer(tok[1], 1, kMaxPatchDegree, "patch degree"));
    const size_t n = side_u(p) * side_v(p);
    p.control.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      if (!next_line())
        fail_at({}, line_no, "the file ends inside patch {} ({} of {} control points)", k + 1, i, n);
      if (tok.size() != 3) fail_at({}, line_no, "a control point is one line 'x y z'");
      p.control.push_back(Point(number(tok[0]), number(tok[1]), number(tok[2])));
    }
    patches.push_back(std::move(p));
  }
  if (next_line()) fail_at({}, line_no, "unexpected data after the last of {} patches", count);
  return patches;
}

std::vector<BezierPatch> read_bpt_file(const std::string& path) {
  const std::string text = read_file(path);
  try {
    return read_bpt(text);
  } catch (Error& e) {
    e.with_file(path);
    throw;
  }
}

// ---- tessellation -------------------------------------------------------------------------------
namespace {

// A border curve: its control points in the direction of increasing patch parameter.
struct Border {
  std::array<Point, kMaxSide> ctrl;
  size_t n = 0;  // number of points
};

Border border(const BezierPatch& p, int which) {
  Border b;
  const int du = p.degree_u, dv = p.degree_v;
  if (which == 0 || which == 2) {  // v = 0 or v = 1, along u
    b.n = size_t(du) + 1;
    for (int i = 0; i <= du; ++i) b.ctrl[size_t(i)] = p.at(i, which == 0 ? 0 : dv);
  } else {  // u = 1 or u = 0, along v
    b.n = size_t(dv) + 1;
    for (int j = 0; j <= dv; ++j) b.ctrl[size_t(j)] = p.at(which == 1 ? du : 0, j);
  }
  return b;
}

bool less_point(const Point& a, const Point& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

// Uniform steps needed so that a polynomial curve of this control polygon is within `tol` of
// its chords: |C''| <= n(n−1) max|Δ²P| and the chord error of step h is h²/8 max|C''|.
int steps_for(double max_second_difference, int degree, double tol, int max_level) {
  const double m = double(degree) * double(degree - 1) * max_second_difference;
  if (!(m > 0)) return 1;
  const double n = std::ceil(std::sqrt(m / (8.0 * tol)));
  return int(std::clamp(n, 1.0, double(max_level)));
}

int border_steps(const Border& b, const PatchTessellationOptions& opt) {
  if (opt.tolerance <= 0) return opt.level;
  double m = 0.0;
  for (size_t i = 1; i + 1 < b.n; ++i)
    m = std::max(m, glm::length(b.ctrl[i - 1] - 2.0 * b.ctrl[i] + b.ctrl[i + 1]));
  return steps_for(m, int(b.n) - 1, opt.tolerance, opt.max_level);
}

// Points of the border at parameters k/steps, k = 0..steps, evaluated in the canonical
// direction (the lexicographically smaller control sequence first) so that the neighbour
// sharing this border gets the same bits.
void border_points(const Border& b, int steps, std::vector<Point>& out) {
  std::array<Point, kMaxSide> canon = b.ctrl;
  const bool reversed = std::lexicographical_compare(
      b.ctrl.rbegin() + long(kMaxSide - b.n), b.ctrl.rend(), b.ctrl.begin(),
      b.ctrl.begin() + long(b.n), less_point);
  if (reversed) std::reverse_copy(b.ctrl.begin(), b.ctrl.begin() + long(b.n), canon.begin());
  out.assign(size_t(steps) + 1, Point(0.0));
  for (int m = 0; m <= steps; ++m) {
    Point q;
    if (m == 0) q = canon[0];
    else if (m == steps) q = canon[b.n - 1];
    else {
      std::array<Point, kMaxSide> tmp = canon;
      q = casteljau_inplace(tmp.data(), b.n, double(m) / double(steps));
    }
    out[size_t(reversed ? steps - m : m)] = q;
  }
}

}  // namespace

mesh::IndexedMesh tessellate_patch(const BezierPatch& p, const PatchTessellationOptions& opt) {
  check_patch(p);
  CGPIPE_CHECK(opt.level >= 1 && opt.max_level >= 1);
  const bool adaptive = opt.tolerance > 0;
  // Border counts (bottom v=0, right u=1, top v=1, left u=0) and interior grid counts.
  std::array<Border, 4> borders;
  std::array<int, 4> steps;
  for (int e = 0; e < 4; ++e) {
    borders[size_t(e)] = border(p, e);
    steps[size_t(e)] = border_steps(borders[size_t(e)], opt);
  }
  int nu = opt.level, nv = opt.level;
  if (adaptive) {
    double mu = 0, mv = 0, muv = 0;
    for (int j = 0; j <= p.degree_v; ++j)
      for (int i = 0; i <= p.degree_u; ++i) {
        if (i >= 1 && i < p.degree_u)
          mu = std::max(mu, glm::length(p.at(i - 1, j) - 2.0 * p.at(i, j) + p.at(i + 1, j)));
        if (j >= 1 && j < p.degree_v)
          mv = std::max(mv, glm::length(p.at(i, j - 1) - 2.0 * p.at(i, j) + p.at(i, j + 1)));
        if (i < p.degree_u && j < p.degree_v)
          muv = std::max(muv, glm::length(p.at(i + 1, j + 1) - p.at(i + 1, j) - p.at(i, j + 1) +
                                          p.at(i, j)));
      }
    // Triangle interpolation error <= (hu²|Suu| + 2 hu hv |Suv| + hv²|Svv|) / 8: give each of
    // the three terms a third of the tolerance.
    const double t3 = opt.tolerance / 3.0;
    nu = steps_for(mu, p.degree_u, t3, opt.max_level);
    nv = steps_for(mv, p.degree_v, t3, opt.max_level);
    const double m_uv = double(p.degree_u) * double(p.degree_v) * muv;
    while (2.0 * m_uv / (8.0 * nu * nv) > t3 && (nu < opt.max_level || nv < opt.max_level)) {
      if (nu <= nv && nu < opt.max_level) ++nu;
      else if (nv < opt.max_level) ++nv;
      else ++nu;
    }
  }
  if (!adaptive && opt.level == 1) {  // one quad from the corners
    mesh::IndexedMesh m;
    const double uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    const Point c[4] = {p.at(0, 0), p.at(p.degree_u, 0), p.at(p.degree_u, p.degree_v), p.at(0, p.degree_v)};
    m.normals.binding = m.uvs.binding = mesh::Binding::PerVertex;
    for (int k = 0; k < 4; ++k) {
      m.positions.push_back(glm::vec3(c[k]));
      m.normals.values.push_back(glm::vec3(patch_normal(p, uv[k][0], uv[k][1])));
      m.uvs.values.push_back(glm::vec2(float(uv[k][0]), float(uv[k][1])));
    }
    m.add_face({0, 1, 2});
    m.add_face({0, 2, 3});
    return m;
  }
  nu = std::max(nu, 2);  // the interior grid has at least one point
  nv = std::max(nv, 2);

  mesh::IndexedMesh m;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;
  auto add = [&](const Point& q, double u, double v) {
    m.positions.push_back(glm::vec3(q));
    normals.push_back(glm::vec3(patch_normal(p, u, v)));
    uvs.push_back(glm::vec2(float(u), float(v)));
    return uint32_t(m.positions.size() - 1);
  };
  // Interior grid (i = 1..nu−1, j = 1..nv−1).
  const uint32_t gw = uint32_t(nu - 1);
  std::vector<uint32_t> grid(size_t(nu - 1) * size_t(nv - 1));
  for (int j = 1; j < nv; ++j)
    for (int i = 1; i < nu; ++i) {
      const double u = double(i) / nu, v = double(j) / nv;
      grid[size_t(j - 1) * gw + size_t(i - 1)] = add(patch_de_casteljau(p, u, v), u, v);
    }
  auto tri = [&](uint32_t a, uint32_t b, uint32_t c) { m.add_face({a, b, c}); };
  for (int j = 1; j + 1 < nv; ++j)
    for (int i = 1; i + 1 < nu; ++i) {
      const uint32_t a = grid[size_t(j - 1) * gw + size_t(i - 1)], b = a + 1;
      const uint32_t d = grid[size_t(j) * gw + size_t(i - 1)], c = d + 1;
      tri(a, b, c);
      tri(a, c, d);
    }
  // Border vertices: corners shared by consecutive borders.
  std::vector<Point> pts;
  std::array<std::vector<uint32_t>, 4> bv;
  std::array<std::vector<double>, 4> bkey;  // position along the side, increasing
  uint32_t corner[4];
  {
    // Corners (0,0), (1,0), (1,1), (0,1) exactly as control points.
    corner[0] = add(p.at(0, 0), 0, 0);
    corner[1] = add(p.at(p.degree_u, 0), 1, 0);
    corner[2] = add(p.at(p.degree_u, p.degree_v), 1, 1);
    corner[3] = add(p.at(0, p.degree_v), 0, 1);
  }
  for (int e = 0; e < 4; ++e) {
    const int s = steps[size_t(e)];
    border_points(borders[size_t(e)], s, pts);
    auto& ids = bv[size_t(e)];
    auto& keys = bkey[size_t(e)];
    ids.resize(size_t(s) + 1);
    keys.resize(size_t(s) + 1);
    // Side direction (counter-clockwise in uv): bottom +u, right +v, top −u, left −v.
    for (int k = 0; k <= s; ++k) {
      const double t = double(k) / s;  // parameter along the border's own direction
      const int kk = (e >= 2) ? s - k : k;  // index along the side direction
      const double key = double(kk) / s;
      uint32_t id;
      if (kk == 0) id = corner[e];
      else if (kk == s) id = corner[(e + 1) % 4];
      else {
        double u = 0, v = 0;
        if (e == 0) u = t, v = 0;
        else if (e == 1) u = 1, v = t;
        else if (e == 2) u = t, v = 1;
        else u = 0, v = t;
        id = add(pts[size_t(k)], u, v);
      }
      ids[size_t(kk)] = id;
      keys[size_t(kk)] = key;
    }
  }
  // Inner ring of the grid, per side, in the side direction, with keys on the same scale.
  for (int e = 0; e < 4; ++e) {
    std::vector<uint32_t> in;
    std::vector<double> ikey;
    if (e == 0)
      for (int i = 1; i < nu; ++i) in.push_back(grid[size_t(i - 1)]), ikey.push_back(double(i) / nu);
    else if (e == 1)
      for (int j = 1; j < nv; ++j)
        in.push_back(grid[size_t(j - 1) * gw + gw - 1]), ikey.push_back(double(j) / nv);
    else if (e == 2)
      for (int i = nu - 1; i >= 1; --i)
        in.push_back(grid[size_t(nv - 2) * gw + size_t(i - 1)]), ikey.push_back(1.0 - double(i) / nu);
    else
      for (int j = nv - 1; j >= 1; --j)
        in.push_back(grid[size_t(j - 1) * gw]), ikey.push_back(1.0 - double(j) / nv);
    const auto& b = bv[size_t(e)];
    const auto& bk = bkey[size_t(e)];
    // Merge walk: advance whichever sequence's next point comes first along the side.
    size_t bi = 0, ii = 0;
    while (bi + 1 < b.size() || ii + 1 < in.size()) {
      const bool take_border =
          ii + 1 >= in.size() || (bi + 1 < b.size() && bk[bi + 1] <= ikey[ii + 1]);
      if (take_border) {
        tri(b[bi], b[bi + 1], in[ii]);
        ++bi;
      } else {
        tri(b[bi], in[ii + 1], in[ii]);
        ++ii;
      }
    }
  }
  m.normals.binding = mesh::Binding::PerVertex;
  m.normals.values = std::move(normals);
  m.uvs.binding = mesh::Binding::PerVertex;
  m.uvs.values = std::move(uvs);
  return m;
}

mesh::IndexedMesh tessellate_patches(std::span<const BezierPatch> patches,
                                     const PatchTessellationOptions& opt, PatchSetStats* stats) {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> uvs;
  std::vector<uint32_t> corners;  // 3 per triangle, into positions
  for (const BezierPatch& p : patches) {
    const mesh::IndexedMesh m = tessellate_patch(p, opt);
    const uint32_t base = uint32_t(positions.size());
    positions.insert(positions.end(), m.positions.begin(), m.positions.end());
    normals.insert(normals.end(), m.normals.values.begin(), m.normals.values.end());
    uvs.insert(uvs.end(), m.uvs.values.begin(), m.uvs.values.end());
    for (uint32_t v : m.face_vertices) corners.push_back(base + v);
  }
  std::vector<uint32_t> remap;
  const uint32_t nv = mesh::weld_points(positions, {}, remap);
  mesh::IndexedMesh out;
  out.positions.assign(nv, glm::vec3(0.0f));
  for (size_t i = 0; i < positions.size(); ++i) out.positions[remap[i]] = positions[i];
  out.normals.binding = mesh::Binding::PerCorner;
  out.normals.values = std::move(normals);
  out.uvs.binding = mesh::Binding::PerCorner;
  out.uvs.values = std::move(uvs);
  size_t dropped = 0;
  for (size_t t = 0; t + 2 < corners.size(); t += 3) {
    const uint32_t a = remap[corners[t]], b = remap[corners[t + 1]], c = remap[corners[t + 2]];
    if (a == b || b == c || a == c) {
      ++dropped;
      continue;
    }
    out.add_face({a, b, c});
    for (int k = 0; k < 3; ++k) {
      out.normals.indices.push_back(corners[t + size_t(k)]);
      out.uvs.indices.push_back(corners[t + size_t(k)]);
    }
  }
  if (stats) {
    stats->welded_vertices = positions.size() - nv;
    stats->degenerate_triangles = dropped;
  }
  mesh::remove_unreferenced_vertices(out);
  return out;
}

}  // namespace cgpipe::geometry
