#include "cli.hpp"
namespace cgpipe::cli {
void add_diff_command(CLI::App& app, Context& ctx) { (void)app; (void)ctx; }
}
