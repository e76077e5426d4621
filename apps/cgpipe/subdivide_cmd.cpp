// `cgpipe mesh subdivide IN -o OUT --scheme loop|catmull-clark|butterfly --levels N`
// (SPEC.md sections 2 and 6): a thin wrapper over cgpipe::geometry::subdivide.
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/geometry/subdivision.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cli.hpp"

namespace cgpipe::cli {

void add_mesh_subdivide_command(CLI::App& app, Context& ctx) {
  CLI::App* mesh_cmd = app.get_subcommand("mesh");
  struct Args {
    std::string input, output, scheme = "catmull-clark";
    int levels = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sc = mesh_cmd->add_subcommand(
      "subdivide", "subdivision surfaces: Loop, Catmull-Clark, modified butterfly (SPEC.md section 6)");
  sc->add_option("IN", a->input, "input mesh")->required();
  sc->add_option("-o,--output", a->output, "output mesh (format by extension)")->required();
  sc->add_option("--scheme", a->scheme, "loop | catmull-clark (default) | butterfly")
      ->check(CLI::IsMember({"loop", "catmull-clark", "butterfly"}));
  sc->add_option("--levels", a->levels, "refinement levels (default 1)")->check(CLI::Range(0, 16));
  ctx.on_run(sc, [a, &ctx] {
    mesh::IndexedMesh in = mesh::read_mesh(a->input);
    geometry::SubdivideOptions opt;
    opt.scheme = geometry::parse_subdivision_scheme(a->scheme);
    opt.levels = a->levels;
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
