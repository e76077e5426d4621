// cgpipe: one program, one file per command (SPEC.md section 2).
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <new>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/progress.hpp"
#include "cli.hpp"

namespace cgpipe::cli {

bool Context::progress_enabled() const { return !global.quiet && Progress::stderr_is_terminal(); }

void Context::print_stats(const json::Value& stats) const {
  std::string s = stats.dump();
  std::fwrite(s.data(), 1, s.size(), stdout);
  std::fputc('\n', stdout);
}

double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace cgpipe::cli

namespace {
int print_error(const std::string& msg) {
  std::fflush(stdout);
  std::fprintf(stderr, "cgpipe: error: %s\n", msg.c_str());
  return 1;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace cgpipe;
  CLI::App app{"cgpipe — a complete computer-graphics system for the CPU"};
  app.name("cgpipe");
  app.require_subcommand(1);
  app.fallthrough();
  cli::Context ctx;
  app.add_option("--threads", ctx.global.threads, "worker threads (default: all cores)")
      ->check(CLI::Range(0, 1024));
  app.add_flag("--stats", ctx.global.stats, "print timings and counts as one JSON object");
  app.add_flag("--quiet", ctx.global.quiet, "no progress bar");

  cli::add_draw_command(app, ctx);
  cli::add_clip_command(app, ctx);
  cli::add_diff_command(app, ctx);
  cli::add_mesh_command(app, ctx);
  cli::add_mesh_structure_commands(app, ctx);
  cli::add_mesh_geometry_commands(app, ctx);
  cli::add_mesh_subdivide_command(app, ctx);
  cli::add_render_command(app, ctx);
  cli::add_curve_command(app, ctx);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "cgpipe: error: %s\n", e.what());
    return 2;
  }

  try {
    ThreadLimit limit(ctx.global.threads);
    for (auto& c : ctx.commands)
      if (c.app->parsed()) {
        c.run();
        return 0;
      }
    return print_error("no command given (see cgpipe --help)");
  } catch (const Error& e) {
    return print_error(e.formatted());
  } catch (const std::bad_alloc&) {
    return print_error("out of memory");
  } catch (const std::exception& e) {
    return print_error(e.what());
  }
}
