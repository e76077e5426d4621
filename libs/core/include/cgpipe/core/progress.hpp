// A progress bar on stderr for long work (SPEC.md section 2): drawn only when stderr is a
// terminal, not --quiet, and the work has run for half a second; NO_COLOR is honoured.
// add() is thread-safe and cheap (one relaxed atomic add; drawing is rate-limited).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace cgpipe {

class Progress {
 public:
  // enabled = false draws nothing (tests, --quiet, pipes).
  Progress(std::string label, int64_t total, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void add(int64_t n = 1);
  void finish();

  // True when stderr is a terminal (the default for `enabled` unless --quiet).
  static bool stderr_is_terminal();

 private:
  void draw(int64_t done);

  std::string label_;
  int64_t total_;
  bool enabled_;
  bool color_;
  bool drawn_ = false;
  std::atomic<int64_t> done_{0};
  std::atomic<int64_t> next_draw_ns_{0};
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
};

}  // namespace cgpipe
