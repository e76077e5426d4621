// Stripification and fan covers on a directed-edge adjacency: the neighbour across edge
// (a, b) of a triangle is a triangle holding (b, a), found in b's bucket of a counting sort
// of the edges by their first vertex (no hashing, linear time).
#include "cgpipe/mesh/strips.hpp"

#include <algorithm>
#include <array>

#include "cgpipe/core/check.hpp"

namespace cgpipe::mesh {

void IndexSequences::add(std::span<const uint32_t> seq) {
  indices.insert(indices.end(), seq.begin(), seq.end());
  offsets.push_back(uint32_t(indices.size()));
}

namespace {

constexpr uint32_t kNone = kInvalidIndex;

// Non-degenerate triangles and their neighbours across edge k = (v[k], v[k+1]).
struct Adjacency {
  std::vector<std::array<uint32_t, 3>> tri;
  std::vector<std::array<uint32_t, 3>> adj;

  explicit Adjacency(std::span<const uint32_t> t) {
    CGPIPE_CHECK(t.size() % 3 == 0);
    uint32_t nv = 0;
    for (size_t i = 0; i + 2 < t.size(); i += 3) {
      if (t[i] == t[i + 1] || t[i + 1] == t[i + 2] || t[i] == t[i + 2]) continue;
      tri.push_back({t[i], t[i + 1], t[i + 2]});
      nv = std::max({nv, t[i] + 1, t[i + 1] + 1, t[i + 2] + 1});
    }
    const uint32_t n = uint32_t(tri.size());
    std::vector<uint32_t> off(size_t(nv) + 1, 0);
    for (auto& x : tri)
      for (uint32_t v : x) ++off[v + 1];
    for (uint32_t v = 0; v < nv; ++v) off[v + 1] += off[v];
    std::vector<uint32_t> fill(off.begin(), off.end() - 1);
    std::vector<uint32_t> corner(3 * size_t(n));  // 3t + k: edge k of triangle t, from v[k]
    for (uint32_t i = 0; i < n; ++i)
      for (uint32_t k = 0; k < 3; ++k) corner[fill[tri[i][k]]++] = 3 * i + k;
    adj.assign(n, {kNone, kNone, kNone});
    for (uint32_t i = 0; i < n; ++i)
      for (uint32_t k = 0; k < 3; ++k) {
        uint32_t a = tri[i][k], b = tri[i][(k + 1) % 3];
        for (uint32_t j = off[b]; j < off[b + 1]; ++j) {
          uint32_t c = corner[j], u = c / 3;
          if (u != i && tri[u][(c % 3 + 1) % 3] == a) {
            adj[i][k] = u;
            break;
          }
        }
      }
  }
  uint32_t size() const { return uint32_t(tri.size()); }
  // Neighbour across the (undirected) edge {a, b} of triangle t.
  uint32_t across(uint32_t t, uint32_t a, uint32_t b) const {
    for (uint32_t k = 0; k < 3; ++k) {
      uint32_t x = tri[t][k], y = tri[t][(k + 1) % 3];
      if ((x == a && y == b) || (x == b && y == a)) return adj[t][k];
    }
    return kNone;
  }
  uint32_t third(uint32_t t, uint32_t a, uint32_t b) const {
    for (uint32_t v : tri[t])
      if (v != a && v != b) return v;
    return kNone;
  }
};

// Min-degree selection with lazy deletion; each degree bucket is a stack (locality).
class DegreeQueue {
 public:
  DegreeQueue(const Adjacency& a, const std::vector<uint8_t>& used) : a_(a), used_(used) {
    degree_.resize(a.size());
    for (uint32_t t = a.size(); t-- > 0;) {
      uint8_t d = 0;
      for (uint32_t n : a.adj[t]) d += n != kNone;
      degree_[t] = d;
      bucket_[d].push_back(t);
    }
  }
  void on_used(uint32_t t) {
    for (uint32_t n : a_.adj[t])
      if (n != kNone && !used_[n] && degree_[n] > 0) bucket_[--degree_[n]].push_back(n);
  }
  uint32_t pop() {
    for (auto& b : bucket_)
      while (!b.empty()) {
        uint32_t t = b.back();
        b.pop_back();
        if (!used_[t] && &b == &bucket_[degree_[t]]) return t;
      }
    return kNone;
  }

 private:
  const Adjacency& a_;
  const std::vector<uint8_t>& used_;
  std::vector<uint8_t> degree_;
  std::array<std::vector<uint32_t>, 4> bucket_;
};

// Grows one strip from triangle t in rotation r. With `out`, appends the strip and marks
// triangles used; without, only counts (marking with `stamp` in `probe`).
struct StripGrower {
  const Adjacency& a;
  std::vector<uint8_t>& used;
  std::vector<uint32_t>& probe;
  bool swaps;

  // Returns the number of triangles; `indices` gets the strip's index count.
  uint32_t grow(uint32_t t, uint32_t r, uint32_t stamp, std::vector<uint32_t>* out,
                DegreeQueue* queue, uint32_t* indices) {
    auto free = [&](uint32_t u) { return u != kNone && !used[u] && probe[u] != stamp; };
    auto take = [&](uint32_t u) {
      if (out) {
        used[u] = 1;
        queue->on_used(u);
      } else {
        probe[u] = stamp;
      }
    };
    uint32_t x = a.tri[t][r], y = a.tri[t][(r + 1) % 3], z = a.tri[t][(r + 2) % 3];
    if (out) out->insert(out->end(), {x, y, z});
    take(t);
    uint32_t count = 1, n_idx = 3;
    while (true) {
      uint32_t n = a.across(t, y, z);
      if (free(n)) {  // continue through the last edge
        uint32_t w = a.third(n, y, z);
        if (out) out->push_back(w);
        ++n_idx;
        x = y;
        y = z;
        z = w;
      } else if (swaps && free(n = a.across(t, x, z))) {
        // swap: ... x y z -> ... x y x z, then the next triangle over (x, z)
        uint32_t w = a.third(n, x, z);
        if (out) {
          out->back() = x;
          out->push_back(z);
          out->push_back(w);
        }
        n_idx += 2;
        y = z;
        z = w;
      } else {
        break;
      }
      t = n;
      take(t);
      ++count;
    }
    *indices = n_idx;
    return count;
  }
};

}  // namespace

IndexSequences stripify(std::span<const uint32_t> triangles, const StripifyOptions& opt) {
  Adjacency a(triangles);
  std::vector<uint8_t> used(a.size(), 0);
  std::vector<uint32_t> probe(a.size(), 0);
  DegreeQueue queue(a, used);
  StripGrower g{a, used, probe, opt.swaps};
  IndexSequences out;
  out.indices.reserve(triangles.size() / 2);
  uint32_t stamp = 0;
  for (uint32_t t; (t = queue.pop()) != kNone;) {
    uint32_t best = 0;
    bool best_swaps = opt.swaps;
    if (opt.lookahead) {
      // Each rotation, with and without swaps; the cheapest per triangle (its restart
      // counted) wins, ties to the longer strip.
      uint64_t best_count = 0, best_idx = 1;
      for (int sw = opt.swaps ? 1 : 0; sw >= 0; --sw)
        for (uint32_t r = 0; r < 3; ++r) {
          g.swaps = sw != 0;
          uint32_t idx = 0;
          uint64_t c = g.grow(t, r, ++stamp, nullptr, nullptr, &idx);
          uint64_t lhs = (idx + 1) * best_count, rhs = (best_idx + 1) * c;
          if (best_count == 0 || lhs < rhs || (lhs == rhs && c > best_count)) {
            best = r;
            best_swaps = sw != 0;
            best_count = c;
            best_idx = idx;
          }
        }
    }
    g.swaps = best_swaps;
    uint32_t idx = 0;
    g.grow(t, best, ++stamp, &out.indices, &queue, &idx);
    out.offsets.push_back(uint32_t(out.indices.size()));
  }
  return out;
}

std::vector<uint32_t> with_restarts(const IndexSequences& seqs, uint32_t restart) {
  std::vector<uint32_t> out;
  out.reserve(seqs.indices.size() + seqs.size());
  for (uint32_t s = 0; s < seqs.size(); ++s) {
    if (s) out.push_back(restart);
    auto q = seqs[s];
    out.insert(out.end(), q.begin(), q.end());
  }
  return out;
}

std::vector<uint32_t> join_strips(const IndexSequences& strips) {
  std::vector<uint32_t> out;
  for (uint32_t s = 0; s < strips.size(); ++s) {
    auto q = strips[s];
    if (q.empty()) continue;
    if (!out.empty()) {
      uint32_t last = out.back();
      bool odd = out.size() % 2 == 1;
      out.push_back(last);
      out.push_back(q[0]);
      if (odd) out.push_back(q[0]);
    }
    out.insert(out.end(), q.begin(), q.end());
  }
  return out;
}

namespace {
template <class Emit>
void for_each_sequence(std::span<const uint32_t> idx, uint32_t restart, Emit emit) {
  size_t s = 0;
  for (size_t i = 0; i <= idx.size(); ++i)
    if (i == idx.size() || idx[i] == restart) {
      emit(idx.subspan(s, i - s));
      s = i + 1;
    }
}
void push_triangle(std::vector<uint32_t>& out, uint32_t a, uint32_t b, uint32_t c) {
  if (a == b || b == c || a == c) return;
  out.insert(out.end(), {a, b, c});
}
}  // namespace

std::vector<uint32_t> decode_strips(std::span<const uint32_t> indices, uint32_t restart) {
  std::vector<uint32_t> out;
  for_each_sequence(indices, restart, [&](std::span<const uint32_t> s) {
    for (size_t i = 0; i + 2 < s.size(); ++i) {
      if (i % 2 == 0)
        push_triangle(out, s[i], s[i + 1], s[i + 2]);
      else
        push_triangle(out, s[i + 1], s[i], s[i + 2]);
    }
  });
  return out;
}

std::vector<uint32_t> decode_fans(std::span<const uint32_t> indices, uint32_t restart) {
  std::vector<uint32_t> out;
  for_each_sequence(indices, restart, [&](std::span<const uint32_t> s) {
    for (size_t i = 1; i + 1 < s.size(); ++i) push_triangle(out, s[0], s[i], s[i + 1]);
  });
  return out;
}

IndexSequences polygon_fans(const IndexedMesh& mesh) {
  IndexSequences out;
  for (uint32_t f = 0; f < mesh.num_faces(); ++f)
    if (mesh.face_size(FaceHandle(f)) >= 3) out.add(mesh.face(FaceHandle(f)));
  return out;
}

IndexSequences fan_cover(std::span<const uint32_t> triangles) {
  Adjacency a(triangles);
  std::vector<uint8_t> used(a.size(), 0);
  std::vector<uint32_t> probe(a.size(), 0);
  uint32_t stamp = 0;
  IndexSequences out;
  std::vector<uint32_t> cw, ccw, fan;
  // Around corner v of t: clockwise through edge (v, next) and counter-clockwise through
  // edge (prev, v), collecting unused triangles; returns the fan size.
  auto collect = [&](uint32_t t, uint32_t k) {
    ++stamp;
    probe[t] = stamp;
    cw.clear();
    ccw.clear();
    uint32_t v = a.tri[t][k];
    for (uint32_t u = t, j = k;;) {  // counter-clockwise: across edge (v[j+2], v[j])
      uint32_t n = a.adj[u][(j + 2) % 3];
      if (n == kNone || used[n] || probe[n] == stamp) break;
      probe[n] = stamp;
      ccw.push_back(n);
      u = n;
      j = uint32_t(std::find(a.tri[n].begin(), a.tri[n].end(), v) - a.tri[n].begin());
    }
    for (uint32_t u = t, j = k;;) {  // clockwise: across edge (v[j], v[j+1])
      uint32_t n = a.adj[u][j];
      if (n == kNone || used[n] || probe[n] == stamp) break;
      probe[n] = stamp;
      cw.push_back(n);
      u = n;
      j = uint32_t(std::find(a.tri[n].begin(), a.tri[n].end(), v) - a.tri[n].begin());
    }
    return 1 + cw.size() + ccw.size();
  };
  for (uint32_t t = 0; t < a.size(); ++t) {
    if (used[t]) continue;
    uint32_t best = 0;
    size_t best_n = 0;
    for (uint32_t k = 0; k < 3; ++k) {
      size_t n = collect(t, k);
      if (n > best_n) {
        best_n = n;
        best = k;
      }
    }
    collect(t, best);
    uint32_t v = a.tri[t][best];
    // the most clockwise triangle first: its rim starts with the vertex after v
    fan.assign({v});
    uint32_t first = cw.empty() ? t : cw.back();
    uint32_t j = uint32_t(std::find(a.tri[first].begin(), a.tri[first].end(), v) -
                          a.tri[first].begin());
    fan.push_back(a.tri[first][(j + 1) % 3]);
    auto add = [&](uint32_t u) {
      used[u] = 1;
      uint32_t i = uint32_t(std::find(a.tri[u].begin(), a.tri[u].end(), v) - a.tri[u].begin());
      fan.push_back(a.tri[u][(i + 2) % 3]);
    };
    for (size_t i = cw.size(); i-- > 0;) add(cw[i]);
    add(t);
    for (uint32_t u : ccw) add(u);
    out.add(fan);
  }
  return out;
}

}  // namespace cgpipe::mesh
