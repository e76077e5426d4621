// Fuzz target: arbitrary bytes as a clip file (SPEC.md section 5), parsed and run. Bad
// input must end in cgpipe::Error, never a crash, hang or unbounded allocation; sizes
// are capped so that each input runs fast (the polygon assembly is not linear-time).
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <variant>

#include "cgpipe/clip/clip_file.hpp"
#include "cgpipe/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 64 * 1024) return 0;
  try {
    std::string_view text(reinterpret_cast<const char*>(data), size);
    cgpipe::json::ParseOptions opt;
    opt.max_depth = 32;
    cgpipe::clip::ClipJob job = cgpipe::clip::parse_clip_job(cgpipe::json::parse(text, opt));
    if (auto* pj = std::get_if<cgpipe::clip::PolygonClipJob>(&job)) {
      size_t points = 0;
      for (const auto* m : {&pj->subject, &pj->clip})
        for (const auto& p : *m)
          for (const auto& r : p.rings) points += r.size();
      if (points > 2000) return 0;
    }
    cgpipe::clip::run_clip_job(job).dump();
  } catch (const cgpipe::Error&) {
  }
  return 0;
}
