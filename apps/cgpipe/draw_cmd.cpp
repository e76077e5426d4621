// `cgpipe draw DRAWING.json -o OUT.png`: 2D raster algorithms (SPEC.md section 4). Thin over
// cgpipe::raster2d (drawing.hpp): parse, render, quantize, write atomically.
#include <memory>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/image/io.hpp"
#include "cgpipe/image/quantize.hpp"
#include "cgpipe/raster2d/drawing.hpp"
#include "cli.hpp"

namespace cgpipe::cli {

void add_draw_command(CLI::App& app, Context& ctx) {
  struct Args {
    std::string input, output;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("draw", "2D raster algorithms: lines, circles, fills (SPEC section 4)");
  cmd->add_option("DRAWING", args->input, "drawing file (JSON)")->required();
  cmd->add_option("-o,--output", args->output, "output PNG")->required();
  ctx.on_run(cmd, [args, &ctx] {
    double t0 = now_ms();
    ImageF img;
    try {
      raster2d::Drawing d = raster2d::read_drawing(args->input);
      img = raster2d::render_drawing(d);
    } catch (Error& e) {
      e.with_file(args->input);
      throw;
    }
    double t1 = now_ms();
    write_png(args->output, to_8bit(img));
    if (ctx.global.stats) {
      json::Value s = json::Value::object();
      s.set("render_ms", t1 - t0);
      s.set("total_ms", now_ms() - t0);
      s.set("width", img.width());
      s.set("height", img.height());
      ctx.print_stats(s);
    }
  });
}

}  // namespace cgpipe::cli
