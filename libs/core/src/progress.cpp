#include "cgpipe/core/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace cgpipe {

namespace {
int64_t now_ns(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() -
                                                              start)
      .count();
}
constexpr int64_t kFirstDrawNs = 500'000'000;
constexpr int64_t kRedrawNs = 100'000'000;
}  // namespace

bool Progress::stderr_is_terminal() { return ::isatty(2) == 1; }

Progress::Progress(std::string label, int64_t total, bool enabled)
    : label_(std::move(label)),
      total_(total > 0 ? total : 1),
      enabled_(enabled),
      color_(std::getenv("NO_COLOR") == nullptr),
      start_(std::chrono::steady_clock::now()) {
  next_draw_ns_ = kFirstDrawNs;
}

Progress::~Progress() { finish(); }

void Progress::add(int64_t n) {
  int64_t done = done_.fetch_add(n, std::memory_order_relaxed) + n;
  if (!enabled_) return;
  int64_t t = now_ns(start_);
  int64_t next = next_draw_ns_.load(std::memory_order_relaxed);
  if (t < next) return;
  if (!next_draw_ns_.compare_exchange_strong(next, t + kRedrawNs)) return;
  std::lock_guard lock(mutex_);
  draw(done);
}

void Progress::draw(int64_t done) {
  if (done > total_) done = total_;
  constexpr int kWidth = 30;
  int fill = int(kWidth * done / total_);
  double secs = double(now_ns(start_)) * 1e-9;
  std::string bar(size_t(fill), '#');
  bar.append(size_t(kWidth - fill), '.');
  if (color_)
    std::fprintf(stderr, "\r\033[2K%s \033[36m[%s]\033[0m %3d%% %.1fs", label_.c_str(), bar.c_str(),
                 int(100 * done / total_), secs);
  else
    std::fprintf(stderr, "\r%s [%s] %3d%% %.1fs", label_.c_str(), bar.c_str(),
                 int(100 * done / total_), secs);
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::finish() {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  if (drawn_) {
    draw(total_);
    std::fputc('\n', stderr);
  }
  enabled_ = false;
}

}  // namespace cgpipe
