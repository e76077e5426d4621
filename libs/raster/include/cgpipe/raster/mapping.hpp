// Surface mapping beyond the diffuse texture: tangent frames, bump mapping (Blinn 1978) by a
// height map or a tangent-space normal map, and displacement mapping (Cook 1984) by
// tessellating and moving vertices along their normals before visibility.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <span>
#include <vector>

#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/scene/texture.hpp"

namespace cgpipe::raster {

// Per-vertex tangent frames from the UVs, in the spirit of Mikktspace: each triangle's
// dP/du (and the sign of its uv orientation) accumulated into its vertices — vertices with
// the same position, normal and uv (even when stored apart) get the same tangent — then
// Gram-Schmidt against the vertex normal. w = ±1 is the handedness: bitangent =
// w · cross(normal, tangent.xyz). Degenerate uv gives any unit tangent perpendicular to n.
// Corners are weighted by their angle; never NaN (zero normals, collapsed triangles, non-finite
// positions fall back to a fixed perpendicular). Throws cgpipe::Error when the attribute
// arrays differ in length or an index is out of range.
std::vector<glm::vec4> compute_tangents(std::span<const glm::vec3> positions, std::span<const glm::vec3> normals,
                                        std::span<const glm::vec2> uvs, std::span<const uint32_t> indices);

// The height-map bump normal at texture coordinate st: the gradient (dh/ds, dh/dt) of the
// red channel by central differences one texel apart at level of detail lambda, scaled by
// `scale`, tilts the unit normal n within the tangent frame (t, b): normalize(n - scale ·
// (dh/ds · t + dh/dt · b)). A constant height map returns n exactly. "One texel" is a texel
// of the level sample() reads (trilinear: floor(lambda), clamped to the last level; other
// filters: level 0), and the samples go through `sampler`, so its wrap mode applies at the
// edges. Height differences within float rounding (1e-6 relative) count as flat; an empty
// texture returns n.
glm::vec3 bump_normal(const scene::Texture& height, const scene::Sampler& sampler, glm::vec2 st, float lambda,
                      float scale, glm::vec3 n, glm::vec3 t, glm::vec3 b);

// The normal-map normal at st: m = 2 · texel - 1 in the tangent frame, normalize(m.x t + m.y b
// + m.z n). The flat texel (0.5, 0.5, 1) returns n exactly; so do an empty texture and a
// texel giving a zero vector.
glm::vec3 normal_map_normal(const scene::Texture& nmap, const scene::Sampler& sampler, glm::vec2 st, float lambda,
                            glm::vec3 n, glm::vec3 t, glm::vec3 b);

// Displacement mapping of a mesh in place (object space): splits every triangle 1:4 at edge
// midpoints (positions, normals, uvs interpolated; normals renormalized) until no edge is
// longer than max_edge or the triangle count would pass max_triangles, then moves each
// vertex by scale · h(uv) along its normal. Vertices at one position (uv seams, split normals)
// move by one offset — the mean of their h · n — so the surface does not crack. Normals are
// then recomputed from the displaced surface (area-weighted, across seams). Tangents, if
// present, are cleared (recompute after). A level is applied only when 4x the current count
// fits max_triangles (and 2^26, a hard ceiling), so the budget is never passed and a mesh
// already above it is moved without subdividing; max_edge <= 0 subdivides as far as the
// budget allows. Heights are the red channel of level 0. Throws cgpipe::Error
// (before changing the mesh) for a non-finite scale, NaN max_edge, an empty map, inconsistent
// arrays, or offsets that would leave float range.
void displace_mesh(RasterMesh& mesh, const scene::Texture& height, const scene::Sampler& sampler, float scale,
                   float max_edge, uint64_t max_triangles);

// The edge length displacement tessellates to by default: the diagonal of the mesh's bounds
// over 128 (a fixed, resolution-independent length).
float default_displacement_edge(const RasterMesh& mesh);

}  // namespace cgpipe::raster
