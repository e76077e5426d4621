// The curve file of `cgpipe curve CURVE.json [-o OUT.json|OUT.png]` (SPEC.md section 2; the
// format is this project's, SPEC is silent): one curve, read strictly (unknown keys are errors
// with their line), evaluated with curves.hpp, written as JSON samples (the plot is drawn by
// the CLI, which may link raster2d).
//
//   {"type": "hermite" | "bezier" | "bspline" | "chaikin" | "four-point",
//    "points":   [[x, y] or [x, y, z], ...],  control points (all of one dimension),
//    "tangents": [[...], ...],    hermite only: one per point (the curve passes the points),
//    "degree":   N,               bezier: default points − 1 (one curve); smaller values make a
//                                 piecewise curve sharing end points ((points − 1) % N == 0);
//                                 bspline: default 3,
//    "knots":    "uniform" (default) | "open-uniform" | [k0, k1, ...]   bspline only,
//    "closed":   false,           chaikin / four-point: the polygon is a loop,
//    "iterations": 4,             chaikin / four-point: 0..20,
//    sampling (curves, not the subdivision schemes), one of:
//    "samples":  100,             uniform in the parameter (2..1e6; the default),
//    "tolerance": 0.01,           adaptive flattening to this max distance,
//    "arc_length": true,          with "samples": equally spaced by arc length,
//    "plot": {"width": 512, "height": 512, "margin": 16, "background": [1, 1, 1],
//             "curve_color": [0.1, 0.3, 0.9], "polygon_color": [0.6, 0.6, 0.6],
//             "point_color": [0.85, 0.1, 0.1], "point_radius": 3}}   PNG output only.
//
// Output: {"type": ..., "points": [[x, y(, z)], ...] (the dimension of the input),
//          "parameters": [...] (global parameter of each point; not for subdivision schemes),
//          "length": L (arc length by adaptive Gauss–Legendre quadrature; for subdivision
//          schemes the refined polygon's length, closing edge included),
//          "segments": S (polynomial pieces; refined polygon edges for subdivision schemes),
//          "control_points": N}.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "cgpipe/core/json.hpp"
#include "cgpipe/geometry/curves.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::geometry {

enum class CurveType { Hermite, Bezier, BSpline, Chaikin, FourPoint };
const char* curve_type_name(CurveType t);

struct CurvePlotOptions {
  int width = 512, height = 512, margin = 16;
  std::array<double, 3> background{1, 1, 1}, curve_color{0.1, 0.3, 0.9},
      polygon_color{0.6, 0.6, 0.6}, point_color{0.85, 0.1, 0.1};
  int point_radius = 3;
};

struct CurveJob {
  CurveType type = CurveType::Bezier;
  int dimension = 2;
  std::vector<Point> points, tangents;
  int degree = 3;
  std::vector<double> knots;  // bspline: resolved knot vector
  bool closed = false;
  int iterations = 4;
  size_t samples = 100;
  double tolerance = 0;  // > 0: adaptive flattening
  bool arc_length = false;
  CurvePlotOptions plot;
};

struct CurveResult {
  std::vector<Point> points;
  std::vector<double> parameters;  // empty for subdivision schemes
  double length = 0;
  size_t segments = 0;
  bool closed = false;  // the points form a loop
};

// Errors carry the line (no file).
CurveJob parse_curve_job(const json::Value& root);
// Errors carry the file and line.
CurveJob read_curve_file(const std::string& path);
// The curve as a piecewise Bezier (hermite, bezier, bspline types).
PiecewiseBezier curve_as_bezier(const CurveJob& job);
CurveResult run_curve_job(const CurveJob& job);
json::Value curve_result_json(const CurveJob& job, const CurveResult& result);

// SPEC.md section 3's `sweep` object, as a mesh (sweep.hpp):
//   {"section": [[x, y], ...],            the cross-section (counter-clockwise: outward normals)
//    "spine": {"bspline": [[x, y, z], ...], "degree": 3, "knots": "uniform"|"open-uniform"|[...]}
//           | {"bezier": [...], "degree": N} | {"hermite": [...], "tangents": [...]}
//           | {"polyline": [...]},
//    "samples": 64 (spine samples, 2..100000; a polyline spine uses its own points),
//    "arc_length": true, "closed": true (section loop), "caps": true,
//    "scale": [begin, end] (default [1, 1]), "twist": degrees (default 0),
//    "up": [x, y, z] (initial frame normal; default: picked from the first tangent)}
// Errors carry the line.
mesh::IndexedMesh sweep_from_json(const json::Value& object);

}  // namespace cgpipe::geometry
