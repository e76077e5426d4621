#include "cgpipe/core/json.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <unordered_set>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"

namespace cgpipe::json {

const char* type_name(Type t) {
  switch (t) {
    case Type::Null: return "null";
    case Type::Bool: return "a boolean";
    case Type::Number: return "a number";
    case Type::String: return "a string";
    case Type::Array: return "an array";
    case Type::Object: return "an object";
  }
  return "?";
}

Value Value::object(Object members) {
  Value v;
  v.type_ = Type::Object;
  v.object_ = std::move(members);
  return v;
}

namespace {
[[noreturn]] void type_error(const Value& v, Type want) {
  throw Error(fmt::format("expected {}, found {}", type_name(want), type_name(v.type())), {},
              v.line());
}
}  // namespace

bool Value::as_bool() const {
  if (type_ != Type::Bool) type_error(*this, Type::Bool);
  return bool_;
}
double Value::as_number() const {
  if (type_ != Type::Number) type_error(*this, Type::Number);
  return number_;
}
int64_t Value::as_int(int64_t lo, int64_t hi) const {
  double d = as_number();
  // double(INT64_MAX) rounds up to 2^63, which does not convert: compare below 2^63 too.
  if (!(d >= double(lo) && d <= double(hi) && d < 0x1p63) || d != std::floor(d))
    throw Error(fmt::format("expected an integer in [{}, {}], found {}", lo, hi, d), {}, line_);
  return int64_t(d);
}
const std::string& Value::as_string() const {
  if (type_ != Type::String) type_error(*this, Type::String);
  return string_;
}
const Value::Array& Value::as_array() const {
  if (type_ != Type::Array) type_error(*this, Type::Array);
  return array_;
}
const Value::Object& Value::as_object() const {
  if (type_ != Type::Object) type_error(*this, Type::Object);
  return object_;
}
Value::Array& Value::array() {
  if (type_ != Type::Array) type_error(*this, Type::Array);
  return array_;
}
Value::Object& Value::members() {
  if (type_ != Type::Object) type_error(*this, Type::Object);
  return object_;
}

const Value* Value::find(std::string_view key) const {
  if (type_ != Type::Object) return nullptr;
  for (const auto& [k, v] : object_)
    if (k == key) return &v;
  return nullptr;
}

Value& Value::set(std::string key, Value v) {
  if (type_ == Type::Null) type_ = Type::Object;
  for (auto& [k, old] : members())
    if (k == key) return old = std::move(v);
  object_.emplace_back(std::move(key), std::move(v));
  return object_.back().second;
}

void Value::push_back(Value v) {
  if (type_ == Type::Null) type_ = Type::Array;
  array().push_back(std::move(v));
}

namespace {
void dump_string(std::string& out, std::string_view s) {
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (c < 0x20)
          out += fmt::format("\\u{:04x}", c);
        else
          out += char(c);
    }
  }
  out += '"';
}
void newline(std::string& out, int indent, int depth) {
  if (indent < 0) return;
  out += '\n';
  out.append(size_t(indent) * size_t(depth), ' ');
}
}  // namespace

void Value::dump_to(std::string& out, int indent, int depth) const {
  switch (type_) {
    case Type::Null: out += "null"; break;
    case Type::Bool: out += bool_ ? "true" : "false"; break;
    case Type::Number:
      if (std::isfinite(number_))
        out += fmt::format("{}", number_);
      else
        out += "null";
      break;
    case Type::String: dump_string(out, string_); break;
    case Type::Array: {
      out += '[';
      // Arrays of scalars stay on one line even when pretty-printing.
      bool flat = true;
      for (const auto& v : array_) flat = flat && !v.is_array() && !v.is_object();
      for (size_t i = 0; i < array_.size(); ++i) {
        if (i) out += indent >= 0 && flat ? ", " : ",";
        if (!flat) newline(out, indent, depth + 1);
        array_[i].dump_to(out, indent, depth + 1);
      }
      if (!flat && !array_.empty()) newline(out, indent, depth);
      out += ']';
      break;
    }
    case Type::Object: {
      out += '{';
      for (size_t i = 0; i < object_.size(); ++i) {
        if (i) out += ',';
        newline(out, indent, depth + 1);
        dump_string(out, object_[i].first);
        out += indent >= 0 ? ": " : ":";
        object_[i].second.dump_to(out, indent, depth + 1);
      }
      if (!object_.empty()) newline(out, indent, depth);
      out += '}';
      break;
    }
  }
}

std::string Value::dump(int indent) const {
  std::string out;
  dump_to(out, indent, 0);
  return out;
}

// ---------------------------------------------------------------------------------------
// Recursive-descent parser; recursion bounded by ParseOptions::max_depth.
namespace {
class Parser {
 public:
  Parser(std::string_view s, const ParseOptions& opt) : s_(s), opt_(opt) {}

  Value document() {
    skip_ws();
    Value v = value(0);
    skip_ws();
    if (pos_ != s_.size()) error("unexpected text after the JSON value");
    return v;
  }

 private:
  [[noreturn]] void error(const std::string& msg) { throw Error(msg, {}, line_); }

  void skip_ws() {
    while (pos_ < s_.size()) {
      char c = s_[pos_];
      if (c == '\n')
        ++line_;
      else if (c != ' ' && c != '\t' && c != '\r')
        break;
      ++pos_;
    }
  }

  Value value(int depth) {
    if (depth > opt_.max_depth) error("JSON nested too deeply");
    if (pos_ >= s_.size()) error("unexpected end of file");
    int line = line_;
    Value v;
    char c = s_[pos_];
    if (c == '{') {
      v = object(depth);
    } else if (c == '[') {
      v = array(depth);
    } else if (c == '"') {
      v = Value(string());
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      v = Value(number());
    } else if (literal("true")) {
      v = Value(true);
    } else if (literal("false")) {
      v = Value(false);
    } else if (literal("null")) {
      v = Value();
    } else {
      error(fmt::format("unexpected character '{}'", printable(c)));
    }
    v.set_line(line);
    return v;
  }

  static std::string printable(char c) {
    if (c >= 0x20 && c < 0x7f) return std::string(1, c);
    return fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
  }

  bool literal(std::string_view lit) {
    if (s_.substr(pos_, lit.size()) != lit) return false;
    pos_ += lit.size();
    return true;
  }

  Value object(int depth) {
    ++pos_;  // '{'
    Value v = Value::object();
    auto& members = v.members();
    std::unordered_set<std::string> keys;
    skip_ws();
    if (pos_ < s_.size() && s_[pos_] == '}') {
      ++pos_;
      return v;
    }
    for (;;) {
      skip_ws();
      if (pos_ >= s_.size() || s_[pos_] != '"') error("expected a key string");
      int key_line = line_;
      std::string key = string();
      // Linear search while the object is small, a hash set beyond, so that a file of a
      // million keys does not take a trillion comparisons.
      bool duplicate = false;
      if (members.size() < kLinearKeySearch) {
        for (const auto& m : members) duplicate = duplicate || m.first == key;
      } else {
        if (keys.empty())
          for (const auto& m : members) keys.insert(m.first);
        duplicate = !keys.insert(key).second;
      }
      if (duplicate) throw Error(fmt::format("duplicate key '{}'", key), {}, key_line);
      skip_ws();
      if (pos_ >= s_.size() || s_[pos_] != ':') error("expected ':' after a key");
      ++pos_;
      skip_ws();
      members.emplace_back(std::move(key), value(depth + 1));
      skip_ws();
      if (pos_ >= s_.size()) error("unexpected end of file in an object");
      if (s_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (s_[pos_] == '}') {
        ++pos_;
        return v;
      }
      error("expected ',' or '}' in an object");
    }
  }

  Value array(int depth) {
    ++pos_;  // '['
    Value v{Value::Array{}};
    auto& items = v.array();
    skip_ws();
    if (pos_ < s_.size() && s_[pos_] == ']') {
      ++pos_;
      return v;
    }
    for (;;) {
      skip_ws();
      items.push_back(value(depth + 1));
      skip_ws();
      if (pos_ >= s_.size()) error("unexpected end of file in an array");
      if (s_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (s_[pos_] == ']') {
        ++pos_;
        return v;
      }
      error("expected ',' or ']' in an array");
    }
  }

  // floor(log10(|x|)) of a validated JSON number text, saturated to +-2^40 (0 for zero).
  static int64_t decimal_order(std::string_view t) {
    size_t i = t[0] == '-' ? 1 : 0;
    int64_t int_digits = 0, first_nonzero = -1, k = 0;
    for (; i < t.size() && t[i] >= '0' && t[i] <= '9'; ++i, ++k, ++int_digits)
      if (first_nonzero < 0 && t[i] != '0') first_nonzero = k;
    if (i < t.size() && t[i] == '.')
      for (++i; i < t.size() && t[i] >= '0' && t[i] <= '9'; ++i, ++k)
        if (first_nonzero < 0 && t[i] != '0') first_nonzero = k;
    if (first_nonzero < 0) return 0;
    int64_t exp = 0;
    if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
      ++i;
      bool neg = i < t.size() && t[i] == '-';
      if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
      constexpr int64_t kCap = int64_t(1) << 40;
      for (; i < t.size(); ++i)
        if (exp < kCap) exp = exp * 10 + (t[i] - '0');
      if (neg) exp = -exp;
    }
    return int_digits - 1 - first_nonzero + exp;
  }

  double number() {
    size_t start = pos_;
    // Validate the JSON number grammar, then convert with from_chars.
    if (s_[pos_] == '-') ++pos_;
    auto digits = [&] {
      size_t d = pos_;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
      return pos_ - d;
    };
    if (pos_ < s_.size() && s_[pos_] == '0')
      ++pos_;
    else if (digits() == 0)
      error("malformed number");
    if (pos_ < s_.size() && s_[pos_] == '.') {
      ++pos_;
      if (digits() == 0) error("malformed number");
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
      if (digits() == 0) error("malformed number");
    }
    double d = 0;
    auto [p, ec] = std::from_chars(s_.data() + start, s_.data() + pos_, d);
    if (ec == std::errc::result_out_of_range) {
      // Underflow to zero is harmless; overflow is not a usable number. Which one it is
      // follows from the decimal order of magnitude (the exponent alone does not tell:
      // 1000...0e-100 with 500 digits overflows).
      std::string_view text = s_.substr(start, pos_ - start);
      if (decimal_order(text) >= 0) error(fmt::format("number {} is out of range", text));
      d = text[0] == '-' ? -0.0 : 0.0;
    } else if (ec != std::errc() || p != s_.data() + pos_) {
      error("malformed number");
    }
    return d;
  }

  static void put_utf8(std::string& out, uint32_t cp) {
    if (cp < 0x80) {
      out += char(cp);
    } else if (cp < 0x800) {
      out += char(0xC0 | (cp >> 6));
      out += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += char(0xE0 | (cp >> 12));
      out += char(0x80 | ((cp >> 6) & 0x3F));
      out += char(0x80 | (cp & 0x3F));
    } else {
      out += char(0xF0 | (cp >> 18));
      out += char(0x80 | ((cp >> 12) & 0x3F));
      out += char(0x80 | ((cp >> 6) & 0x3F));
      out += char(0x80 | (cp & 0x3F));
    }
  }

  uint32_t hex4() {
    if (pos_ + 4 > s_.size()) error("truncated \\u escape");
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
      char c = s_[pos_++];
      v <<= 4;
      if (c >= '0' && c <= '9')
        v |= uint32_t(c - '0');
      else if (c >= 'a' && c <= 'f')
        v |= uint32_t(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F')
        v |= uint32_t(c - 'A' + 10);
      else
        error("malformed \\u escape");
    }
    return v;
  }

  std::string string() {
    ++pos_;  // '"'
    std::string out;
    for (;;) {
      if (pos_ >= s_.size()) error("unterminated string");
      char c = s_[pos_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) error("control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= s_.size()) error("unterminated string");
      char e = s_[pos_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          uint32_t cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00) {
            if (pos_ + 2 > s_.size() || s_[pos_] != '\\' || s_[pos_ + 1] != 'u')
              error("unpaired surrogate in \\u escape");
            pos_ += 2;
            uint32_t lo = hex4();
            if (lo < 0xDC00 || lo >= 0xE000) error("unpaired surrogate in \\u escape");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          } else if (cp >= 0xDC00 && cp < 0xE000) {
            error("unpaired surrogate in \\u escape");
          }
          put_utf8(out, cp);
          break;
        }
        default: error(fmt::format("unknown escape '\\{}'", printable(e)));
      }
    }
  }

  static constexpr size_t kLinearKeySearch = 16;

  std::string_view s_;
  const ParseOptions& opt_;
  size_t pos_ = 0;
  int line_ = 1;
};
}  // namespace

Value parse(std::string_view text, const ParseOptions& opt) { return Parser(text, opt).document(); }

Value parse_file(const std::string& path, const ParseOptions& opt) {
  std::string text = read_file(path);
  try {
    return parse(text, opt);
  } catch (Error& e) {
    e.with_file(path);
    throw;
  }
}

// ---------------------------------------------------------------------------------------
ObjectReader::ObjectReader(const Value& v, std::string what) : v_(&v), what_(std::move(what)) {
  if (!v.is_object())
    throw Error(fmt::format("{} must be an object, found {}", what_, type_name(v.type())), {},
                v.line());
  taken_.assign(v.as_object().size(), false);
}

const Value* ObjectReader::optional(std::string_view key) {
  const auto& m = v_->as_object();
  for (size_t i = 0; i < m.size(); ++i)
    if (m[i].first == key) {
      taken_[i] = true;
      return &m[i].second;
    }
  return nullptr;
}

const Value& ObjectReader::required(std::string_view key) {
  if (const Value* v = optional(key)) return *v;
  throw Error(fmt::format("{} is missing the key '{}'", what_, key), {}, v_->line());
}

double ObjectReader::number(std::string_view key, double def) {
  const Value* v = optional(key);
  if (!v) return def;
  double d = v->as_number();
  return d;
}

int64_t ObjectReader::integer(std::string_view key, int64_t def, int64_t lo, int64_t hi) {
  const Value* v = optional(key);
  if (!v) return def;
  try {
    return v->as_int(lo, hi);
  } catch (Error& e) {
    throw Error(fmt::format("'{}': {}", key, e.message()), {}, e.line());
  }
}

bool ObjectReader::boolean(std::string_view key, bool def) {
  const Value* v = optional(key);
  return v ? v->as_bool() : def;
}

std::string ObjectReader::string(std::string_view key, std::string def) {
  const Value* v = optional(key);
  return v ? v->as_string() : def;
}

std::string ObjectReader::choice(std::string_view key, std::string def,
                                 std::initializer_list<std::string_view> choices) {
  const Value* v = optional(key);
  if (!v) return def;
  const std::string& s = v->as_string();
  for (auto c : choices)
    if (s == c) return s;
  std::string list;
  for (auto c : choices) list += fmt::format("{}'{}'", list.empty() ? "" : ", ", c);
  throw Error(fmt::format("'{}' must be one of {}, found '{}'", key, list, s), {}, v->line());
}

void ObjectReader::finish() const {
  const auto& m = v_->as_object();
  for (size_t i = 0; i < m.size(); ++i)
    if (!taken_[i])
      throw Error(fmt::format("unknown key '{}' in {}", m[i].first, what_), {},
                  m[i].second.line());
}

std::vector<double> numbers(const Value& v, size_t n_min, size_t n_max, std::string_view what) {
  const auto& a = v.as_array();
  if (a.size() < n_min || a.size() > n_max) {
    std::string want = n_min == n_max ? fmt::format("{}", n_min)
                                      : fmt::format("{} to {}", n_min, n_max);
    throw Error(fmt::format("{} must have {} numbers, found {}", what, want, a.size()), {},
                v.line());
  }
  std::vector<double> out;
  out.reserve(a.size());
  for (const auto& x : a) out.push_back(x.as_number());
  return out;
}

void read_finite(const Value& v, double* out, size_t n, std::string_view what) {
  auto xs = numbers(v, n, n, what);
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(xs[i])) throw Error(fmt::format("{} must be finite", what), {}, v.line());
    out[i] = xs[i];
  }
}

}  // namespace cgpipe::json
