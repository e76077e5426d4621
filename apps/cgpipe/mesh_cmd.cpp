// `cgpipe mesh <subcommand>` (SPEC.md sections 2 and 6): `info MESH [--json]` prints the
// topology and geometry of a mesh, `convert IN OUT [--binary]` changes its file format.
// Later subcommands (simplify, subdivide, compare, strips, structure) attach to `mesh` too.
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/topology.hpp"
#include "cli.hpp"

namespace cgpipe::cli {

namespace {

json::Value info_json(const mesh::MeshInfo& i) {
  json::Value o = json::Value::object();
  o.set("vertices", size_t(i.vertices));
  o.set("faces", size_t(i.faces));
  o.set("edges", size_t(i.edges));
  o.set("boundary_edges", size_t(i.boundary_edges));
  o.set("boundary_loops", size_t(i.boundary_loops));
  o.set("components", size_t(i.components));
  o.set("euler_characteristic", i.euler_characteristic);
  o.set("genus", i.genus ? json::Value(*i.genus) : json::Value(nullptr));
  o.set("edge_manifold", i.edge_manifold);
  o.set("vertex_manifold", i.vertex_manifold);
  o.set("manifold", i.manifold);
  o.set("oriented", i.oriented);
  o.set("closed", i.closed);
  o.set("degenerate_faces", size_t(i.degenerate_faces));
  json::Value bbox = json::Value::object();
  bbox.set("min", json::Value::Array{double(i.bbox_min.x), double(i.bbox_min.y), double(i.bbox_min.z)});
  bbox.set("max", json::Value::Array{double(i.bbox_max.x), double(i.bbox_max.y), double(i.bbox_max.z)});
  o.set("bbox", std::move(bbox));
  o.set("area", i.area);
  o.set("volume", i.volume ? json::Value(*i.volume) : json::Value(nullptr));
  return o;
}

void print_info_text(const std::string& path, const mesh::MeshInfo& i) {
  auto yn = [](bool b) { return b ? "yes" : "no"; };
  std::string s;
  auto app = std::back_inserter(s);
  fmt::format_to(app, "{}\n", path);
  fmt::format_to(app, "  vertices              {}\n  faces                 {}\n  edges                 {}\n",
                 i.vertices, i.faces, i.edges);
  fmt::format_to(app, "  boundary edges        {}\n  boundary loops        {}\n  components            {}\n",
                 i.boundary_edges, i.boundary_loops, i.components);
  fmt::format_to(app, "  euler characteristic  {}\n  genus                 {}\n", i.euler_characteristic,
                 i.genus ? fmt::format("{}", *i.genus) : std::string("undefined"));
  fmt::format_to(app, "  manifold              {} (edges {}, vertices {})\n", yn(i.manifold),
                 yn(i.edge_manifold), yn(i.vertex_manifold));
  fmt::format_to(app, "  oriented              {}\n  closed                {}\n  degenerate faces      {}\n",
                 yn(i.oriented), yn(i.closed), i.degenerate_faces);
  fmt::format_to(app, "  bbox                  [{}, {}, {}] .. [{}, {}, {}]\n", i.bbox_min.x, i.bbox_min.y,
                 i.bbox_min.z, i.bbox_max.x, i.bbox_max.y, i.bbox_max.z);
  fmt::format_to(app, "  area                  {}\n  volume                {}\n", i.area,
                 i.volume ? fmt::format("{}", *i.volume) : std::string("undefined (not closed and oriented)"));
  std::fwrite(s.data(), 1, s.size(), stdout);
}

}  // namespace

void add_mesh_command(CLI::App& app, Context& ctx) {
  CLI::App* mesh_cmd = app.add_subcommand("mesh", "mesh tools: info, convert (SPEC.md section 6)");
  mesh_cmd->require_subcommand(1);

  struct InfoOptions {
    std::string input;
    bool json = false;
  };
  auto info = std::make_shared<InfoOptions>();
  CLI::App* info_cmd = mesh_cmd->add_subcommand(
      "info", "vertices, faces, edges, boundary, components, Euler characteristic, genus, "
              "manifoldness, orientation, degenerate faces, bbox, area, volume");
  info_cmd->add_option("MESH", info->input, "mesh file (obj, ply, stl, off, gltf, glb)")->required();
  info_cmd->add_flag("--json", info->json, "print one JSON object");
  ctx.on_run(info_cmd, [info, &ctx] {
    double t0 = now_ms();
    mesh::IndexedMesh m = mesh::read_mesh(info->input);
    double t1 = now_ms();
    mesh::MeshInfo mi = mesh::mesh_info(m);
    double t2 = now_ms();
    if (info->json) {
      std::string s = info_json(mi).dump() + "\n";
      std::fwrite(s.data(), 1, s.size(), stdout);
    } else {
      print_info_text(info->input, mi);
    }
    if (ctx.global.stats) {
      json::Value s = json::Value::object();
      s.set("read_ms", t1 - t0);
      s.set("info_ms", t2 - t1);
      s.set("total_ms", now_ms() - t0);
      ctx.print_stats(s);
    }
  });

  struct ConvertOptions {
    std::string input, output;
    bool binary = false;
  };
  auto conv = std::make_shared<ConvertOptions>();
  CLI::App* conv_cmd = mesh_cmd->add_subcommand(
      "convert", "convert between OBJ, PLY, STL, OFF, glTF and GLB (by extension)");
  conv_cmd->add_option("IN", conv->input, "input mesh")->required();
  conv_cmd->add_option("OUT", conv->output, "output mesh (written atomically)")->required();
  conv_cmd->add_flag("--binary", conv->binary, "binary PLY / STL");
  ctx.on_run(conv_cmd, [conv, &ctx] {
    double t0 = now_ms();
    mesh::format_from_path(conv->output);  // refuse an unknown output type before reading
    mesh::IndexedMesh m = mesh::read_mesh(conv->input);
    double t1 = now_ms();
    mesh::write_mesh(conv->output, m, {.binary = conv->binary});
    double t2 = now_ms();
    if (ctx.global.stats) {
      json::Value s = json::Value::object();
      s.set("vertices", size_t(m.num_vertices()));
      s.set("faces", size_t(m.num_faces()));
      s.set("read_ms", t1 - t0);
      s.set("write_ms", t2 - t1);
      s.set("total_ms", now_ms() - t0);
      ctx.print_stats(s);
    }
  });
}

}  // namespace cgpipe::cli
