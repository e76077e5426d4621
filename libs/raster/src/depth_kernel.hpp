// The depth test of a small box of pixels eight at a time (AVX2, 32-bit edge values): the
// inner loop of depth passes and of deferred tiles' visibility pass (pipeline.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace cgpipe::raster::detail {

// A triangle of a depth pass (render_depth) after setup: only what the depth test reads.
struct DepthTri {
  int32_t x[3], y[3];  // window position, fixed point (8 sub-pixel bits), counter-clockwise
  float z[3];          // window depth in [0, 1] plus the polygon offset
  float inv_area;      // float(1 / area2), as TileRaster::set_edges computes it
  uint16_t xmin, ymin, xmax, ymax;  // pixel box tightened to the samples (images are <= 65536 wide)
  uint32_t id;                      // RasterMesh::object + 1 (DepthImage::object)
};
inline constexpr int kDepthSubpixelBits = 8;  // rasterizer.hpp's kSubpixelBits
// Boxes (in the tile) of at least this many pixels are left to the caller, which tests them
// against the tile's hierarchical z first (TileRaster::kHizMinBox).
inline constexpr int kDepthTileMaxBox = 64;

// The AVX2 kernel runs when the CPU has AVX2 and it is enabled (default on; tests turn it
// off to compare it with the portable loops, which then draw every triangle).
bool depth_box_kernel_available();
void set_depth_box_kernel(bool enabled);

// The covered pixels of the box [0, n) x [0, rows) (n, rows <= 64) of one triangle: pixel
// (x, y) is covered when E_i = e0[i] + x·sx[i] + y·sy[i] >= bias[i] for i = 0, 1, 2 (the
// integer edge functions at pixel centers; the caller checks |E_i| < 2^31 at the box
// corners, so every covered pixel's values are exact in 32 bits even though the per-pixel
// steps may wrap). A covered pixel's depth is clamp(float(E_0)·ia·z0 + float(E_1)·ia·z1 +
// float(E_2)·ia·z2, 0, 1) — the scalar loops' float operations, bit for bit — and it is
// stored where it is less than depth[y·stride + x] (reverse: or equal with
// ids[...] != ~0u, see depth_span_body); ids (may be null) receives id where stored.
// Pixels [0, own) of each row (own >= n) belong to the caller's thread: there eight pixels
// may be read and written back whole; beyond, only covered pixels are touched.
// Returns the number of covered pixels.
int depth_box_avx2(const int32_t e0[3], const int32_t sx[3], const int32_t sy[3], const int32_t bias[3], float ia,
                   const float z[3], int n, int rows, int own, float* depth, size_t stride, uint32_t* ids,
                   uint32_t id, bool reverse);

// A depth pass's triangles tris[bins[i] & 0xffffffff] for i in [from, count) in order, over
// the tile [tx0, tx1) x [ty0, ty1) (they own their pixels of depth and ids, stride wide),
// pixel centers, strict less, through depth_box_avx2's loops; stops at the first triangle
// whose box in the tile has kDepthTileMaxBox pixels or more or whose edge values do not fit
// in 32 bits, and returns its position (count when all were drawn); adds the covered pixels
// to *fragments.
uint32_t depth_tile_avx2(const DepthTri* tris, const uint64_t* bins, uint32_t from, uint32_t count, int tx0, int ty0,
                         int tx1, int ty1, float* depth, size_t stride, uint32_t* ids, uint64_t* fragments);

}  // namespace cgpipe::raster::detail
