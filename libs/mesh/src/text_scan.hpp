// Line-oriented tokenizer for the text mesh formats (OBJ, OFF, ASCII PLY/STL): numbers via
// std::from_chars, the current line number for error messages.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "cgpipe/core/error.hpp"

namespace cgpipe::mesh::detail {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

class TextScanner {
 public:
  explicit TextScanner(std::string_view text) : s_(text) {}

  int line() const { return line_; }
  bool at_end() const { return pos_ >= s_.size(); }
  size_t position() const { return pos_; }
  size_t remaining() const { return s_.size() - pos_; }

  // The next line without its terminator ('\n', "\r\n"); line() is its number afterwards.
  bool next_line(std::string_view& out) {
    if (pos_ >= s_.size()) return false;
    size_t e = s_.find('\n', pos_);
    if (e == std::string_view::npos) e = s_.size();
    out = s_.substr(pos_, e - pos_);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    pos_ = e + 1;
    ++line_;
    return true;
  }

  [[noreturn]] void error(std::string_view what) const {
    throw Error(std::string(what), {}, line_);
  }

 private:
  std::string_view s_;
  size_t pos_ = 0;
  int line_ = 0;
};

// Splits a line into whitespace-separated tokens, one at a time.
class Tokens {
 public:
  explicit Tokens(std::string_view line) : s_(line) {}
  bool next(std::string_view& tok) {
    while (p_ < s_.size() && is_space(s_[p_])) ++p_;
    if (p_ >= s_.size()) return false;
    size_t b = p_;
    while (p_ < s_.size() && !is_space(s_[p_])) ++p_;
    tok = s_.substr(b, p_ - b);
    return true;
  }
  bool empty_rest() {
    while (p_ < s_.size() && is_space(s_[p_])) ++p_;
    return p_ >= s_.size();
  }
  std::string_view rest() const { return s_.substr(p_); }

 private:
  std::string_view s_;
  size_t p_ = 0;
};

// Whitespace-separated tokens across lines, with the line of the last token.
class TokenStream {
 public:
  explicit TokenStream(std::string_view text, int first_line = 0)
      : sc_(text), line_base_(first_line) {}
  bool next(std::string_view& out) {
    while (!t_.next(out)) {
      if (!sc_.next_line(l_)) return false;
      t_ = Tokens(l_);
    }
    return true;
  }
  int line() const { return line_base_ + sc_.line(); }
  void skip_rest_of_line() { t_ = Tokens(""); }
  size_t remaining() const { return sc_.remaining(); }
  [[noreturn]] void error(std::string_view what) const { throw Error(std::string(what), {}, line()); }

 private:
  TextScanner sc_;
  int line_base_;
  std::string_view l_;
  Tokens t_{""};
};

// Parses a whole token as a number; false when it is not one (or has trailing characters).
inline bool parse_number(std::string_view tok, double& out) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b != e && *b == '+') ++b;
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}
inline bool parse_number(std::string_view tok, float& out) {
  double d;
  if (!parse_number(tok, d)) return false;
  out = float(d);
  return true;
}
inline bool parse_integer(std::string_view tok, int64_t& out) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b != e && *b == '+') ++b;
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

}  // namespace cgpipe::mesh::detail
