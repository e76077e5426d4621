#include "cli.hpp"
namespace cgpipe::cli {
void add_draw_command(CLI::App& app, Context& ctx) { (void)app; (void)ctx; }
}
