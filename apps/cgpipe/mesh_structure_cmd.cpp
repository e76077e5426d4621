// `cgpipe mesh structure MESH --as KIND` prints the textbook tables of a mesh structure;
// `cgpipe mesh strips MESH [-o OUT.json] [--fans]` stripifies (or fan-covers) the
// triangulated mesh and reports indices per triangle (SPEC.md section 6).
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/strips.hpp"
#include "cgpipe/mesh/structure_tables.hpp"
#include "cli.hpp"

namespace cgpipe::cli {

namespace {
void print(const std::string& s) { std::fwrite(s.data(), 1, s.size(), stdout); }
}  // namespace

void add_mesh_structure_commands(CLI::App& app, Context& ctx) {
  CLI::App* mesh_cmd = app.get_subcommand("mesh");

  struct StructureOptions {
    std::string input, kind;
    bool repair = false;
    uint32_t max_faces = 10000;
  };
  auto so = std::make_shared<StructureOptions>();
  CLI::App* st = mesh_cmd->add_subcommand(
      "structure", "print the textbook tables of a mesh structure (small meshes)");
  st->add_option("MESH", so->input, "mesh file")->required();
  st->add_option("--as", so->kind, "indexed | triangle-neighbor | winged-edge | half-edge")
      ->required()
      ->check(CLI::IsMember({"indexed", "triangle-neighbor", "winged-edge", "half-edge"}));
  st->add_flag("--repair", so->repair,
               "split non-manifold vertices and detach extra faces instead of refusing");
  st->add_option("--max-faces", so->max_faces,
                 "refuse meshes with more faces than this (default 10000)");
  ctx.on_run(st, [so] {
    mesh::IndexedMesh m = mesh::read_mesh(so->input);
    if (m.num_faces() > so->max_faces)
      throw Error(fmt::format("{} faces is too many to print as tables (at most {}; see "
                              "--max-faces)",
                              m.num_faces(), so->max_faces),
                  so->input);
    mesh::HalfEdgeFromIndexedOptions opt{.repair = so->repair};
    try {
      if (so->kind == "indexed")
        print(mesh::indexed_tables(m));
      else if (so->kind == "triangle-neighbor")
        print(mesh::triangle_neighbor_tables(mesh::TriangleNeighborMesh::from_indexed(m, opt)));
      else if (so->kind == "winged-edge")
        print(mesh::winged_edge_tables(mesh::WingedEdgeMesh::from_indexed(m, opt)));
      else
        print(mesh::half_edge_tables(mesh::HalfEdgeMesh::from_indexed(m, opt)));
    } catch (Error& e) {
      e.with_file(so->input);
      throw;
    }
  });

  struct StripOptions {
    std::string input, output;
    bool fans = false, no_swaps = false;
  };
  auto sp = std::make_shared<StripOptions>();
  CLI::App* sc = mesh_cmd->add_subcommand(
      "strips", "triangle strips (or fans) of the triangulated mesh: count and indices per "
                "triangle, restarts counted");
  sc->add_option("MESH", sp->input, "mesh file")->required();
  sc->add_option("-o,--output", sp->output, "write the strips as JSON");
  sc->add_flag("--fans", sp->fans, "a fan cover instead of strips");
  sc->add_flag("--no-swaps", sp->no_swaps, "strips without swaps (vertex repeats)");
  ctx.on_run(sc, [sp, &ctx] {
    double t0 = now_ms();
    mesh::IndexedMesh m = mesh::triangulate(mesh::read_mesh(sp->input));
    double t1 = now_ms();
    mesh::IndexSequences seqs = sp->fans ? mesh::fan_cover(m.face_vertices)
                                         : mesh::stripify(m.face_vertices,
                                                          {.swaps = !sp->no_swaps});
    double t2 = now_ms();
    size_t triangles = (sp->fans ? mesh::decode_fans(mesh::with_restarts(seqs))
                                 : mesh::decode_strips(mesh::with_restarts(seqs)))
                           .size() / 3;
    size_t restarts = seqs.size() ? seqs.size() - 1 : 0;
    size_t indices = seqs.indices.size() + restarts;
    double ipt = mesh::indices_per_triangle(indices, triangles);
    const char* what = sp->fans ? "fans" : "strips";
    print(fmt::format("{}: {}\ntriangles: {}\nindices: {} (including {} restarts)\n"
                      "indices per triangle: {:.4f}\n",
                      what, seqs.size(), triangles, indices, restarts, ipt));
    if (!sp->output.empty()) {
      json::Value o = json::Value::object();
      o.set("kind", what);
      o.set("triangles", triangles);
      o.set("indices", indices);
      o.set("indices_per_triangle", ipt);
      o.set("restart_index", size_t(mesh::kRestartIndex));
      json::Value::Array list;
      for (uint32_t s = 0; s < seqs.size(); ++s) {
        json::Value::Array one;
        for (uint32_t v : seqs[s]) one.push_back(json::Value(size_t(v)));
        list.push_back(json::Value(std::move(one)));
      }
      o.set(what, json::Value(std::move(list)));
      write_file_atomic(sp->output, o.dump() + "\n");
    }
    if (ctx.global.stats) {
      json::Value s = json::Value::object();
      s.set(what, size_t(seqs.size()));
      s.set("triangles", triangles);
      s.set("indices_per_triangle", ipt);
      s.set("read_ms", t1 - t0);
      s.set("time_ms", t2 - t1);
      ctx.print_stats(s);
    }
  });
}

}  // namespace cgpipe::cli
