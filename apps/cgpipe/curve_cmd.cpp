// `cgpipe curve CURVE.json [-o OUT.json|OUT.png]`: evaluate a Hermite / Bezier / B-spline curve or
// refine a polygon by Chaikin / 4-point subdivision (curve_file.hpp); JSON samples on stdout or
// to OUT.json, or a plot: the curve by Xiaolin Wu lines, its control polygon by Bresenham and
// its control points by midpoint circles (raster2d), auto-framed, written atomically.
// The curves-and-surfaces command also turns surfaces into meshes (OUT by extension: obj, ply,
// stl, off, gltf, glb): a .bpt Bezier patch file (`--tessellation N` or adaptive `--tolerance E`,
// welded) or a JSON file {"sweep": {...}} holding SPEC section 3's sweep object; it prints a
// JSON summary (vertices, triangles, boundary edges) on stdout.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "cgpipe/geometry/bezier_patch.hpp"
#include "cgpipe/geometry/curve_file.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/topology.hpp"
#include "cgpipe/image/io.hpp"
#include "cgpipe/raster2d/line.hpp"
#include "cgpipe/raster2d/midpoint.hpp"
#include "cli.hpp"

namespace cgpipe::cli {
namespace {

using geometry::Point;

uint8_t to_byte(double c) { return uint8_t(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); }

Image8 plot_curve(const geometry::CurveJob& job, const geometry::CurveResult& res) {
  const geometry::CurvePlotOptions& o = job.plot;
  Image8 img(o.width, o.height, 3);
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = to_byte(o.background[size_t(c)]);
  // The control polygon: the points, plus for Hermite the tangent handles p ± m/3.
  std::vector<std::pair<Point, Point>> polygon;
  const auto& cp = job.points;
  if (job.type == geometry::CurveType::Hermite) {
    for (size_t i = 0; i < cp.size(); ++i) polygon.push_back({cp[i], cp[i] + job.tangents[i] / 3.0});
  } else {
    for (size_t i = 0; i + 1 < cp.size(); ++i) polygon.push_back({cp[i], cp[i + 1]});
    if (job.closed) polygon.push_back({cp.back(), cp.front()});
  }
  // Auto-framing: the bounding box of curve, polygon and points (x, y; z is dropped).
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  auto grow = [&](const Point& p) {
    for (int a = 0; a < 2; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  };
  for (const Point& p : res.points) grow(p);
  for (const auto& [a, b] : polygon) grow(a), grow(b);
  for (const Point& p : cp) grow(p);
  const double dx = hi[0] - lo[0], dy = hi[1] - lo[1];
  if (!std::isfinite(dx) || !std::isfinite(dy)) fail("the curve's extent is too large to plot");
  const double aw = std::max(1.0, double(o.width - 1 - 2 * o.margin));
  const double ah = std::max(1.0, double(o.height - 1 - 2 * o.margin));
  double s = std::min(dx > 0 ? aw / dx : 1e300, dy > 0 ? ah / dy : 1e300);
  if (s == 1e300) s = 1.0;
  const double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
  auto px = [&](const Point& p) { return 0.5 * (o.width - 1) + (p.x - cx) * s; };
  auto py = [&](const Point& p) { return 0.5 * (o.height - 1) + (p.y - cy) * s; };
  auto ipt = [](double v) { return int64_t(std::floor(v + 0.5)); };
  const raster2d::Bounds bounds = raster2d::Bounds::image(o.width, o.height);
  auto paint = [&](int x, int y, const std::array<double, 3>& color, float cov) {
    uint8_t* q = img.pixel(x, y);
    for (int c = 0; c < 3; ++c)
      q[c] = to_byte((q[c] / 255.0) * (1.0 - cov) + color[size_t(c)] * cov);
  };
  for (const auto& [a, b] : polygon)
    raster2d::bresenham_line({ipt(px(a)), ipt(py(a))}, {ipt(px(b)), ipt(py(b))}, bounds,
                             [&](int x, int y) { paint(x, y, o.polygon_color, 1.0f); });
  const size_t n = res.points.size();
  const size_t edges = res.closed ? n : (n > 0 ? n - 1 : 0);
  for (size_t i = 0; i < edges; ++i) {
    const Point& a = res.points[i];
    const Point& b = res.points[(i + 1) % n];
    raster2d::wu_line(px(a), py(a), px(b), py(b), bounds,
                      [&](int x, int y, float c) { paint(x, y, o.curve_color, c); });
  }
  for (const Point& p : cp)
    for (int r = std::max(0, o.point_radius - 1); r <= o.point_radius; ++r)
      raster2d::midpoint_circle({ipt(px(p)), ipt(py(p))}, r, bounds,
                                [&](int x, int y) { paint(x, y, o.point_color, 1.0f); });
  return img;
}

}  // namespace

void add_curve_command(CLI::App& app, Context& ctx) {
  struct Args {
    std::string input, output;
    int width = 0, height = 0;
    int tessellation = 16;
    double tolerance = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "curve", "evaluate a Hermite / Bezier / B-spline curve or subdivide a polygon; JSON or a PNG plot");
  cmd->add_option("CURVE", args->input, "curve file (JSON, see curve_file.hpp)")->required();
  cmd->add_option("-o,--output", args->output, "OUT.json (samples) or OUT.png (plot); default: JSON on stdout");
  cmd->add_option("--width", args->width, "plot width in pixels (overrides plot.width)")->check(CLI::Range(8, 8192));
  cmd->add_option("--height", args->height, "plot height in pixels (overrides plot.height)")->check(CLI::Range(8, 8192));
  cmd->add_option("--tessellation", args->tessellation, ".bpt input: quads per patch side")->check(CLI::Range(1, 1024));
  cmd->add_option("--tolerance", args->tolerance, ".bpt input: adaptive tessellation to this distance")
      ->check(CLI::PositiveNumber);
  ctx.on_run(cmd, [args, &ctx] {
    const double t0 = now_ms();
    const bool patches = file_extension(args->input) == "bpt";
    json::Value root;
    if (!patches) root = json::parse_file(args->input);
    if (patches || (root.is_object() && root.find("sweep"))) {
      if (args->output.empty()) throw Error("a surface needs -o OUT (obj, ply, stl, off, gltf, glb)");
      mesh::format_from_path(args->output);  // the extension names a mesh format
      mesh::IndexedMesh m;
      size_t count = 0;
      try {
        if (patches) {
          const auto ps = geometry::read_bpt_file(args->input);
          count = ps.size();
          geometry::PatchTessellationOptions opt;
          opt.level = args->tessellation;
          opt.tolerance = args->tolerance;
          m = geometry::tessellate_patches(ps, opt);
        } else {
          json::ObjectReader r(root, "surface file");
          const json::Value& sw = r.required("sweep");
          r.finish();
          m = geometry::sweep_from_json(sw);
        }
      } catch (Error& e) {
        e.with_file(args->input);
        throw;
      }
      const double t1 = now_ms();
      mesh::write_mesh(args->output, m);
      const mesh::MeshInfo info = mesh::mesh_info(m);
      json::Value s = json::Value::object();
      if (patches) s.set("patches", count);
      s.set("vertices", size_t(info.vertices));
      s.set("triangles", size_t(info.faces));
      s.set("boundary_edges", size_t(info.boundary_edges));
      s.set("boundary_loops", size_t(info.boundary_loops));
      s.set("closed", info.closed);
      if (ctx.global.stats) {
        s.set("tessellate_ms", t1 - t0);
        s.set("total_ms", now_ms() - t0);
      }
      ctx.print_stats(s);
      return;
    }
    const std::string ext = args->output.empty() ? "json" : file_extension(args->output);
    if (ext != "json" && ext != "png")
      throw Error("the output must be a .json or .png file", args->output);
    geometry::CurveJob job;
    try {
      job = geometry::parse_curve_job(root);
    } catch (Error& e) {
      e.with_file(args->input);
      throw;
    }
    if (args->width) job.plot.width = args->width;
    if (args->height) job.plot.height = args->height;
    geometry::CurveResult res;
    try {
      res = geometry::run_curve_job(job);
    } catch (Error& e) {
      e.with_file(args->input);
      throw;
    }
    const double t1 = now_ms();
    if (ext == "png") {
      write_png(args->output, plot_curve(job, res));
    } else {
      std::string text = geometry::curve_result_json(job, res).dump();
      text.push_back('\n');
      if (args->output.empty()) std::fwrite(text.data(), 1, text.size(), stdout);
      else write_file_atomic(args->output, text);
    }
    if (ctx.global.stats) {
      json::Value s = json::Value::object();
      s.set("evaluate_ms", t1 - t0);
      s.set("total_ms", now_ms() - t0);
      s.set("points", res.points.size());
      ctx.print_stats(s);
    }
  });
}

}  // namespace cgpipe::cli
