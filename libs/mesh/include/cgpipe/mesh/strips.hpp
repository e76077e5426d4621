// Triangle strips and fans (Foley et al., "Computer Graphics: Principles and Practice", 2nd
// ed., sec. 12.5.2; Evans, Skiena & Varshney, "Optimizing triangle strips for fast
// rendering", 1996 (the SGI / STRIPE greedy); OpenGL's GL_TRIANGLE_STRIP, GL_TRIANGLE_FAN and
// primitive restart).
//
// A strip (v0, v1, v2, v3, ...) holds the triangles (v_i, v_i+1, v_i+2) for even i and
// (v_i+1, v_i, v_i+2) for odd i, so all keep the winding of the first; triangles with a
// repeated vertex are degenerate and skipped when decoding (they implement swaps and joins).
// A fan (c, r0, r1, ...) holds the triangles (c, r_i, r_i+1).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::mesh {

inline constexpr uint32_t kRestartIndex = 0xffffffffu;

// Several index sequences (strips or fans) in one array: sequence s is
// indices[offsets[s] .. offsets[s+1]).
struct IndexSequences {
  std::vector<uint32_t> indices;
  std::vector<uint32_t> offsets{0};
  uint32_t size() const { return uint32_t(offsets.size() - 1); }
  std::span<const uint32_t> operator[](uint32_t s) const {
    return {indices.data() + offsets[s], offsets[s + 1] - offsets[s]};
  }
  void add(std::span<const uint32_t> seq);
};

struct StripifyOptions {
  // Let a strip turn the "wrong" way by repeating a vertex (one degenerate triangle, one
  // index) instead of ending it (a restart and two indices).
  bool swaps = true;
  // Start each strip in the rotation of its first triangle that yields the longest strip.
  bool lookahead = true;
};

// Greedy stripification of a triangle list (3 indices per triangle, counter-clockwise):
// each strip starts at an unused triangle with the fewest unused neighbours (SGI's rule,
// most recently touched first for locality) and grows through the neighbour across its
// last edge, swapping when only the other free edge continues. Neighbours are found by
// reversed directed edges, so every strip keeps the input orientation. Degenerate input
// triangles (a repeated index) are dropped; all others appear exactly once.
IndexSequences stripify(std::span<const uint32_t> triangles, const StripifyOptions& opt = {});

// One index list with `restart` between sequences (for glPrimitiveRestartIndex).
std::vector<uint32_t> with_restarts(const IndexSequences& seqs, uint32_t restart = kRestartIndex);
// All strips joined into one strip by degenerate triangles (2 or 3 indices per join, chosen
// so every strip keeps its winding).
std::vector<uint32_t> join_strips(const IndexSequences& strips);

// Decoding back to a triangle list (degenerate triangles skipped); `restart` separates
// sequences.
std::vector<uint32_t> decode_strips(std::span<const uint32_t> indices,
                                    uint32_t restart = kRestartIndex);
std::vector<uint32_t> decode_fans(std::span<const uint32_t> indices,
                                  uint32_t restart = kRestartIndex);

// Fans: a convex polygon (v0 .. vn-1) is the fan (v0, v1, ..., vn-1); every face of a mesh
// as one fan (exact for convex faces, like Triangulation::Fan).
IndexSequences polygon_fans(const IndexedMesh& mesh);
// A fan cover of a triangle list: greedily, each unused triangle grows the longest fan
// around one of its corners through unused neighbours (a closed fan repeats its first rim
// vertex). Degenerate triangles are dropped; all others appear exactly once.
IndexSequences fan_cover(std::span<const uint32_t> triangles);

// Index count per triangle (restart markers counted when the indices contain them).
inline double indices_per_triangle(size_t index_count, size_t triangle_count) {
  return triangle_count == 0 ? 0.0 : double(index_count) / double(triangle_count);
}

}  // namespace cgpipe::mesh
