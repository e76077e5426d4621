// `cgpipe mesh subdivide IN -o OUT --scheme loop|catmull-clark|butterfly --levels N`
// (SPEC.md sections 2 and 6): a thin wrapper over cgpipe::geometry::subdivide. Sharp edges:
// `--crease-angle DEG` (edges whose faces' normals differ by more, infinitely sharp) and
// `--crease V0,V1[,S]` (repeatable; 0-based vertex indices of the input, S default infinite).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/geometry/subdivision.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cli.hpp"

namespace cgpipe::cli {

namespace {

// "V0,V1" or "V0,V1,S".
geometry::SubdivisionCrease parse_crease(const std::string& text) {
  geometry::SubdivisionCrease c;
  unsigned long long v0 = 0, v1 = 0;
  double s = geometry::kInfiniteSharpness;
  int used = 0, n = std::sscanf(text.c_str(), "%llu,%llu%n,%lf%n", &v0, &v1, &used, &s, &used);
  if (n < 2 || size_t(used) != text.size() || text[0] == '-' || v0 > UINT32_MAX || v1 > UINT32_MAX ||
      !(s >= 0) || !std::isfinite(s))
    fail("--crease '{}': expected V0,V1 or V0,V1,S (vertex indices and a sharpness >= 0)", text);
  c.v0 = uint32_t(v0);
  c.v1 = uint32_t(v1);
  c.sharpness = float(std::min(s, double(geometry::kInfiniteSharpness)));
  return c;
}

}  // namespace

void add_mesh_subdivide_command(CLI::App& app, Context& ctx) {
  CLI::App* mesh_cmd = app.get_subcommand("mesh");
  struct Args {
    std::string input, output, scheme = "catmull-clark";
    int levels = 1;
    double crease_angle = 0;
    std::vector<std::string> creases;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sc = mesh_cmd->add_subcommand(
      "subdivide", "subdivision surfaces: Loop, Catmull-Clark, modified butterfly (SPEC.md section 6)");
  sc->add_option("IN", a->input, "input mesh")->required();
  sc->add_option("-o,--output", a->output, "output mesh (format by extension)")->required();
  sc->add_option("--scheme", a->scheme, "loop | catmull-clark (default) | butterfly")
      ->check(CLI::IsMember({"loop", "catmull-clark", "butterfly"}));
  sc->add_option("--levels", a->levels, "refinement levels (default 1)")->check(CLI::Range(0, 16));
  sc->add_option("--crease-angle", a->crease_angle,
                 "edges whose faces meet at more than DEG degrees are infinitely sharp (Loop, Catmull-Clark)")
      ->check(CLI::Range(0.0, 180.0));
  sc->add_option("--crease", a->creases,
                 "V0,V1[,S]: the edge between 0-based vertices V0 and V1 gets sharpness S (default "
                 "10 = infinite); repeatable");
  ctx.on_run(sc, [a, &ctx] {
    mesh::IndexedMesh in = mesh::read_mesh(a->input);
    geometry::SubdivideOptions opt;
    opt.scheme = geometry::parse_subdivision_scheme(a->scheme);
    opt.levels = a->levels;
    opt.crease_angle_deg = a->crease_angle;
    for (const std::string& c : a->creases) opt.creases.push_back(parse_crease(c));
    double t0 = now_ms();
    mesh::IndexedMesh out;
    try {
      out = geometry::subdivide(in, opt);
    } catch (Error& e) {
      e.with_file(a->input);
      throw;
    }
    double t1 = now_ms();
    mesh::write_mesh(a->output, out);
    std::string s = fmt::format("faces: {} -> {}\nvertices: {} -> {}\n", in.num_faces(),
                                out.num_faces(), in.num_vertices(), out.num_vertices());
    std::fwrite(s.data(), 1, s.size(), stdout);
    if (ctx.global.stats) {
      json::Value st = json::Value::object();
      st.set("faces_in", size_t(in.num_faces()));
      st.set("faces_out", size_t(out.num_faces()));
      st.set("vertices_out", size_t(out.num_vertices()));
      st.set("time_ms", t1 - t0);
      ctx.print_stats(st);
    }
  });
}

}  // namespace cgpipe::cli
