// Contract checks (after pbrt-v4's util/check.h): a failed CGPIPE_CHECK is a bug in
// cgpipe, not bad input, so it aborts with the condition and location. Bad input throws
// cgpipe::Error instead (error.hpp). CGPIPE_DCHECK compiles away in release builds.
#pragma once

namespace cgpipe::detail {
[[noreturn]] void check_failed(const char* cond, const char* file, int line, const char* msg);
}

#define CGPIPE_CHECK(cond)                                                      \
  do {                                                                          \
    if (!(cond)) [[unlikely]]                                                   \
      ::cgpipe::detail::check_failed(#cond, __FILE__, __LINE__, nullptr);       \
  } while (0)

#define CGPIPE_CHECK_MSG(cond, msg)                                             \
  do {                                                                          \
    if (!(cond)) [[unlikely]]                                                   \
      ::cgpipe::detail::check_failed(#cond, __FILE__, __LINE__, msg);           \
  } while (0)

#ifdef NDEBUG
#define CGPIPE_DCHECK(cond) \
  do {                      \
  } while (false && (cond))
#else
#define CGPIPE_DCHECK(cond) CGPIPE_CHECK(cond)
#endif
