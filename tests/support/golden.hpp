// Golden-image checks for the GoogleTest suites (ARCHITECTURE.md, "Tests and benchmarks"):
// compare an image with CGPIPE_GOLDEN_DIR/<name>.png under the metric and tolerance stored
// beside it in <name>.json; on failure write the actual and difference images and print
// their paths; CGPIPE_BLESS=1 rewrites the reference instead. See tests/golden/README.md.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "cgpipe/core/json.hpp"
#include "cgpipe/image/io.hpp"
#include "cgpipe/image/metrics.hpp"

namespace cgpipe {

// How an image may differ from its reference: "max_abs" and "mean_abs" (8-bit units) pass
// when the value is <= tolerance, "psnr" (dB) when it is >= tolerance.
struct GoldenRule {
  std::string metric = "max_abs";
  double tolerance = 0;  // the default rule: identical
};

namespace golden_detail {

inline std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

inline GoldenRule read_rule(const std::string& json_path) {
  GoldenRule rule;
  if (!std::filesystem::exists(json_path)) return rule;
  json::Value v = json::parse_file(json_path);
  try {
    json::ObjectReader r(v, "golden rule");
    rule.metric = r.choice("metric", "max_abs", {"max_abs", "mean_abs", "psnr"});
    rule.tolerance = r.number("tolerance", 0);
    r.finish();
  } catch (Error& e) {
    throw e.with_file(json_path);
  }
  return rule;
}

inline bool passes(const ImageDiff& d, const GoldenRule& rule) {
  if (rule.metric == "mean_abs") return d.mean_abs <= rule.tolerance;
  if (rule.metric == "psnr") return d.psnr >= rule.tolerance;
  return d.max_abs <= rule.tolerance;
}

inline void write_with_dirs(const std::string& path, const Image8& img) {
  std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  write_png(path, img);
}

}  // namespace golden_detail

// The whole check; returns "" when `actual` matches, else the failure message. `bless`
// writes the reference (and a default-rule json when none exists) and passes.
inline std::string check_golden(const Image8& actual, const std::string& name, const std::string& golden_dir,
                                const std::string& out_dir, bool bless) {
  const std::string ref_path = golden_dir + "/" + name + ".png";
  const std::string json_path = golden_dir + "/" + name + ".json";
  try {
    if (bless) {
      golden_detail::write_with_dirs(ref_path, actual);
      if (!std::filesystem::exists(json_path))
        write_file_atomic(json_path, std::string("{\"metric\": \"max_abs\", \"tolerance\": 0}\n"));
      std::printf("[ golden ] blessed %s (look at it before committing)\n", ref_path.c_str());
      return {};
    }
    const std::string actual_path = out_dir + "/golden/" + name + ".actual.png";
    const std::string diff_path = out_dir + "/golden/" + name + ".diff.png";
    GoldenRule rule = golden_detail::read_rule(json_path);
    if (!std::filesystem::exists(ref_path)) {
      golden_detail::write_with_dirs(actual_path, actual);
      return "golden " + name + ": no reference " + ref_path + "; actual written to " + actual_path +
             " (run with CGPIPE_BLESS=1 to make it the reference)";
    }
    Image8 ref = read_image8(ref_path);
    if (ref.width() != actual.width() || ref.height() != actual.height() || ref.channels() != actual.channels()) {
      golden_detail::write_with_dirs(actual_path, actual);
      return fmt::format("golden {}: actual is {}x{}x{}, reference {} is {}x{}x{}; actual written to {}", name,
                         actual.width(), actual.height(), actual.channels(), ref_path, ref.width(), ref.height(),
                         ref.channels(), actual_path);
    }
    ImageDiff d = compare_images(ref, actual);
    if (golden_detail::passes(d, rule)) return {};
    golden_detail::write_with_dirs(actual_path, actual);
    golden_detail::write_with_dirs(diff_path, difference_image(ref, actual));
    return fmt::format(
        "golden {}: {} tolerance {} not met (max_abs {}, mean_abs {:.4f}, psnr {:.2f} dB, {} differing pixels)\n"
        "  reference: {}\n  actual:    {}\n  diff:      {}\n  (CGPIPE_BLESS=1 accepts the actual image)",
        name, rule.metric, rule.tolerance, d.max_abs, d.mean_abs, d.psnr, d.differing_pixels, ref_path, actual_path,
        diff_path);
  } catch (const Error& e) {
    return "golden " + name + ": " + e.formatted();
  }
}

// Compares with CGPIPE_GOLDEN_DIR/<name>.png (name may contain '/'); failures go to
// $CGPIPE_TEST_OUT/golden/ (or /tmp/golden/); CGPIPE_BLESS=1 rewrites the reference.
inline void expect_golden(const Image8& actual, const std::string& name) {
#ifndef CGPIPE_GOLDEN_DIR
  static_assert(false, "CGPIPE_GOLDEN_DIR is set by cgpipe_add_module for test binaries");
#else
  std::string msg = check_golden(actual, name, CGPIPE_GOLDEN_DIR, golden_detail::env_or("CGPIPE_TEST_OUT", "/tmp"),
                                 golden_detail::env_or("CGPIPE_BLESS", "0") == std::string("1"));
  if (!msg.empty()) ADD_FAILURE() << msg;
#endif
}

}  // namespace cgpipe
