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
std::vector<glm::vec4> compute_tangents(std::span<const glm::vec3> positions, std::span<const glm::vec3> normals,
                                        std::span<const glm::vec2> uvs, std::span<const uint32_t> indices);

// The height-map bump normal at texture coordinate st: the gradient (dh/ds, dh/dt) of the
// red channel by central differences one texel apart at level of detail lambda, scaled by
// `scale`, tilts the unit normal n within the tangent frame (t, b): normalize(n - scale ·
// (dh/ds · t + dh/dt · b)). A constant height map returns n exactly.
glm::vec3 bump_normal(const scene::Texture& height, const scene::Sampler& sampler, glm::vec2 st, float lambda,
                      float scale, glm::vec3 n, glm::vec3 t, glm::vec3 b);

// The normal-map normal at st: m = 2 · texel - 1 in the tangent frame, normalize(m.x t + m.y b
// + m.z n). The flat texel (0.5, 0.5, 1) returns n (up to rounding of t, b orthonormality).
glm::vec3 normal_map_normal(const scene::Texture& nmap, const scene::Sampler& sampler, glm::vec2 st, float lambda,
                            glm::vec3 n, glm::vec3 t, glm::vec3 b);

// Displacement mapping of a mesh in place (object space): splits every triangle 1:4 at edge
// midpoints (positions, normals, uvs interpolated; normals renormalized) until no edge is
// longer than max_edge or the triangle count would pass max_triangles, then moves each
// vertex by scale · h(uv) along its normal. Vertices at one position (uv seams, split normals)
// move by one offset — the mean of their h · n — so the surface does not crack. Normals are
// then recomputed from the displaced surface (area-weighted, across seams). Tangents, if
// present, are cleared (recompute after).
void displace_mesh(RasterMesh& mesh, const scene::Texture& height, const scene::Sampler& sampler, float scale,
                   float max_edge, uint64_t max_triangles);

// The edge length displacement tessellates to by default: the diagonal of the mesh's bounds
// over 128 (a fixed, resolution-independent length).
float default_displacement_edge(const RasterMesh& mesh);

}  // namespace cgpipe::raster
