// CSG by ray intervals: the spans of each leaf solid along the ray (in the leaf's own frame,
// double precision; the parameter t is the same in every frame because the ray's direction is
// transformed, not renormalized), the boolean merge of two span lists by a sweep over their
// ends, and the surface (point, normal, UV) at the chosen end.
#include "cgpipe/raytrace/csg.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

#include "cgpipe/core/error.hpp"
#include "cgpipe/raytrace/intersect.hpp"

namespace cgpipe::raytrace {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();



CsgEnd end(double t, int16_t leaf, int face) { return CsgEnd{t, leaf, uint8_t(face), 0}; }

int one_span(double t0, double t1, CsgEnd in, CsgEnd out, CsgSpan* s) {
  if (!(t0 < t1)) return 0;  // empty or a tangent touch: no volume, no boundary
  in.t = t0;
  out.t = t1;
  s[0] = {in, out};
  return 1;
}

// Roots of a t^2 + 2 bh t + c (a > 0) from the closest approach of the line (no cancellation of
// bh^2 - ac for far origins; pbrt-v4 6.8.1); false when the line misses or touches.
bool quadratic_roots(double a, double bh, double c, double dist2_closest, double r2, double& t0, double& t1) {
  const double disc = a * (r2 - dist2_closest);
  if (!(disc > 0)) return false;
  const double sq = std::sqrt(disc);
  const double q = -(bh + (bh < 0 ? -sq : sq));
  t0 = q / a;
  t1 = q != 0 ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  return true;
}

int spans_of(const scene::Sphere& s, glm::dvec3 o, glm::dvec3 d, int16_t leaf, CsgSpan* out) {
  const glm::dvec3 oc = o - glm::dvec3(s.center);
  const double r = s.radius, a = glm::dot(d, d), bh = glm::dot(oc, d);
  const glm::dvec3 f = oc - (bh / a) * d;
  double t0, t1;
  if (!quadratic_roots(a, bh, glm::dot(oc, oc) - r * r, glm::dot(f, f), r * r, t0, t1)) return 0;
  return one_span(t0, t1, end(0, leaf, 0), end(0, leaf, 0), out);
}

// The half-space behind the plane: dot(p - point, normal) <= 0.
int spans_of(const scene::Plane& p, glm::dvec3 o, glm::dvec3 d, int16_t leaf, CsgSpan* out) {
  const glm::dvec3 n = glm::normalize(glm::dvec3(p.normal));
  const double denom = glm::dot(d, n), dist = glm::dot(o - glm::dvec3(p.point), n);
  const CsgEnd far = end(0, -1, 0);
  if (denom == 0) return dist <= 0 ? one_span(-kInf, kInf, far, far, out) : 0;
  const double t = -dist / denom;
  return denom > 0 ? one_span(-kInf, t, far, end(0, leaf, 0), out) : one_span(t, kInf, end(0, leaf, 0), far, out);
}

// Faces 2 axis + (1 at the max side).
int spans_of(const scene::Box& b, glm::dvec3 o, glm::dvec3 d, int16_t leaf, CsgSpan* out) {
  double t0 = -kInf, t1 = kInf;
  int f0 = -1, f1 = -1;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      if (o[i] < b.min[i] || o[i] > b.max[i]) return 0;
      continue;
    }
    const double inv = 1.0 / d[i];
    double tn = (b.min[i] - o[i]) * inv, tf = (b.max[i] - o[i]) * inv;
    int fn = 2 * i, ff = 2 * i + 1;
    if (tn > tf) std::swap(tn, tf), std::swap(fn, ff);
    if (tn > t0) t0 = tn, f0 = fn;
    if (tf < t1) t1 = tf, f1 = ff;
  }
  if (f0 < 0 || f1 < 0) return 0;  // zero direction
  return one_span(t0, t1, end(0, leaf, f0), end(0, leaf, f1), out);
}

// The infinite cylinder x^2 + y^2 <= r^2 (face 0) cut by the slab 0 <= z <= h (faces 1: base,
// 2: top), in the frame of the axis.
int spans_of(const scene::Cylinder& c, glm::dvec3 o, glm::dvec3 d, int16_t leaf, CsgSpan* out) {
  const glm::dmat3 to_local = glm::transpose(primitive_frame(c.axis));
  const glm::dvec3 lo = to_local * (o - glm::dvec3(c.base)), ld = to_local * d;
  const double r = c.radius, h = c.height;
  double t0 = -kInf, t1 = kInf;
  int f0 = -1, f1 = -1;
  const double a = ld.x * ld.x + ld.y * ld.y;
  if (a > 0) {
    const double bh = lo.x * ld.x + lo.y * ld.y;
    const double fx = lo.x - bh / a * ld.x, fy = lo.y - bh / a * ld.y;
    if (!quadratic_roots(a, bh, lo.x * lo.x + lo.y * lo.y - r * r, fx * fx + fy * fy, r * r, t0, t1)) return 0;
    f0 = f1 = 0;
  } else if (lo.x * lo.x + lo.y * lo.y > r * r) {
    return 0;
  }
  if (ld.z != 0) {
    double tb = -lo.z / ld.z, tt = (h - lo.z) / ld.z;
    int fb = 1, ft = 2;
    if (tb > tt) std::swap(tb, tt), std::swap(fb, ft);
    if (tb > t0) t0 = tb, f0 = fb;
    if (tt < t1) t1 = tt, f1 = ft;
  } else if (lo.z < 0 || lo.z > h) {
    return 0;
  }
  if (f0 < 0 || f1 < 0) return 0;
  return one_span(t0, t1, end(0, leaf, f0), end(0, leaf, f1), out);
}

bool torus_inside_local(glm::dvec3 p, double R, double r) {
  const double rho = std::sqrt(p.x * p.x + p.y * p.y) - R;
  return rho * rho + p.z * p.z <= r * r;
}

// The quartic of intersect.cpp's torus over the whole chord of the bounding sphere; spans
// between consecutive roots whose midpoint is inside (so tangent double roots split nothing).
int spans_of(const scene::Torus& tor, glm::dvec3 o, glm::dvec3 d, int16_t leaf, CsgSpan* out) {
  const glm::dmat3 to_local = glm::transpose(primitive_frame(tor.axis));
  const glm::dvec3 lo = to_local * (o - glm::dvec3(tor.center));
  glm::dvec3 ld = to_local * d;
  const double R = tor.major, r = tor.minor;
  const double dl = glm::length(ld);
  if (!(dl > 0)) return 0;
  ld /= dl;
  const double bound = (R + r) * (1 + 1e-9);
  const double bh = glm::dot(lo, ld);
  const glm::dvec3 fc = lo - bh * ld;
  const double disc = bound * bound - glm::dot(fc, fc);
  if (disc <= 0) return 0;
  const double sq = std::sqrt(disc);
  const double shift = -bh - sq, len = 2 * sq;  // s = shift + x, x in [0, len]
  const glm::dvec3 so = lo + shift * ld;
  const double g = glm::dot(so, so) + R * R - r * r, hh = glm::dot(so, ld);
  const double ex = ld.x * ld.x + ld.y * ld.y, fxy = so.x * ld.x + so.y * ld.y, gx = so.x * so.x + so.y * so.y;
  const double c[5] = {g * g - 4 * R * R * gx, 4 * hh * g - 8 * R * R * fxy, 4 * hh * hh + 2 * g - 4 * R * R * ex,
                       4 * hh, 1.0};
  double roots[4];
  const double zero_tol = 1e-14 * (bound * bound + R * R) * (bound * bound + R * R);
  const int k = solve_polynomial(c, 4, 0.0, len, roots, zero_tol);
  int n = 0;
  for (int i = 0; i + 1 < k; ++i) {
    const double x0 = roots[i], x1 = roots[i + 1];
    if (!(x0 < x1) || !torus_inside_local(so + 0.5 * (x0 + x1) * ld, R, r)) continue;
    const double t0 = (shift + x0) / dl, t1 = (shift + x1) / dl;
    if (n > 0 && out[n - 1].out.t >= t0) {
      out[n - 1].out.t = t1;  // continues through a tangent root
    } else if (n < 2) {
      n += one_span(t0, t1, end(0, leaf, 0), end(0, leaf, 0), out + n);
    } else {
      out[n - 1].out.t = t1;  // (not reached: a quartic has at most two inside runs)
    }
  }
  return n;
}

bool leaf_inside(const scene::CsgLeafShape& shape, glm::dvec3 p) {
  if (auto* s = std::get_if<scene::Sphere>(&shape)) {
    const glm::dvec3 q = p - glm::dvec3(s->center);
    return glm::dot(q, q) <= double(s->radius) * s->radius;
  }
  if (auto* pl = std::get_if<scene::Plane>(&shape))
    return glm::dot(p - glm::dvec3(pl->point), glm::dvec3(pl->normal)) <= 0;
  if (auto* b = std::get_if<scene::Box>(&shape)) {
    for (int i = 0; i < 3; ++i)
      if (p[i] < b->min[i] || p[i] > b->max[i]) return false;
    return true;
  }
  if (auto* c = std::get_if<scene::Cylinder>(&shape)) {
    const glm::dvec3 q = glm::transpose(primitive_frame(c->axis)) * (p - glm::dvec3(c->base));
    return q.z >= 0 && q.z <= c->height && q.x * q.x + q.y * q.y <= double(c->radius) * c->radius;
  }
  const auto& t = std::get<scene::Torus>(shape);
  return torus_inside_local(glm::transpose(primitive_frame(t.axis)) * (p - glm::dvec3(t.center)), t.major, t.minor);
}

// Point, outward normal and UV of the leaf's surface where o + t d crosses its `face` (the
// formulas of intersect.cpp's hits), in the leaf's space.
void leaf_surface(const scene::CsgLeafShape& shape, int face, glm::dvec3 p, CsgHit& h) {
  if (auto* s = std::get_if<scene::Sphere>(&shape)) {
    const glm::dvec3 n = glm::normalize(p - glm::dvec3(s->center));
    h.normal = n;
    h.point = glm::dvec3(s->center) + double(s->radius) * n;
    h.uv = {wrap01(std::atan2(-n.z, n.x)), 0.5 + std::asin(std::clamp(n.y, -1.0, 1.0)) / kPi};
  } else if (auto* pl = std::get_if<scene::Plane>(&shape)) {
    const glm::dvec3 n = glm::normalize(glm::dvec3(pl->normal)), q(pl->point);
    p -= glm::dot(p - q, n) * n;
    const glm::dmat3 f = primitive_frame(pl->normal);
    h.normal = n;
    h.point = p;
    h.uv = {glm::dot(p - q, f[0]), glm::dot(p - q, f[1])};
  } else if (auto* b = std::get_if<scene::Box>(&shape)) {
    const int axis = face / 2;
    const bool at_max = face & 1;
    glm::dvec3 n(0);
    n[axis] = at_max ? 1 : -1;
    p[axis] = at_max ? b->max[axis] : b->min[axis];
    for (int i = 0; i < 3; ++i)
      if (i != axis) p[i] = std::clamp(p[i], double(b->min[i]), double(b->max[i]));
    const glm::dvec3 lo(b->min), sz = glm::dvec3(b->max) - lo, r = (p - lo) / sz;
    if (axis == 0) h.uv = {at_max ? 1 - r.z : r.z, r.y};
    else if (axis == 2) h.uv = {at_max ? r.x : 1 - r.x, r.y};
    else h.uv = {r.x, at_max ? 1 - r.z : r.z};
    h.normal = n;
    h.point = p;
  } else if (auto* c = std::get_if<scene::Cylinder>(&shape)) {
    const glm::dmat3 f = primitive_frame(c->axis);
    glm::dvec3 q = glm::transpose(f) * (p - glm::dvec3(c->base)), n;
    const double r = c->radius, hgt = c->height;
    if (face == 0) {
      const double len = std::sqrt(q.x * q.x + q.y * q.y);
      n = len > 0 ? glm::dvec3(q.x / len, q.y / len, 0) : glm::dvec3(1, 0, 0);
      q = {n.x * r, n.y * r, std::clamp(q.z, 0.0, hgt)};
      h.uv = {wrap01(std::atan2(q.y, q.x)), q.z / hgt};
    } else {
      q.z = face == 2 ? hgt : 0.0;
      n = {0, 0, face == 2 ? 1.0 : -1.0};
      h.uv = {0.5 + 0.5 * q.x / r, 0.5 + 0.5 * (face == 2 ? q.y : -q.y) / r};
    }
    h.point = glm::dvec3(c->base) + f * q;
    h.normal = f * n;
  } else {
    const auto& t = std::get<scene::Torus>(shape);
    const glm::dmat3 f = primitive_frame(t.axis);
    const glm::dvec3 q = glm::transpose(f) * (p - glm::dvec3(t.center));
    const double rho = std::sqrt(q.x * q.x + q.y * q.y), R = t.major;
    const glm::dvec3 ring = rho > 0 ? glm::dvec3(R * q.x / rho, R * q.y / rho, 0.0) : glm::dvec3(R, 0, 0);
    const glm::dvec3 n = glm::normalize(q - ring);
    h.point = glm::dvec3(t.center) + f * (ring + double(t.minor) * n);
    h.normal = f * n;
    h.uv = {wrap01(std::atan2(q.y, q.x)), wrap01(std::atan2(q.z, rho - R))};
  }
}

Bbox3f leaf_local_bounds(const scene::CsgLeafShape& shape) {
  Bbox3f b;
  if (auto* s = std::get_if<scene::Sphere>(&shape)) {
    b = Bbox3f(s->center - s->radius, s->center + s->radius);
  } else if (auto* x = std::get_if<scene::Box>(&shape)) {
    b = Bbox3f(x->min, x->max);
  } else if (auto* c = std::get_if<scene::Cylinder>(&shape)) {
    const glm::vec3 top = c->base + c->height * glm::normalize(c->axis);
    b = Bbox3f(c->base - c->radius, c->base + c->radius);
    b.expand(Bbox3f(top - c->radius, top + c->radius));
  } else if (auto* t = std::get_if<scene::Torus>(&shape)) {
    const float e = t->major + t->minor;
    b = Bbox3f(t->center - e, t->center + e);
  }
  return b;
}

Bbox3f transformed(const Bbox3f& b, const glm::dmat4& m) {
  Bbox3f r;
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 p((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
    r.expand(glm::vec3(glm::dvec3(m * glm::dvec4(p, 1.0))));
  }
  const glm::vec3 pad = (glm::abs(r.min) + glm::abs(r.max)) * 1e-6f;  // the double -> float rounding
  r.min -= pad;
  r.max += pad;
  return r;
}

bool op_value(scene::CsgOp op, bool a, bool b) {
  switch (op) {
    case scene::CsgOp::Union: return a || b;
    case scene::CsgOp::Intersection: return a && b;
    case scene::CsgOp::Difference: return a && !b;
  }
  return false;
}

}  // namespace

int leaf_spans(const scene::CsgLeafShape& shape, glm::dvec3 o, glm::dvec3 d, int16_t leaf, CsgSpan* out) {
  return std::visit([&](const auto& s) { return spans_of(s, o, d, leaf, out); }, shape);
}

// A sweep over the ends of both lists in t order, tracking inside(a), inside(b) and the result;
// ends at equal t are taken together, so touching spans merge and coincident ends cancel. The
// end kept for a change of the result is one whose own operand changed the same way (a's and
// b's entries raise a union or an intersection; b's entry lowers a difference, and its b ends
// are flipped), so its normal faces out of the result.
int combine_spans(scene::CsgOp op, const CsgSpan* a, int na, const CsgSpan* b, int nb, CsgSpan* out) {
  const bool diff = op == scene::CsgOp::Difference;
  const int ea = 2 * na, eb = 2 * nb;
  int ia = 0, ib = 0, n = 0;
  bool in_a = false, in_b = false, in_r = false;
  CsgEnd start{};
  auto end_of = [](const CsgSpan* s, int k) { return (k & 1) ? s[k >> 1].out : s[k >> 1].in; };
  while (ia < ea || ib < eb) {
    const double t = ib >= eb || (ia < ea && end_of(a, ia).t <= end_of(b, ib).t) ? end_of(a, ia).t : end_of(b, ib).t;
    CsgEnd rise{}, fall{};
    bool have_rise = false, have_fall = false;
    while (ia < ea && end_of(a, ia).t == t) {
      const CsgEnd e = end_of(a, ia);
      const bool entry = !(ia & 1);
      in_a = entry;
      if (entry && !have_rise) rise = e, have_rise = true;
      if (!entry && !have_fall) fall = e, have_fall = true;
      ++ia;
    }
    while (ib < eb && end_of(b, ib).t == t) {
      CsgEnd e = end_of(b, ib);
      const bool entry = !(ib & 1);
      in_b = entry;
      if (diff) e.flip ^= 1;
      const bool raises = entry != diff;
      if (raises && !have_rise) rise = e, have_rise = true;
      if (!raises && !have_fall) fall = e, have_fall = true;
      ++ib;
    }
    const bool now = op_value(op, in_a, in_b);
    if (now == in_r) continue;
    in_r = now;
    if (now) {
      start = rise;
    } else {
      out[n++] = {start, fall};
    }
  }
  return n;
}

CsgSolid::CsgSolid(const scene::Csg& csg) {
  const int count = int(csg.nodes.size());
  if (count == 0) throw Error("csg tree has no nodes");
  nodes_.resize(size_t(count));
  // Depth-first from the root, children strictly after their parent (so no cycles), with the
  // transforms and materials accumulated down the path.
  struct Item {
    int node, depth, material;
    glm::dmat4 object_from_node;
  };
  struct Bounds {
    Bbox3f box;
    bool bounded;
  };
  std::vector<Item> stack{{0, 0, -1, glm::dmat4(1.0)}};
  std::vector<char> seen(size_t(count), 0);
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    const scene::CsgNode& sn = csg.nodes[size_t(it.node)];
    if (seen[size_t(it.node)]) throw Error("csg tree: a node is used twice");
    seen[size_t(it.node)] = 1;
    const glm::dmat4 m = it.object_from_node * glm::dmat4(sn.parent_from_node);
    const int material = sn.material >= 0 ? sn.material : it.material;
    Node& node = nodes_[size_t(it.node)];
    node.op = sn.op;
    if (sn.leaf) {
      if (int(leaves_.size()) >= scene::kMaxCsgLeaves)
        throw Error(fmt::format("csg tree has more than {} solids", scene::kMaxCsgLeaves));
      Leaf leaf{sn.shape, glm::inverse(m), m, glm::inverseTranspose(glm::dmat3(m)), material};
      if (!std::all_of(&leaf.leaf_from_object[0][0], &leaf.leaf_from_object[0][0] + 16,
                       [](double v) { return std::isfinite(v); }))
        throw Error("csg operand transform is singular");
      node.leaf = int(leaves_.size());
      leaves_.push_back(leaf);
      continue;
    }
    if (it.depth >= scene::kMaxCsgDepth)
      throw Error(fmt::format("csg nesting deeper than {} operations", scene::kMaxCsgDepth));
    if (!(sn.a > it.node && sn.a < count && sn.b > it.node && sn.b < count && sn.a != sn.b))
      throw Error("csg tree: bad operand indices");
    node.a = sn.a;
    node.b = sn.b;
    stack.push_back({sn.b, it.depth + 1, material, m});
    stack.push_back({sn.a, it.depth + 1, material, m});
  }
  // Bounds bottom-up: children come after their parents, so a reverse sweep sees them first.
  std::vector<Bounds> bounds(size_t(count), Bounds{{}, true});
  for (int i = count - 1; i >= 0; --i) {
    if (!seen[size_t(i)]) continue;
    const Node& nd = nodes_[size_t(i)];
    Bounds& r = bounds[size_t(i)];
    if (nd.leaf >= 0) {
      const Leaf& l = leaves_[size_t(nd.leaf)];
      r.bounded = !std::holds_alternative<scene::Plane>(l.shape);
      if (r.bounded) r.box = transformed(leaf_local_bounds(l.shape), l.object_from_leaf);
      continue;
    }
    const Bounds &a = bounds[size_t(nd.a)], &b = bounds[size_t(nd.b)];
    if (nd.op == scene::CsgOp::Union) {
      r = {unite(a.box, b.box), a.bounded && b.bounded};
    } else if (nd.op == scene::CsgOp::Difference) {
      r = a;
    } else if (a.bounded && b.bounded) {
      r = {cgpipe::intersect(a.box, b.box), true};
      if (r.box.empty()) r.box = a.box;  // the solid is empty; any box will do
    } else {
      r = a.bounded ? a : b;
    }
  }
  bounds_ = bounds[0].box;
  bounded_ = bounds[0].bounded;
}

int CsgSolid::eval(int ni, const glm::dvec3& o, const glm::dvec3& d, CsgSpan* buf, int cap) const {
  const Node& nd = nodes_[size_t(ni)];
  if (nd.leaf >= 0) {
    const Leaf& l = leaves_[size_t(nd.leaf)];
    const glm::dvec3 lo = glm::dvec3(l.leaf_from_object * glm::dvec4(o, 1.0));
    const glm::dvec3 ld = glm::dvec3(l.leaf_from_object * glm::dvec4(d, 0.0));
    return leaf_spans(l.shape, lo, ld, int16_t(nd.leaf), buf);
  }
  // Results in buf[0, n); buf[n, cap) is scratch. Peak use of a subtree of L leaves is 4L
  // spans (see csg.hpp's kMaxCsgSpans), which the caller's buffer of 2 kMaxCsgSpans covers.
  const int na = eval(nd.a, o, d, buf, cap);
  if (na == 0 && nd.op != scene::CsgOp::Union) return 0;
  const int nb = eval(nd.b, o, d, buf + na, cap - na);
  if (nb == 0) return nd.op == scene::CsgOp::Intersection ? 0 : na;
  if (nd.op == scene::CsgOp::Union && na == 0) {
    std::copy(buf + na, buf + na + nb, buf);
    return nb;
  }
  CsgSpan* tmp = buf + na + nb;
  const int n = combine_spans(nd.op, buf, na, buf + na, nb, tmp);
  std::copy(tmp, tmp + n, buf);
  return n;
}

int CsgSolid::spans(glm::dvec3 o, glm::dvec3 d, CsgSpan* out) const {
  CsgSpan buf[2 * kMaxCsgSpans];
  const int n = eval(0, o, d, buf, 2 * kMaxCsgSpans);
  std::copy(buf, buf + n, out);
  return n;
}

bool CsgSolid::intersect(glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, CsgHit& hit) const {
  CsgSpan buf[2 * kMaxCsgSpans];
  const int n = eval(0, o, d, buf, 2 * kMaxCsgSpans);
  for (int i = 0; i < n; ++i) {
    const CsgSpan& s = buf[i];
    if (!(s.in.t < t_max)) break;
    const bool entering = s.in.t > t_min;
    const CsgEnd& e = entering ? s.in : s.out;
    if (!(e.t > t_min && e.t < t_max) || e.leaf < 0) continue;
    const Leaf& l = leaves_[size_t(e.leaf)];
    const glm::dvec3 lo = glm::dvec3(l.leaf_from_object * glm::dvec4(o, 1.0));
    const glm::dvec3 ld = glm::dvec3(l.leaf_from_object * glm::dvec4(d, 0.0));
    CsgHit h;
    leaf_surface(l.shape, e.face, lo + e.t * ld, h);
    hit.t = e.t;
    hit.point = glm::dvec3(l.object_from_leaf * glm::dvec4(h.point, 1.0));
    glm::dvec3 nrm = glm::normalize(l.normal_to_object * h.normal);
    hit.normal = e.flip ? -nrm : nrm;
    hit.uv = h.uv;
    const SurfaceDerivatives sd =
        std::visit([&](const auto& shape) { return surface_derivatives(shape, h.point, h.normal); }, l.shape);
    const glm::dmat3 object_from_leaf(l.object_from_leaf);
    hit.dpdu = object_from_leaf * sd.dpdu;
    hit.dpdv = object_from_leaf * sd.dpdv;
    hit.material = l.material;
    hit.entering = entering;
    return true;
  }
  return false;
}

bool CsgSolid::inside_node(int ni, const glm::dvec3& p) const {
  const Node& nd = nodes_[size_t(ni)];
  if (nd.leaf >= 0) {
    const Leaf& l = leaves_[size_t(nd.leaf)];
    return leaf_inside(l.shape, glm::dvec3(l.leaf_from_object * glm::dvec4(p, 1.0)));
  }
  return op_value(nd.op, inside_node(nd.a, p), inside_node(nd.b, p));
}

bool CsgSolid::inside(glm::dvec3 p) const { return inside_node(0, p); }

}  // namespace cgpipe::raytrace
