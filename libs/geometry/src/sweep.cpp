// Sweeps along rotation-minimizing frames and surfaces of revolution (sweep.hpp).
#include "cgpipe/geometry/sweep.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cgpipe/core/check.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/mesh/topology.hpp"

namespace cgpipe::geometry {
namespace {

Point any_perpendicular(const Point& t) {
  const Point a = std::abs(t.x) <= std::abs(t.y) && std::abs(t.x) <= std::abs(t.z) ? Point(1, 0, 0)
                  : std::abs(t.y) <= std::abs(t.z)                                  ? Point(0, 1, 0)
                                                                                    : Point(0, 0, 1);
  return glm::normalize(a - glm::dot(a, t) * t);
}

// Rodrigues: v rotated by angle (given by cos c, sin s) about unit axis k.
Point rotate(const Point& v, const Point& k, double c, double s) {
  return v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1.0 - c);
}

bool finite(const Point& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

}  // namespace

SpineSamples sample_spine(const PiecewiseBezier& c, size_t n, bool arc_length) {
  CGPIPE_CHECK(n >= 2);
  SpineSamples s;
  const std::vector<double> ts = sample_parameters(c, n, arc_length);
  for (double t : ts) {
    s.points.push_back(evaluate(c, t));
    Point d = derivative(c, t, 1);
    // A vanishing derivative (a cusp or a doubled control point at an end): the limit direction
    // is that of the next non-zero derivative.
    for (int order = 2; glm::length(d) == 0.0 && order <= c.degree; ++order) d = derivative(c, t, order);
    if (glm::length(d) == 0.0) fail("the spine curve has no direction at parameter {}", t);
    s.tangents.push_back(glm::normalize(d));
    s.second.push_back(derivative(c, t, 2));
  }
  return s;
}

SpineSamples polyline_spine(std::span<const Point> points) {
  SpineSamples s;
  for (const Point& p : points) {
    if (!finite(p)) fail("spine points must be finite");
    if (s.points.empty() || p != s.points.back()) s.points.push_back(p);
  }
  if (s.points.size() < 2) fail("a spine needs at least 2 distinct points");
  const size_t n = s.points.size();
  s.tangents.resize(n);
  s.second.assign(n, Point(0.0));
  for (size_t i = 0; i < n; ++i) {
    Point t(0.0);
    if (i > 0) t += glm::normalize(s.points[i] - s.points[i - 1]);
    if (i + 1 < n) t += glm::normalize(s.points[i + 1] - s.points[i]);
    if (glm::length(t) < 1e-12) t = glm::normalize(s.points[i] - s.points[i - 1]);  // reversal
    s.tangents[i] = glm::normalize(t);
  }
  return s;
}

std::vector<Frame> rotation_minimizing_frames(const SpineSamples& spine, const Point& initial_normal) {
  const size_t n = spine.points.size();
  CGPIPE_CHECK(n >= 1 && spine.tangents.size() == n);
  std::vector<Frame> f(n);
  Point t0 = spine.tangents[0];
  Point r0 = initial_normal - glm::dot(initial_normal, t0) * t0;
  r0 = glm::length(r0) > 1e-12 ? glm::normalize(r0) : any_perpendicular(t0);
  f[0] = {spine.points[0], t0, r0, glm::cross(t0, r0)};
  for (size_t i = 0; i + 1 < n; ++i) {
    const Point v1 = spine.points[i + 1] - spine.points[i];
    const double c1 = glm::dot(v1, v1);
    Point rl = f[i].normal, tl = f[i].tangent;
    if (c1 > 0) {  // reflection R1 in the bisecting plane of x_i and x_{i+1}
      rl -= (2.0 / c1) * glm::dot(v1, rl) * v1;
      tl -= (2.0 / c1) * glm::dot(v1, tl) * v1;
    }
    const Point t1 = spine.tangents[i + 1];
    const Point v2 = t1 - tl;
    const double c2 = glm::dot(v2, v2);
    Point r1 = c2 > 0 ? rl - (2.0 / c2) * glm::dot(v2, rl) * v2 : rl;  // reflection R2
    r1 -= glm::dot(r1, t1) * t1;  // remove rounding drift
    r1 = glm::length(r1) > 1e-12 ? glm::normalize(r1) : any_perpendicular(t1);
    f[i + 1] = {spine.points[i + 1], t1, r1, glm::cross(t1, r1)};
  }
  return f;
}

std::vector<Frame> frenet_frames(const SpineSamples& spine) {
  const size_t n = spine.points.size();
  CGPIPE_CHECK(spine.tangents.size() == n && spine.second.size() == n);
  std::vector<Frame> f(n);
  Point prev_normal(0.0);
  for (size_t i = 0; i < n; ++i) {
    const Point t = spine.tangents[i];
    Point b = glm::cross(t, spine.second[i]);
    Point nrm;
    if (glm::length(b) > 1e-12 * std::max(1.0, glm::length(spine.second[i]))) {
      b = glm::normalize(b);
      nrm = glm::cross(b, t);
    } else {
      nrm = i > 0 ? prev_normal - glm::dot(prev_normal, t) * t : any_perpendicular(t);
      nrm = glm::length(nrm) > 1e-12 ? glm::normalize(nrm) : any_perpendicular(t);
    }
    prev_normal = nrm;
    f[i] = {spine.points[i], t, nrm, glm::cross(t, nrm)};
  }
  return f;
}

double total_twist(std::span<const Frame> frames) {
  double twist = 0.0;
  for (size_t i = 0; i + 1 < frames.size(); ++i) {
    const Point& ta = frames[i].tangent;
    const Point& tb = frames[i + 1].tangent;
    Point axis = glm::cross(ta, tb);
    const double s = glm::length(axis), c = glm::dot(ta, tb);
    Point r = frames[i].normal;
    if (s > 1e-15) r = rotate(r, axis / s, c, s);  // the minimal rotation ta -> tb
    const Point& rb = frames[i + 1].normal;
    twist += std::abs(std::atan2(glm::dot(glm::cross(r, rb), tb), glm::dot(r, rb)));
  }
  return twist;
}

mesh::IndexedMesh sweep(std::span<const glm::dvec2> section, const SpineSamples& spine,
                        const SweepOptions& opt) {
  const size_t m = section.size();
  const size_t n = spine.points.size();
  const size_t min_section = opt.closed_section ? 3 : 2;
  if (m < min_section) fail("a {} sweep section needs at least {} points, got {}",
                            opt.closed_section ? "closed" : "open", min_section, m);
  for (const auto& q : section)
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) fail("section points must be finite");
  if (n < 2) fail("a sweep spine needs at least 2 samples");
  // Refuse before allocating: a short file can ask for 10^5 samples of a 10^5-point section.
  if (double(n) * double(m) > double(kMaxSweepVertices))
    fail("a sweep of {} spine samples by {} section points makes {} vertices; the limit is {} (lower "
         "'samples' or the section's points)",
         n, m, double(n) * double(m), kMaxSweepVertices);
  if (!std::isfinite(opt.scale_begin) || !std::isfinite(opt.scale_end) ||
      !std::isfinite(opt.twist_degrees))
    fail("sweep scale and twist must be finite");
  const std::vector<Frame> frames = rotation_minimizing_frames(spine, opt.initial_normal);
  // Arc length fractions along spine and section.
  std::vector<double> sl(n, 0.0), ql(m + 1, 0.0);
  for (size_t i = 1; i < n; ++i) sl[i] = sl[i - 1] + glm::length(spine.points[i] - spine.points[i - 1]);
  for (size_t k = 1; k <= m; ++k) {
    if (k == m && !opt.closed_section) break;
    ql[k] = ql[k - 1] + glm::length(section[k % m] - section[k - 1]);
  }
  const double spine_len = sl[n - 1];
  const double section_len = opt.closed_section ? ql[m] : ql[m - 1];
  auto frac = [](double a, double total) { return total > 0 ? a / total : 0.0; };

  mesh::IndexedMesh out;
  out.positions.reserve(n * m);
  std::vector<Point> grid(n * m);
  for (size_t i = 0; i < n; ++i) {
    const double f = frac(sl[i], spine_len);
    const double scale = opt.scale_begin + (opt.scale_end - opt.scale_begin) * f;
    const double ang = opt.twist_degrees * f * std::numbers::pi / 180.0;
    const double ca = std::cos(ang), sa = std::sin(ang);
    for (size_t k = 0; k < m; ++k) {
      const double x = ca * section[k].x - sa * section[k].y;
      const double y = sa * section[k].x + ca * section[k].y;
      grid[i * m + k] = frames[i].origin + scale * (x * frames[i].normal + y * frames[i].binormal);
      out.positions.push_back(glm::vec3(grid[i * m + k]));
    }
  }
  // Side normals: ∂/∂section × ∂/∂spine by central (one-sided at open ends) differences.
  std::vector<glm::vec3>& nv = out.normals.values;
  nv.resize(n * m + 2);
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < m; ++k) {
      const size_t kp = opt.closed_section ? (k + 1) % m : std::min(k + 1, m - 1);
      const size_t km = opt.closed_section ? (k + m - 1) % m : (k == 0 ? 0 : k - 1);
      const size_t ip = std::min(i + 1, n - 1), im = i == 0 ? 0 : i - 1;
      const Point a = grid[i * m + kp] - grid[i * m + km];
      const Point b = grid[ip * m + k] - grid[im * m + k];
      Point nn = glm::cross(a, b);
      if (glm::length(nn) <= 0) nn = glm::cross(a, frames[i].tangent);
      nv[i * m + k] = glm::length(nn) > 0 ? glm::vec3(glm::normalize(nn)) : glm::vec3(0.0f);
    }
  const uint32_t cap_n0 = uint32_t(n * m), cap_n1 = cap_n0 + 1;
  nv[cap_n0] = glm::vec3(-frames[0].tangent);
  nv[cap_n1] = glm::vec3(frames[n - 1].tangent);
  // UVs: (m + 1) columns per ring (the seam column k = m for closed sections), then caps.
  std::vector<glm::vec2>& uv = out.uvs.values;
  const size_t cols = m + 1;
  uv.resize(n * cols);
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k <= m; ++k)
      uv[i * cols + k] = glm::vec2(float(frac(ql[std::min(k, opt.closed_section ? m : m - 1)], section_len)),
                                   float(frac(sl[i], spine_len)));
  out.normals.binding = mesh::Binding::PerCorner;
  out.uvs.binding = mesh::Binding::PerCorner;
  auto corner = [&](size_t i, size_t k) {  // k may be m (seam)
    return std::pair<uint32_t, uint32_t>{uint32_t(i * m + (k % m)), uint32_t(i * cols + k)};
  };
  auto add_tri = [&](std::pair<uint32_t, uint32_t> a, std::pair<uint32_t, uint32_t> b,
                     std::pair<uint32_t, uint32_t> c) {
    out.add_face({a.first, b.first, c.first});
    for (auto x : {a, b, c}) {
      out.normals.indices.push_back(x.first);
      out.uvs.indices.push_back(x.second);
    }
  };
  const size_t edges = opt.closed_section ? m : m - 1;
  for (size_t i = 0; i + 1 < n; ++i)
    for (size_t k = 0; k < edges; ++k) {
      const auto a = corner(i, k), b = corner(i, k + 1), c = corner(i + 1, k + 1), d = corner(i + 1, k);
      add_tri(a, b, c);
      add_tri(a, c, d);
    }
  if (opt.closed_section && opt.caps) {
    std::vector<glm::vec3> poly(m);
    for (size_t k = 0; k < m; ++k) poly[k] = glm::vec3(section[k].x, section[k].y, 0.0);
    std::vector<uint32_t> tris;
    mesh::triangulate_polygon(poly, {.method = mesh::Triangulation::EarClipping}, tris);
    // Cap UVs: the section's bounding box mapped to [0, 1]².
    glm::dvec2 lo = section[0], hi = section[0];
    for (const auto& q : section) lo = glm::min(lo, q), hi = glm::max(hi, q);
    const uint32_t uv0 = uint32_t(uv.size());
    for (const auto& q : section)
      uv.push_back(glm::vec2(float(frac(q.x - lo.x, hi.x - lo.x)), float(frac(q.y - lo.y, hi.y - lo.y))));
    // Orientation of the section (signed area): caps face outward along ∓tangent.
    double area2 = 0.0;
    for (size_t k = 0; k < m; ++k) area2 += section[k].x * section[(k + 1) % m].y - section[(k + 1) % m].x * section[k].y;
    const bool ccw = area2 >= 0;
    for (int end = 0; end < 2; ++end) {
      const size_t ring = end == 0 ? 0 : n - 1;
      const uint32_t cn = end == 0 ? cap_n0 : cap_n1;
      for (size_t t = 0; t + 2 < tris.size(); t += 3) {
        uint32_t c[3] = {tris[t], tris[t + 1], tris[t + 2]};
        if ((end == 0) == ccw) std::swap(c[1], c[2]);  // start cap looks along −tangent
        out.add_face({uint32_t(ring * m + c[0]), uint32_t(ring * m + c[1]), uint32_t(ring * m + c[2])});
        for (uint32_t x : c) {
          out.normals.indices.push_back(cn);
          out.uvs.indices.push_back(uv0 + x);
        }
      }
    }
  }
  return out;
}

mesh::IndexedMesh revolve(std::span<const glm::dvec2> profile, const RevolutionOptions& opt) {
  if (profile.size() < 2) fail("a revolution profile needs at least 2 points");
  for (const auto& q : profile)
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || q.x < 0)
      fail("profile points (r, h) must be finite with r >= 0");
  if (!(opt.angle_degrees > 0 && opt.angle_degrees <= 360))
    fail("revolution angle must be in (0, 360], got {}", opt.angle_degrees);
  if (opt.segments < 3 || opt.segments > 1 << 16)
    fail("revolution segments must be in [3, 65536], got {}", opt.segments);
  if (!finite(opt.axis_origin) || !finite(opt.axis_direction) || glm::length(opt.axis_direction) == 0)
    fail("the revolution axis must be finite and non-zero");
  const Point a = glm::normalize(opt.axis_direction);
  const Point e1 = any_perpendicular(a), e2 = glm::cross(a, e1);
  const bool full = opt.angle_degrees == 360;
  const size_t segs = size_t(opt.segments);
  const size_t rows = profile.size();
  if (double(rows) * double(segs + 1) > double(kMaxSweepVertices))
    fail("a revolution of {} profile points by {} segments makes more than {} vertices", rows, segs,
         kMaxSweepVertices);
  std::vector<glm::vec3> pts(rows * (segs + 1));
  std::vector<glm::vec2> uvs(rows * (segs + 1));
  std::vector<double> pl(rows, 0.0);
  for (size_t i = 1; i < rows; ++i) pl[i] = pl[i - 1] + glm::length(profile[i] - profile[i - 1]);
  for (size_t i = 0; i < rows; ++i)
    for (size_t k = 0; k <= segs; ++k) {
      const double th = opt.angle_degrees * std::numbers::pi / 180.0 * double(k % (full ? segs : segs + 1)) / double(segs);
      const Point p = opt.axis_origin + profile[i].y * a +
                      profile[i].x * (std::cos(th) * e1 + std::sin(th) * e2);
      pts[i * (segs + 1) + k] = glm::vec3(p);
      uvs[i * (segs + 1) + k] = glm::vec2(float(double(k) / double(segs)), float(pl[rows - 1] > 0 ? pl[i] / pl[rows - 1] : 0.0));
    }
  std::vector<uint32_t> remap;
  const uint32_t nv = mesh::weld_points(pts, {}, remap);
  mesh::IndexedMesh out;
  out.positions.assign(nv, glm::vec3(0.0f));
  for (size_t i = 0; i < pts.size(); ++i) out.positions[remap[i]] = pts[i];
  out.uvs.binding = mesh::Binding::PerCorner;
  out.uvs.values = std::move(uvs);
  auto tri = [&](size_t x, size_t y, size_t z) {
    const uint32_t vx = remap[x], vy = remap[y], vz = remap[z];
    if (vx == vy || vy == vz || vx == vz) return;
    out.add_face({vx, vy, vz});
    for (size_t c : {x, y, z}) out.uvs.indices.push_back(uint32_t(c));
  };
  const size_t w = segs + 1;
  for (size_t i = 0; i + 1 < rows; ++i)
    for (size_t k = 0; k < segs; ++k) {
      const size_t p00 = i * w + k, p01 = i * w + k + 1, p11 = (i + 1) * w + k + 1, p10 = (i + 1) * w + k;
      tri(p00, p01, p11);
      tri(p00, p11, p10);
    }
  mesh::remove_unreferenced_vertices(out);
  out.normals.binding = mesh::Binding::PerVertex;
  out.normals.values = mesh::vertex_normals(out, {.weighting = mesh::NormalWeighting::Angle});
  return out;
}

}  // namespace cgpipe::geometry
