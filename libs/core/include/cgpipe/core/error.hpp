// cgpipe::Error — the one exception type for expected failures (bad file, bad scene,
// bad arguments). It carries the file and line it is about; the CLI catches it once and
// prints SPEC.md section 2's line `cgpipe: error: FILE[:LINE]: what is wrong`.
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace cgpipe {

class Error : public std::runtime_error {
 public:
  explicit Error(std::string message, std::string file = {}, int line = 0)
      : std::runtime_error(std::move(message)), file_(std::move(file)), line_(line) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  // The bare message, without file and line.
  std::string message() const { return what(); }

  // Fills in the file (and line) when the thrower did not know them.
  Error& with_file(const std::string& file) {
    if (file_.empty()) file_ = file;
    return *this;
  }
  Error& with_line(int line) {
    if (line_ == 0) line_ = line;
    return *this;
  }

  // "FILE:LINE: message", "FILE: message" or "message".
  std::string formatted() const;

 private:
  std::string file_;
  int line_ = 0;
};

// Throws cgpipe::Error with a fmt-style message.
template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> f, Args&&... args) {
  throw Error(fmt::format(f, std::forward<Args>(args)...));
}

template <typename... Args>
[[noreturn]] void fail_at(const std::string& file, int line, fmt::format_string<Args...> f,
                          Args&&... args) {
  throw Error(fmt::format(f, std::forward<Args>(args)...), file, line);
}

}  // namespace cgpipe
