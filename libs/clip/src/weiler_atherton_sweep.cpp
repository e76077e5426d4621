// Sweep-line broad phase for Weiler-Atherton clipping. Segments enter the sweep in order
// of their left x; the active lists hold the segments whose x-range still overlaps the
// sweep position, and an entering segment is tested (exactly) against the active ones
// whose y-range overlaps its own. Expired segments are dropped while scanning, so the
// cost is O(n log n + sum of active sizes): near-linear for smooth polygons, where a
// vertical line meets few edges. Dirty and clean segments are kept in separate lists so
// that the re-check rounds after snap rounding only pay for segments that changed.
#include "weiler_atherton_sweep.hpp"

#include <algorithm>

namespace cgpipe::clip::wa {

namespace {

struct Entry {
  int64_t key;
  uint32_t id;
};

struct Active {
  int64_t xmax, ymin, ymax;
  uint32_t id;
};

void push_meeting(const Meeting& m, uint32_t s, uint32_t t, std::vector<Split>& out) {
  for (int k = 0; k < m.n_s; ++k) out.push_back({s, m.on_s[k]});
  for (int k = 0; k < m.n_t; ++k) out.push_back({t, m.on_t[k]});
}

}  // namespace

bool find_splits(std::span<const ISegment> segs, std::span<const uint8_t> dirty,
                 std::vector<Split>& out) {
  bool collinear = false;
  std::vector<Entry> order(segs.size());
  for (size_t i = 0; i < segs.size(); ++i)
    order[i] = {std::min(segs[i].a.x, segs[i].b.x), uint32_t(i)};
  std::sort(order.begin(), order.end(), [](const Entry& p, const Entry& q) {
    return p.key != q.key ? p.key < q.key : p.id < q.id;
  });

  std::vector<Active> act_dirty, act_clean;
  // Tests segment `id` against the still-active members of `act`, dropping the expired.
  auto scan = [&](std::vector<Active>& act, const Active& me, int64_t xmin) {
    const ISegment& s = segs[me.id];
    size_t keep = 0;
    for (size_t r = 0; r < act.size(); ++r) {
      const Active e = act[r];
      if (e.xmax < xmin) continue;
      act[keep++] = e;
      if (e.ymax < me.ymin || e.ymin > me.ymax) continue;
      Meeting m = meet(segs[e.id], s);
      collinear |= m.collinear;
      if (m.n_s | m.n_t) push_meeting(m, e.id, me.id, out);
    }
    act.resize(keep);
  };

  for (const Entry& en : order) {
    const ISegment& s = segs[en.id];
    Active me{std::max(s.a.x, s.b.x), std::min(s.a.y, s.b.y), std::max(s.a.y, s.b.y), en.id};
    if (dirty[en.id]) {
      scan(act_clean, me, en.key);
      scan(act_dirty, me, en.key);
      act_dirty.push_back(me);
    } else {
      scan(act_dirty, me, en.key);
      act_clean.push_back(me);
    }
  }
  return collinear;
}

namespace {

// y of segment (l, r), l.x < r.x, at x = X, as the fraction num / (r.x - l.x).
Int128 y_numerator(const ISegment& s, int64_t X) {
  return Int128(s.a.y) * (s.b.x - X) + Int128(s.b.y) * (X - s.a.x);
}

// True when segment p is above segment q just right of x = X (both span X, left to right).
bool higher(const ISegment& p, const ISegment& q, int64_t X) {
  Int128 dp = p.b.x - p.a.x, dq = q.b.x - q.a.x;
  Int128 lhs = y_numerator(p, X) * dq, rhs = y_numerator(q, X) * dp;
  if (lhs != rhs) return lhs > rhs;
  return Int128(p.b.y - p.a.y) * dq > Int128(q.b.y - q.a.y) * dp;
}

}  // namespace

namespace {

// Whether non-vertical segment s (left to right) spans x = X + eps below the ray start.
bool below_ray(const ISegment& s, const IPoint& q) {
  if (!(s.a.x <= q.x && q.x < s.b.x)) return false;
  int o = orient(s.a, s.b, q);
  return o > 0 || (o == 0 && s.b.y < s.a.y);
}

}  // namespace

std::vector<uint32_t> segments_below(std::span<const ISegment> segs,
                                     std::span<const IPoint> queries) {
  std::vector<uint32_t> result(queries.size(), kNoSegment);
  if (queries.size() <= 8) {
    for (size_t k = 0; k < queries.size(); ++k) {
      const IPoint q = queries[k];
      ISegment best_s{};
      for (size_t i = 0; i < segs.size(); ++i) {
        ISegment s = segs[i];
        if (s.a.x == s.b.x) continue;
        if (s.a.x > s.b.x) std::swap(s.a, s.b);
        if (below_ray(s, q) && (result[k] == kNoSegment || higher(s, best_s, q.x)))
          result[k] = uint32_t(i), best_s = s;
      }
    }
    return result;
  }
  // Non-vertical segments oriented left to right, by left x.
  std::vector<ISegment> lr;
  std::vector<uint32_t> original;
  std::vector<Entry> order;
  for (size_t i = 0; i < segs.size(); ++i) {
    ISegment s = segs[i];
    if (s.a.x == s.b.x) continue;
    if (s.a.x > s.b.x) std::swap(s.a, s.b);
    order.push_back({s.a.x, uint32_t(lr.size())});
    lr.push_back(s);
    original.push_back(uint32_t(i));
  }
  std::sort(order.begin(), order.end(),
            [](const Entry& p, const Entry& q) { return p.key < q.key; });

  std::vector<Entry> qorder(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) qorder[i] = {queries[i].x, uint32_t(i)};
  std::sort(qorder.begin(), qorder.end(),
            [](const Entry& p, const Entry& q) { return p.key < q.key; });

  std::vector<uint32_t> active;
  size_t next = 0;
  for (const Entry& qe : qorder) {
    const IPoint q = queries[qe.id];
    const int64_t X = q.x;
    while (next < order.size() && order[next].key <= X) active.push_back(order[next++].id);
    uint32_t best = kNoSegment;
    size_t keep = 0;
    for (size_t r = 0; r < active.size(); ++r) {
      const uint32_t id = active[r];
      const ISegment& s = lr[id];
      if (s.b.x <= X) continue;  // ends at or before the ray (x = X + eps)
      active[keep++] = id;
      if (below_ray(s, q) && (best == kNoSegment || higher(s, lr[best], X))) best = id;
    }
    active.resize(keep);
    if (best != kNoSegment) result[qe.id] = original[best];
  }
  return result;
}

}  // namespace cgpipe::clip::wa
