#include "cgpipe/core/error.hpp"

#include <cstdio>
#include <cstdlib>

#include "cgpipe/core/check.hpp"

namespace cgpipe {

std::string Error::formatted() const {
  if (file_.empty()) return what();
  if (line_ > 0) return fmt::format("{}:{}: {}", file_, line_, what());
  return fmt::format("{}: {}", file_, what());
}

namespace detail {
void check_failed(const char* cond, const char* file, int line, const char* msg) {
  std::fprintf(stderr, "cgpipe: internal check failed: %s (%s:%d)%s%s\n", cond, file, line,
               msg ? ": " : "", msg ? msg : "");
  std::abort();
}
}  // namespace detail

}  // namespace cgpipe
