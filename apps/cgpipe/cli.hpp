// The shared frame of every `cgpipe` command: global options and the command registry.
// Each command lives in its own file and registers itself with add_<name>_command(); the
// work is a thin call into the library. Errors: throw cgpipe::Error (exit 1); CLI11 usage
// errors exit 2 (SPEC.md section 2).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "cgpipe/core/json.hpp"

namespace cgpipe::cli {

struct GlobalOptions {
  int threads = 0;     // 0 = all cores
  bool stats = false;  // print a JSON object of timings and counts on stdout
  bool quiet = false;  // no progress bar
};

struct Context {
  GlobalOptions global;
  struct Command {
    CLI::App* app;
    std::function<void()> run;
  };
  std::vector<Command> commands;

  // Registers a (sub)command's work; it runs after parsing when that command was given.
  void on_run(CLI::App* app, std::function<void()> run) { commands.push_back({app, std::move(run)}); }
  bool progress_enabled() const;
  // Prints a --stats object (one line of JSON) on stdout.
  void print_stats(const json::Value& stats) const;
};

// Milliseconds since an arbitrary epoch, for --stats timings.
double now_ms();

void add_draw_command(CLI::App& app, Context& ctx);
void add_clip_command(CLI::App& app, Context& ctx);
void add_diff_command(CLI::App& app, Context& ctx);
void add_mesh_command(CLI::App& app, Context& ctx);
// Adds `structure` and `strips` to the `mesh` command (call after add_mesh_command).
void add_mesh_structure_commands(CLI::App& app, Context& ctx);
// Adds `simplify` and `compare` to the `mesh` command (call after add_mesh_command).
void add_mesh_geometry_commands(CLI::App& app, Context& ctx);
// Adds `subdivide` to the `mesh` command (call after add_mesh_command).
void add_mesh_subdivide_command(CLI::App& app, Context& ctx);
void add_render_command(CLI::App& app, Context& ctx);
void add_curve_command(CLI::App& app, Context& ctx);

}  // namespace cgpipe::cli
