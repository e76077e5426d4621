// `cgpipe clip INPUT.json [-o OUT.json]`: 2D line and polygon clipping (SPEC.md section 5).
// The result goes to stdout, or atomically to OUT.json.
#include <cstdio>
#include <memory>
#include <string>

#include "cgpipe/clip/clip_file.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "cli.hpp"

namespace cgpipe::cli {

void add_clip_command(CLI::App& app, Context& ctx) {
  struct Options {
    std::string input, output;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("clip", "2D line and polygon clipping (SPEC.md section 5)");
  cmd->add_option("INPUT", opt->input, "clip file (JSON)")->required();
  cmd->add_option("-o,--output", opt->output, "output JSON file (default: stdout)");
  ctx.on_run(cmd, [opt, &ctx] {
    double t0 = now_ms();
    clip::ClipJob job = clip::read_clip_file(opt->input);
    double t1 = now_ms();
    json::Value result;
    try {
      result = clip::run_clip_job(job);
    } catch (Error& e) {
      e.with_file(opt->input);
      throw;
    }
    double t2 = now_ms();
    std::string text = result.dump();
    text.push_back('\n');
    if (opt->output.empty()) {
      std::fwrite(text.data(), 1, text.size(), stdout);
    } else {
      write_file_atomic(opt->output, text);
    }
    if (ctx.global.stats) {
      json::Value s = json::Value::object();
      s.set("read_ms", t1 - t0);
      s.set("clip_ms", t2 - t1);
      s.set("total_ms", now_ms() - t0);
      ctx.print_stats(s);
    }
  });
}

}  // namespace cgpipe::cli
