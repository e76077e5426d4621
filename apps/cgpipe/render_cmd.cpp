// `cgpipe render [SCENE] -o OUT.png ...` (SPEC.md section 2): loads a scene (JSON, a mesh
// file, or the built-in showcase), renders it with the raster pipeline (cgpipe::raster,
// pipeline.hpp), writes the image and the AOVs of section 7, compares with --ref, times
// --repeat frames for --stats. Thin: every stage is library code.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/progress.hpp"
#include "cgpipe/image/io.hpp"
#include "cgpipe/image/metrics.hpp"
#include "cgpipe/image/quantize.hpp"
#include "cgpipe/raster/bsp.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raytrace/pathtrace.hpp"
#include "cgpipe/raytrace/whitted.hpp"
#include "cgpipe/scene/scene_loader.hpp"
#include "cli.hpp"

namespace cgpipe::cli {
namespace {

struct AovRequest {
  std::string name, path;
  unsigned flag;
};

const char* kAovNames = "depth, normal, albedo, overdraw, order, shadowmap";

unsigned aov_flag(const std::string& name) {
  if (name == "depth") return raster::kAovDepth;
  if (name == "normal") return raster::kAovNormal;
  if (name == "albedo") return raster::kAovAlbedo;
  if (name == "overdraw") return raster::kAovOverdraw;
  if (name == "order") return raster::kAovOrder;
  if (name == "shadowmap") return raster::kAovShadowMap;
  return 0;
}

bool ends_with(const std::string& s, const char* suffix) {
  std::string x = suffix;
  if (s.size() < x.size()) return false;
  std::string tail = s.substr(s.size() - x.size());
  std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return tail == x;
}

// A PNG debug view of a float AOV: depth near = white .. far = black over the finite range;
// normals as n/2 + 1/2; albedo as is; overdraw and order as gray over [0, max]; shadowmap
// (window depth, 1 = empty) near = white .. far = dark over the range drawn, empty black.
Image8 aov_view(const std::string& name, const ImageF& img) {
  ImageF v(img.width(), img.height(), 3, 0.0f);
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  const bool shadowmap = name == "shadowmap";
  for (float x : img.values())
    if (std::isfinite(x) && x >= 0 && !(shadowmap && x >= 1.0f)) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const float* s = img.pixel(x, y);
      float* d = v.pixel(x, y);
      if (img.channels() == 3) {
        for (int c = 0; c < 3; ++c) d[c] = name == "normal" ? (s[c] == 0 && s[(c + 1) % 3] == 0 && s[(c + 2) % 3] == 0 ? 0 : s[c] * 0.5f + 0.5f) : s[c];
        continue;
      }
      float g = 0;
      if (std::isfinite(s[0]) && s[0] >= 0 && hi >= lo) {
        if (shadowmap && s[0] >= 1.0f) g = 0.0f;
        else if (name == "depth" || shadowmap) g = hi > lo ? 1.0f - 0.9f * (s[0] - lo) / (hi - lo) : 1.0f;
        else g = hi > 0 ? s[0] / hi : 0.0f;
      }
      d[0] = d[1] = d[2] = g;
    }
  return to_8bit(v);
}

bool check_pixel(int x, int y, const scene::Scene& sc) { return x >= 0 && y >= 0 && x < sc.image.width && y < sc.image.height; }

}  // namespace

void add_render_command(CLI::App& app, Context& ctx) {
  struct Args {
    std::string input, output, renderer, trace_pixel, ref;
    int width = 0, height = 0, repeat = 1, passes = 1;
    double max_diff = 0;
    std::vector<std::string> sets, aovs;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("render", "render a 3D scene (SPEC sections 1-3, 7)");
  cmd->add_option("SCENE", args->input, "scene (.json) or mesh file; none: the built-in showcase");
  cmd->add_option("-o,--output", args->output, "output PNG");
  cmd->add_option("--width", args->width, "image width (overrides the scene)")->check(CLI::Range(1, 65536));
  cmd->add_option("--height", args->height, "image height (overrides the scene)")->check(CLI::Range(1, 65536));
  cmd->add_option("--renderer", args->renderer, "raster | raytrace | pathtrace")
      ->check(CLI::IsMember({"raster", "raytrace", "pathtrace"}));
  cmd->add_option("--set", args->sets, "override a scene key: KEY=VALUE (repeatable)");
  cmd->add_option("--aov", args->aovs, std::string("also write NAME=OUT.pfm (or .png for a debug view); NAME: ") + kAovNames)
      ->check([](const std::string& v) -> std::string {
        auto eq = v.find('=');
        if (eq == std::string::npos || eq + 1 == v.size()) return "expected NAME=FILE";
        if (!aov_flag(v.substr(0, eq)))
          return std::string("unknown AOV '") + v.substr(0, eq) + "' (known: " + kAovNames + ")";
        return {};
      });
  cmd->add_option("--ref", args->ref, "reference PNG to compare the result with");
  cmd->add_option("--max-diff", args->max_diff, "largest allowed max abs difference to --ref (8-bit units)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--trace-pixel", args->trace_pixel, "X,Y: write that pixel's ray tree as JSON (ray tracers)");
  cmd->add_option("--repeat", args->repeat, "render the frame N times (timing)")->check(CLI::Range(1, 100000));
  cmd->add_option("--passes", args->passes, "path tracer: spp in N passes, -o rewritten after each (progressive)")
      ->check(CLI::Range(1, 65536));

  ctx.on_run(cmd, [args, &ctx] {
    const double t_start = now_ms();
    if (args->output.empty() && args->aovs.empty()) {
      std::fflush(stdout);
      std::fprintf(stderr, "cgpipe: error: render: nothing to write: give -o OUT.png or --aov NAME=FILE\n");
      std::exit(2);
    }
    scene::Scene sc;
    try {
      if (args->input.empty()) sc = scene::showcase_scene(args->sets);
      else if (scene::is_scene_file(args->input)) sc = scene::load_scene(args->input, args->sets);
      else sc = scene::scene_from_mesh(args->input, args->sets);
    } catch (Error& e) {
      if (!args->input.empty()) e.with_file(args->input);
      throw;
    }
    if (args->width) sc.image.width = args->width;
    if (args->height) sc.image.height = args->height;
    check_image_size(sc.image.width, sc.image.height, 3);
    const std::string where = args->input.empty() ? "showcase" : args->input;
    if (!args->renderer.empty())
      sc.render.renderer = args->renderer == "raster" ? scene::Renderer::Raster
                           : args->renderer == "raytrace" ? scene::Renderer::Raytrace
                                                          : scene::Renderer::Pathtrace;
    const bool pathtrace = sc.render.renderer == scene::Renderer::Pathtrace;
    const bool raytrace = sc.render.renderer == scene::Renderer::Raytrace;
    if (!args->trace_pixel.empty() && !raytrace)
      throw Error("--trace-pixel needs a ray tracer (--renderer raytrace)", where);
    if (sc.render.renderer == scene::Renderer::Raster)  // CSG meshes for the rasterizer: a later issue
      for (const scene::Object& o : sc.objects)
        if (o.kind == scene::ObjectKind::Csg)
          throw Error("csg objects are ray traced only (render.renderer = raytrace or pathtrace)", where, o.line);
    if (args->passes > 1 && !pathtrace) throw Error("--passes needs the path tracer (--renderer pathtrace)", where);
    if (pathtrace && args->passes > sc.render.spp)
      throw Error(fmt::format("--passes {} is more than render.spp = {}", args->passes, sc.render.spp), where);

    std::vector<AovRequest> aovs;
    unsigned flags = 0;
    for (const auto& a : args->aovs) {
      auto eq = a.find('=');
      AovRequest r{a.substr(0, eq), a.substr(eq + 1), aov_flag(a.substr(0, eq))};
      flags |= r.flag;
      aovs.push_back(r);
    }

    const double t_prep0 = now_ms();
    raster::RasterScene rs(sc);
    raster::RasterOptions opt = raster::RasterOptions::from_settings(sc.render);
    opt.aovs = flags;
    double bsp_ms = 0;
    if (opt.visibility == scene::Visibility::Bsp) {  // built once per scene, before the frames
      double t = now_ms();
      (void)rs.bsp();
      bsp_ms = now_ms() - t;
    }
    std::unique_ptr<raytrace::TraceScene> ts;  // the ray tracer's BVH, built once
    raytrace::WhittedOptions wopt = raytrace::WhittedOptions::from_settings(sc.render);
    wopt.tile_size = opt.tile_size;
    wopt.aovs = (flags & (raster::kAovDepth | raster::kAovNormal | raster::kAovAlbedo)) != 0;  // else not written
    raytrace::PathtraceOptions popt = raytrace::PathtraceOptions::from_settings(sc.render);
    popt.tile_size = opt.tile_size;
    if (raytrace || pathtrace) {
      if (flags & (raster::kAovOverdraw | raster::kAovOrder | raster::kAovShadowMap))
        throw Error("the overdraw, order and shadowmap AOVs are raster only", where);
      ts = std::make_unique<raytrace::TraceScene>(sc);
    }
    const double prepare_ms = now_ms() - t_prep0;
    if (!args->trace_pixel.empty()) {
      int px = -1, py = -1;
      if (std::sscanf(args->trace_pixel.c_str(), "%d,%d", &px, &py) != 2 || !check_pixel(px, py, sc))
        throw Error(fmt::format("--trace-pixel {}: expected X,Y inside the {}x{} image", args->trace_pixel,
                                sc.image.width, sc.image.height), where);
      std::printf("%s\n", raytrace::trace_pixel(*ts, sc, wopt, px, py).dump(2).c_str());
    }

    const int64_t tiles = int64_t((sc.image.width + opt.tile_size - 1) / opt.tile_size) *
                          int64_t((sc.image.height + opt.tile_size - 1) / opt.tile_size);
    int64_t passes = 1;
    if (opt.aa.method == scene::AaMethod::Ssaa && opt.aa.samples > 1 && !pathtrace) {
      glm::ivec2 g = raster::ssaa_grid(opt.aa.samples);
      passes = int64_t(g.x) * g.y;
    }
    if (pathtrace) passes = args->passes;
    Progress progress("render", tiles * passes * args->repeat, ctx.progress_enabled());
    opt.progress = &progress;
    wopt.progress = &progress;
    popt.progress = &progress;
    raytrace::RayStats rays;
    std::vector<double> frame_ms;
    raster::RasterImage img;
    // The path tracer's -o OUT.pfm is its linear HDR radiance; PNGs clamp with the scene's
    // output encoding (as pbrt writes 8-bit images: no tone curve).
    const bool pfm_out = pathtrace && ends_with(args->output, ".pfm");
    auto write_pass = [&](const ImageF& color, int) {  // progressive output: each pass's running mean
      if (args->output.empty()) return;
      if (pfm_out) write_pfm(args->output, color);
      else write_png(args->output, to_8bit(color, QuantizeOptions{.encoding = sc.output.encoding}));
    };
    for (int i = 0; i < args->repeat; ++i) {
      double t = now_ms();
      if (raytrace || pathtrace) {
        raytrace::RenderResult r =
            !pathtrace       ? raytrace::render_whitted(*ts, sc, wopt)
            : passes > 1 ? raytrace::render_pathtrace_progressive(*ts, sc, popt, int(passes), write_pass)
                         : raytrace::render_pathtrace(*ts, sc, popt);
        img.color = std::move(r.color), img.depth = std::move(r.depth), img.normal = std::move(r.normal);
        img.albedo = std::move(r.albedo), rays = r.stats;
      } else {
        img = raster::render_raster(rs, opt, sc.image.width, sc.image.height);
      }
      frame_ms.push_back(now_ms() - t);
    }
    progress.finish();

    Image8 out8;
    if ((!args->output.empty() && !pfm_out) || !args->ref.empty()) {
      QuantizeOptions q;
      q.encoding = sc.output.encoding;
      out8 = to_8bit(img.color, q);
    }
    if (pfm_out) write_pfm(args->output, img.color);
    else if (!args->output.empty()) write_png(args->output, out8);
    for (const auto& a : aovs) {
      const ImageF& f = a.flag == raster::kAovDepth      ? img.depth
                        : a.flag == raster::kAovNormal   ? img.normal
                        : a.flag == raster::kAovAlbedo   ? img.albedo
                        : a.flag == raster::kAovOverdraw ? img.overdraw
                        : a.flag == raster::kAovOrder    ? img.order
                                                         : img.shadowmap;
      if (f.empty()) throw Error("the shadowmap AOV needs a light that casts shadows (point, spot or directional)", where);
      if (ends_with(a.path, ".png")) write_png(a.path, aov_view(a.name, f));
      else write_pfm(a.path, f);
    }

    if (ctx.global.stats) {
      std::vector<double> sorted = frame_ms;
      std::sort(sorted.begin(), sorted.end());
      double median = sorted.size() % 2 ? sorted[sorted.size() / 2]
                                        : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
      json::Value fm = json::Value::object();
      fm.set("median", median);
      fm.set("min", sorted.front());
      fm.set("max", sorted.back());
      json::Value s = json::Value::object();
      s.set("frame_ms", fm);
      s.set("prepare_ms", prepare_ms);
      if (opt.visibility == scene::Visibility::Bsp) {
        s.set("bsp_ms", bsp_ms);
        s.set("bsp_nodes", rs.bsp().num_nodes());
        s.set("bsp_splits", rs.bsp().num_splits());
      }
      s.set("repeat", args->repeat);
      s.set("width", sc.image.width);
      s.set("height", sc.image.height);
      s.set("threads", thread_count());
      s.set("triangles", int64_t(rs.num_triangles()));
      s.set("primitives", int64_t(img.stats.primitives));
      s.set("clipped", int64_t(img.stats.clipped));
      s.set("culled", int64_t(img.stats.culled));
      s.set("setup", int64_t(img.stats.setup));
      s.set("bin_entries", int64_t(img.stats.bin_entries));
      s.set("fragments", int64_t(img.stats.fragments));
      if (raytrace || pathtrace) {
        json::Value r = json::Value::object();
        r.set("primary", int64_t(rays.primary)), r.set("shadow", int64_t(rays.shadow));
        r.set("reflected", int64_t(rays.reflected)), r.set("refracted", int64_t(rays.refracted));
        s.set("rays", r);
        s.set("max_ray_depth", rays.max_depth_reached);
        s.set("bvh_nodes", int64_t(ts->bvh().nodes.size()));
      }
      s.set("total_ms", now_ms() - t_start);
      ctx.print_stats(s);
    }

    if (!args->ref.empty()) {
      Image8 ref = convert_channels(read_image8(args->ref), 3);
      if (ref.width() != out8.width() || ref.height() != out8.height())
        throw Error(fmt::format("reference is {}x{}, the render {}x{}", ref.width(), ref.height(), out8.width(),
                                out8.height()),
                    args->ref);
      ImageDiff d = compare_images(ref, out8);
      std::fprintf(stderr, "render: vs %s: max_abs %g, mean_abs %.4f, psnr %.2f dB, %lld differing pixels\n",
                   args->ref.c_str(), d.max_abs, d.mean_abs, d.psnr, (long long)d.differing_pixels);
      if (d.max_abs > args->max_diff)
        throw Error(fmt::format("render differs from the reference: max_abs {} > --max-diff {}", d.max_abs,
                                args->max_diff),
                    args->ref);
    }
  });
}

}  // namespace cgpipe::cli
