// Sweep surfaces: a 2D cross-section moved along a 3D spine with rotation-minimizing frames by
// the double reflection method (Wang, Jüttler, Zheng & Liu, "Computation of Rotation Minimizing
// Frames", ACM TOG 27(1), 2008), Frenet frames for comparison, optional scale and twist along the
// spine, end caps; and surfaces of revolution (Foley et al., 2nd ed., 11.x "sweeps").
#pragma once

#include <glm/vec2.hpp>

#include <cstddef>
#include <span>
#include <vector>

#include "cgpipe/geometry/curves.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::geometry {

// An orthonormal right-handed frame at a spine point: normal × binormal = tangent.
struct Frame {
  Point origin, tangent, normal, binormal;
};

// Samples of a spine: points and unit tangents (and, from curves, second derivatives for the
// Frenet frame).
struct SpineSamples {
  std::vector<Point> points, tangents, second;
};
// n >= 2 samples of a curve, uniform in parameter or in arc length.
SpineSamples sample_spine(const PiecewiseBezier& c, size_t n, bool arc_length);
// A polyline as spine: tangents are the normalized sums of the adjacent unit edge directions.
// Throws when it has fewer than 2 distinct points.
SpineSamples polyline_spine(std::span<const Point> points);

// Double reflection: reflect (r_i, t_i) in the bisector plane of x_i x_{i+1}, then in the
// plane that takes the reflected tangent to t_{i+1}. `initial_normal` (projected onto the plane
// of the first tangent) starts it; zero picks the axis least aligned with the first tangent.
std::vector<Frame> rotation_minimizing_frames(const SpineSamples& spine,
                                              const Point& initial_normal = Point(0.0));
// Frenet frames T = C'/|C'|, B = C' × C''/|C' × C''|, N = B × T (where C' ∥ C'' the previous
// normal is kept).
std::vector<Frame> frenet_frames(const SpineSamples& spine);
// Σ |rotation about the tangent| between consecutive frames after removing the minimal rotation
// that carries one tangent onto the next: the frames' twist (≈ 0 for rotation-minimizing frames,
// ∫|τ| ds for Frenet).
double total_twist(std::span<const Frame> frames);

// Largest grid (spine samples × section points, or profile points × (segments + 1)) that
// sweep() and revolve() build: 2^24 vertices, ~2^25 triangles (the scene's tessellation budget).
inline constexpr size_t kMaxSweepVertices = size_t(1) << 24;

struct SweepOptions {
  bool closed_section = true;  // the section is a loop
  bool caps = true;            // close both ends with the section polygon (closed sections)
  double scale_begin = 1, scale_end = 1;  // linear in arc length along the spine
  double twist_degrees = 0;               // section rotation at the end, linear in arc length
  Point initial_normal{0.0};
};
// Section point (x, y) at spine sample i is origin_i + s_i (x' normal_i + y' binormal_i), where
// (x', y') is (x, y) rotated by the twist. A counter-clockwise section gives outward normals.
// Normals are smooth (central differences over the grid), caps get the spine tangent;
// UVs: u along the section (by length), v along the spine (by length). Positions are shared
// between sides and caps (a closed section with caps is watertight); normals and UVs per corner.
// Throws cgpipe::Error before allocating when the grid exceeds kMaxSweepVertices.
mesh::IndexedMesh sweep(std::span<const glm::dvec2> section, const SpineSamples& spine,
                        const SweepOptions& opt = {});

struct RevolutionOptions {
  Point axis_origin{0.0};
  Point axis_direction{0.0, 1.0, 0.0};
  double angle_degrees = 360;  // (0, 360]; less leaves an open surface
  int segments = 64;
};
// The profile (r, h) — distance from the axis (>= 0) and height along it — rotated about the
// axis counter-clockwise; profiles running toward +h give outward normals. Points with r = 0
// become single pole vertices. Smooth vertex normals (angle-weighted), UVs (angle, profile length).
mesh::IndexedMesh revolve(std::span<const glm::dvec2> profile, const RevolutionOptions& opt = {});

}  // namespace cgpipe::geometry
