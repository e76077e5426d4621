// `cgpipe diff A B`: compares two images (SPEC.md section 2) — max and mean absolute
// difference in 8-bit units, PSNR, the count of differing pixels — and exits 1 when the
// max abs difference exceeds --tolerance (default 0: the images must be identical).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>

#include "cgpipe/core/error.hpp"
#include "cgpipe/image/io.hpp"
#include "cgpipe/image/metrics.hpp"
#include "cli.hpp"

namespace cgpipe::cli {
namespace {

struct DiffArgs {
  std::string a, b;
  double tolerance = 0;
  bool json = false;
  std::string diff_image;
  double amplify = 8;
};

// Channel count holding both: color if either has color, alpha if either has alpha.
int common_channels(int ca, int cb) {
  bool color = ca >= 3 || cb >= 3;
  bool alpha = ca == 2 || ca == 4 || cb == 2 || cb == 4;
  return (color ? 3 : 1) + (alpha ? 1 : 0);
}

void run_diff(const DiffArgs& args, const Context& ctx) {
  double t0 = now_ms();
  Image8 a = read_image8(args.a);
  Image8 b = read_image8(args.b);
  double t1 = now_ms();
  if (a.width() != b.width() || a.height() != b.height())
    throw Error(fmt::format("image size {}x{} differs from {}x{} of {}", b.width(), b.height(), a.width(),
                            a.height(), args.a),
                args.b);
  if (a.channels() != b.channels()) {
    int c = common_channels(a.channels(), b.channels());
    a = convert_channels(a, c);
    b = convert_channels(b, c);
  }
  ImageDiff d = compare_images(a, b);
  double t2 = now_ms();
  const bool pass = d.max_abs <= args.tolerance;

  if (args.json) {
    json::Value o = json::Value::object();
    o.set("width", a.width());
    o.set("height", a.height());
    o.set("max_abs_diff", d.max_abs);
    o.set("mean_abs_diff", d.mean_abs);
    o.set("psnr_db", std::isinf(d.psnr) ? json::Value() : json::Value(d.psnr));  // null = identical
    o.set("differing_pixels", d.differing_pixels);
    o.set("pixels", d.pixels);
    o.set("tolerance", args.tolerance);
    o.set("pass", pass);
    std::string s = o.dump();
    std::fwrite(s.data(), 1, s.size(), stdout);
    std::fputc('\n', stdout);
  } else {
    std::string psnr = std::isinf(d.psnr) ? "inf" : fmt::format("{:.2f}", d.psnr);
    fmt::print("max_abs_diff {}\nmean_abs_diff {:.6f}\npsnr_db {}\ndiffering_pixels {} of {}\n", d.max_abs,
               d.mean_abs, psnr, d.differing_pixels, d.pixels);
  }
  if (!args.diff_image.empty()) write_image(args.diff_image, difference_image(a, b, args.amplify));
  if (ctx.global.stats) {
    json::Value s = json::Value::object();
    s.set("load_ms", t1 - t0);
    s.set("compare_ms", t2 - t1);
    s.set("total_ms", now_ms() - t0);
    ctx.print_stats(s);
  }
  std::fflush(stdout);
  if (!pass)
    throw Error(fmt::format("differs from {}: max abs diff {} exceeds tolerance {} ({} differing pixels)", args.a,
                            d.max_abs, args.tolerance, d.differing_pixels),
                args.b);
}

}  // namespace

void add_diff_command(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<DiffArgs>();
  CLI::App* cmd = app.add_subcommand(
      "diff", "compare two images: max/mean absolute difference, PSNR, differing pixels; exit 1 past --tolerance");
  cmd->add_option("A", args->a, "first (reference) image")->required();
  cmd->add_option("B", args->b, "second image")->required();
  cmd->add_option("--tolerance", args->tolerance,
                  "largest max abs difference (8-bit units) still accepted; default 0 = identical")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", args->json, "print the result as one JSON object");
  cmd->add_option("-o,--diff-image", args->diff_image, "write the amplified difference image (.png/.ppm)");
  cmd->add_option("--amplify", args->amplify, "difference image gain (default 8)")->check(CLI::PositiveNumber);
  ctx.on_run(cmd, [args, &ctx] { run_diff(*args, ctx); });
}

}  // namespace cgpipe::cli
