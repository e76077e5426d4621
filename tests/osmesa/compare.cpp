// Image agreement statistics; see compare.hpp.
#include "compare.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "cgpipe/core/error.hpp"
#include "cgpipe/image/io.hpp"

namespace cgpipe::osmesa {

namespace {
int quantise(float c) { return int(std::lround(double(std::clamp(c, 0.0f, 1.0f)) * 255.0)); }
}  // namespace

Agreement compare_images(const ImageF& cg, const std::vector<float>& gl) {
  const int w = cg.width(), h = cg.height();
  if (cg.channels() != 3 || gl.size() != size_t(w) * size_t(h) * 4) fail("compare_images: size mismatch");
  Agreement a;
  a.pixels = int64_t(w) * h;
  double sum = 0;
  int64_t gt1 = 0, gt8 = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float* c = cg.pixel(x, y);
      const float* g = &gl[4 * (size_t(y) * size_t(w) + size_t(x))];
      int d = 0;
      for (int k = 0; k < 3; ++k) {
        int dk = std::abs(quantise(c[k]) - quantise(g[k]));
        sum += dk;
        d = std::max(d, dk);
        a.max_float_diff = std::max(a.max_float_diff, double(std::fabs(std::clamp(c[k], 0.0f, 1.0f) -
                                                                      std::clamp(g[k], 0.0f, 1.0f))));
      }
      a.max_diff = std::max(a.max_diff, d);
      a.differing += d > 0;
      gt1 += d > 1;
      gt8 += d > 8;
    }
  a.mean_diff = sum / double(3 * a.pixels);
  a.frac_gt1 = double(gt1) / double(a.pixels);
  a.frac_gt8 = double(gt8) / double(a.pixels);
  return a;
}

bool report(const std::string& name, const Agreement& a, const Limits& lim) {
  bool ok = a.max_diff <= lim.max_diff && a.frac_gt1 <= lim.frac_gt1 && a.frac_gt8 <= lim.frac_gt8 &&
            (lim.differing < 0 || a.differing <= lim.differing);
  fmt::print("{:<30} max {:3d} (float {:.2e})  mean {:.4f}  >1: {:7.4f}%  >8: {:7.4f}%  differing {:6d}/{}  (limits max {}, >1 {}%, "
             ">8 {}%{})  {}\n",
             name, a.max_diff, a.max_float_diff, a.mean_diff, 100 * a.frac_gt1, 100 * a.frac_gt8, a.differing, a.pixels, lim.max_diff,
             100 * lim.frac_gt1, 100 * lim.frac_gt8,
             lim.differing >= 0 ? fmt::format(", differing {}", lim.differing) : std::string(), ok ? "ok" : "FAIL");
  return ok;
}

void dump_images(const std::string& name, const ImageF& cg, const std::vector<float>& gl) {
  const char* dir = std::getenv("CGPIPE_TEST_OUT");
  if (!dir || !*dir) return;
  std::filesystem::create_directories(dir);
  const int w = cg.width(), h = cg.height();
  Image8 a(w, h, 3), b(w, h, 3), d(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 3; ++k) {
        int qc = quantise(cg.at(x, y, k)), qg = quantise(gl[4 * (size_t(y) * size_t(w) + size_t(x)) + size_t(k)]);
        a.at(x, y, k) = uint8_t(qc);
        b.at(x, y, k) = uint8_t(qg);
        d.at(x, y, k) = uint8_t(std::min(255, 16 * std::abs(qc - qg)));
      }
  const std::string base = std::string(dir) + "/osmesa_" + name;
  write_png(base + "_cgpipe.png", a);
  write_png(base + "_gl.png", b);
  write_png(base + "_diff.png", d);
}

}  // namespace cgpipe::osmesa
