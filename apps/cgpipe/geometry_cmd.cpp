// `cgpipe mesh simplify IN -o OUT (--target-faces N | --ratio R) [--method qem|vertex-removal]
// [--max-error E] [--keep-boundary]` and `cgpipe mesh compare A B [--samples N] [--json]`
// (SPEC.md sections 2 and 6): thin wrappers over cgpipe::geometry.
#include <fmt/format.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/geometry/mesh_distance.hpp"
#include "cgpipe/geometry/simplify.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cli.hpp"

namespace cgpipe::cli {

namespace {

void print(const std::string& s) { std::fwrite(s.data(), 1, s.size(), stdout); }

double bbox_diagonal(const mesh::IndexedMesh& m) {
  if (m.positions.empty()) return 0;
  glm::dvec3 lo(m.positions[0]), hi(m.positions[0]);
  for (const glm::vec3& p : m.positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  return glm::length(hi - lo);
}

// --max-error: "0.01" is a fraction of the bounding-box diagonal, "1%" a percentage of it,
// "0.25abs" an absolute distance in model units.
double parse_max_error(const std::string& text, double diagonal) {
  std::string s = text;
  double scale = diagonal;
  if (s.size() > 3 && s.compare(s.size() - 3, 3, "abs") == 0) {
    s.resize(s.size() - 3);
    scale = 1;
  } else if (!s.empty() && s.back() == '%') {
    s.pop_back();
    scale = diagonal / 100;
  }
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size() || !(v >= 0) || !std::isfinite(v))
    fail("--max-error {}: expected a non-negative number, optionally followed by % or abs",
         text);
  return v * scale;
}

}  // namespace

void add_mesh_geometry_commands(CLI::App& app, Context& ctx) {
  CLI::App* mesh_cmd = app.get_subcommand("mesh");

  struct SimplifyArgs {
    std::string input, output, method = "qem", max_error;
    uint32_t target_faces = 0;
    double ratio = 0;
    bool keep_boundary = false, repair = false;
  };
  auto sa = std::make_shared<SimplifyArgs>();
  CLI::App* sc = mesh_cmd->add_subcommand(
      "simplify", "decimate a mesh: QEM edge collapse or vertex removal (SPEC.md section 6)");
  sc->add_option("IN", sa->input, "input mesh")->required();
  sc->add_option("-o,--output", sa->output, "output mesh (format by extension)")->required();
  auto* tf = sc->add_option("--target-faces", sa->target_faces, "target triangle count")
                 ->check(CLI::Range(1u, 0xffffffffu));
  auto* ra = sc->add_option("--ratio", sa->ratio, "target as a fraction of the input triangles")
                 ->check(CLI::Range(0.0, 1.0));
  tf->excludes(ra);
  ra->excludes(tf);
  sc->add_option("--method", sa->method, "qem (default) | vertex-removal")
      ->check(CLI::IsMember({"qem", "vertex-removal"}));
  sc->add_option("--max-error", sa->max_error,
                 "no step with a larger error: E = fraction of the bounding-box diagonal, "
                 "E% = percent of it, Eabs = model units");
  sc->add_flag("--keep-boundary", sa->keep_boundary, "boundary vertices stay exactly");
  sc->add_flag("--repair", sa->repair, "repair non-manifold input instead of refusing it");
  ctx.on_run(sc, [sa, &ctx] {
    if (sa->target_faces == 0 && sa->ratio == 0 && sa->max_error.empty())
      fail("mesh simplify: give --target-faces, --ratio or --max-error");
    mesh::IndexedMesh in = mesh::read_mesh(sa->input);
    geometry::SimplifyOptions opt;
    opt.target_faces = sa->target_faces;
    opt.ratio = sa->ratio;
    opt.method = sa->method == "qem" ? geometry::SimplifyMethod::Qem
                                     : geometry::SimplifyMethod::VertexRemoval;
    opt.keep_boundary = sa->keep_boundary;
    opt.repair = sa->repair;
    double diagonal = bbox_diagonal(in);
    if (!sa->max_error.empty()) opt.max_error = parse_max_error(sa->max_error, diagonal);
    double t0 = now_ms();
    geometry::SimplifyResult r;
    try {
      r = geometry::simplify(in, opt);
    } catch (Error& e) {
      e.with_file(sa->input);
      throw;
    }
    double t1 = now_ms();
    mesh::write_mesh(sa->output, r.mesh);
    double rel = diagonal > 0 ? r.error / diagonal : 0;
    print(fmt::format("faces: {} -> {}\nerror: {:.6g} ({:.4g}% of the bounding-box diagonal)\n",
                      r.faces_in, r.faces_out, r.error, 100 * rel));
    if (ctx.global.stats) {
      json::Value s = json::Value::object();
      s.set("faces_in", size_t(r.faces_in));
      s.set("faces_out", size_t(r.faces_out));
      s.set("steps", size_t(r.steps));
      s.set("time_ms", t1 - t0);
      s.set("error", r.error);
      s.set("error_relative", rel);
      ctx.print_stats(s);
    }
  });

  struct CompareArgs {
    std::string a, b;
    uint32_t samples = 200000;
    uint64_t seed = 1;
    bool json = false;
  };
  auto ca = std::make_shared<CompareArgs>();
  CLI::App* cc = mesh_cmd->add_subcommand(
      "compare", "symmetric Hausdorff and RMS surface distance between two meshes");
  cc->add_option("A", ca->a, "reference mesh (its bounding-box diagonal scales the relative "
                             "values)")->required();
  cc->add_option("B", ca->b, "second mesh")->required();
  cc->add_option("--samples", ca->samples, "area-uniform samples per surface (default 200000)")
      ->check(CLI::Range(0u, 100000000u));
  cc->add_option("--seed", ca->seed, "sampling seed (default 1)");
  cc->add_flag("--json", ca->json, "print one JSON object");
  ctx.on_run(cc, [ca, &ctx] {
    mesh::IndexedMesh a = mesh::read_mesh(ca->a), b = mesh::read_mesh(ca->b);
    double t0 = now_ms();
    geometry::MeshDistance d;
    try {
      d = geometry::mesh_distance(a, b, {.samples = ca->samples, .seed = ca->seed});
    } catch (Error& e) {
      e.with_file(ca->a + " / " + ca->b);
      throw;
    }
    double t1 = now_ms();
    auto side = [](const geometry::OneSidedDistance& s) {
      json::Value o = json::Value::object();
      o.set("max", s.max);
      o.set("mean", s.mean);
      o.set("rms", s.rms);
      o.set("samples", size_t(s.samples));
      return o;
    };
    if (ca->json) {
      json::Value o = json::Value::object();
      o.set("hausdorff", d.hausdorff);
      o.set("hausdorff_relative", d.hausdorff_relative());
      o.set("rms", d.rms);
      o.set("rms_relative", d.rms_relative());
      o.set("diagonal", d.diagonal);
      o.set("a_to_b", side(d.a_to_b));
      o.set("b_to_a", side(d.b_to_a));
      print(o.dump() + "\n");
    } else {
      print(fmt::format(
          "hausdorff: {:.6g} ({:.4g}% of the bounding-box diagonal)\n"
          "rms: {:.6g} ({:.4g}%)\n"
          "A->B: max {:.6g}, mean {:.6g}, rms {:.6g} ({} samples)\n"
          "B->A: max {:.6g}, mean {:.6g}, rms {:.6g} ({} samples)\n",
          d.hausdorff, 100 * d.hausdorff_relative(), d.rms, 100 * d.rms_relative(),
          d.a_to_b.max, d.a_to_b.mean, d.a_to_b.rms, d.a_to_b.samples, d.b_to_a.max,
          d.b_to_a.mean, d.b_to_a.rms, d.b_to_a.samples));
    }
    if (ctx.global.stats) {
      json::Value s = json::Value::object();
      s.set("time_ms", t1 - t0);
      s.set("samples", size_t(d.a_to_b.samples + d.b_to_a.samples));
      ctx.print_stats(s);
    }
  });
}

}  // namespace cgpipe::cli
