// Fuzz target: arbitrary bytes as a curve file (curve_file.hpp), parsed and run. Bad input must
// end in cgpipe::Error, never a crash, hang or unbounded allocation; sizes are capped so that
// each input runs fast.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cgpipe/core/error.hpp"
#include "cgpipe/geometry/curve_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 64 * 1024) return 0;
  try {
    std::string_view text(reinterpret_cast<const char*>(data), size);
    cgpipe::json::ParseOptions opt;
    opt.max_depth = 32;
    cgpipe::geometry::CurveJob job = cgpipe::geometry::parse_curve_job(cgpipe::json::parse(text, opt));
    // Keep each run short: bounded samples, refinement and flattening output.
    if (job.samples > 20000 || job.iterations > 12 || job.points.size() > 2000) return 0;
    if (job.tolerance > 0) {
      double extent = 0;
      for (const auto& p : job.points) extent = std::max({extent, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
      if (job.tolerance < 1e-6 * extent) return 0;
    }
    cgpipe::geometry::CurveResult r = cgpipe::geometry::run_curve_job(job);
    cgpipe::geometry::curve_result_json(job, r).dump();
  } catch (const cgpipe::Error&) {
  }
  return 0;
}
