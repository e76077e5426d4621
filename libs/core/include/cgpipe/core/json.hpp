// A small JSON DOM that remembers the line of every value, so that scene, drawing and
// clip files get errors naming the line (SPEC.md section 2), plus a strict object reader
// that turns unknown keys into errors (SPEC.md section 3). Parsing is RFC 8259 with
// bounded nesting; values carry no file name: errors thrown here have a line and the
// caller adds the file (Error::with_file).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cgpipe::json {

enum class Type { Null, Bool, Number, String, Array, Object };
const char* type_name(Type t);

class Value {
 public:
  using Array = std::vector<Value>;
  using Member = std::pair<std::string, Value>;
  using Object = std::vector<Member>;

  Value() = default;
  Value(std::nullptr_t) {}
  Value(bool b) : type_(Type::Bool), bool_(b) {}
  Value(double d) : type_(Type::Number), number_(d) {}
  Value(int i) : Value(double(i)) {}
  Value(int64_t i) : Value(double(i)) {}
  Value(size_t i) : Value(double(i)) {}
  Value(std::string s) : type_(Type::String), string_(std::move(s)) {}
  Value(const char* s) : Value(std::string(s)) {}
  Value(Array a) : type_(Type::Array), array_(std::move(a)) {}
  static Value object(Object members = {});

  Type type() const { return type_; }
  int line() const { return line_; }
  void set_line(int line) { line_ = line; }

  bool is_null() const { return type_ == Type::Null; }
  bool is_bool() const { return type_ == Type::Bool; }
  bool is_number() const { return type_ == Type::Number; }
  bool is_string() const { return type_ == Type::String; }
  bool is_array() const { return type_ == Type::Array; }
  bool is_object() const { return type_ == Type::Object; }

  // Typed access; the wrong type throws cgpipe::Error at this value's line.
  bool as_bool() const;
  double as_number() const;
  // A number that is an integer in [lo, hi].
  int64_t as_int(int64_t lo, int64_t hi) const;
  const std::string& as_string() const;
  const Array& as_array() const;
  const Object& as_object() const;
  Array& array();    // requires is_array()
  Object& members(); // requires is_object()

  // Object member lookup (nullptr when absent or not an object).
  const Value* find(std::string_view key) const;
  // Appends a member to an object value.
  Value& set(std::string key, Value v);
  void push_back(Value v);

  // Serialization: indent < 0 is compact, otherwise pretty-printed with that many spaces.
  // Non-finite numbers are written as null.
  std::string dump(int indent = -1) const;

 private:
  void dump_to(std::string& out, int indent, int depth) const;

  Type type_ = Type::Null;
  int line_ = 0;
  bool bool_ = false;
  double number_ = 0;
  std::string string_;
  Array array_;
  Object object_;
};

struct ParseOptions {
  int max_depth = 256;
};

// Parses a whole document; errors carry the line (no file).
Value parse(std::string_view text, const ParseOptions& opt = {});
// Reads and parses a file; errors carry the file and line.
Value parse_file(const std::string& path, const ParseOptions& opt = {});

// Strict reading of one object: each key the code understands is taken with one of the
// accessors; finish() throws on the first key that no accessor took, naming it.
class ObjectReader {
 public:
  // `what` names the object in messages ("drawing", "shape", ...).
  ObjectReader(const Value& v, std::string what);
  ~ObjectReader() = default;

  const Value* optional(std::string_view key);
  const Value& required(std::string_view key);
  bool has(std::string_view key) const { return v_->find(key) != nullptr; }

  double number(std::string_view key, double def);
  int64_t integer(std::string_view key, int64_t def, int64_t lo, int64_t hi);
  bool boolean(std::string_view key, bool def);
  std::string string(std::string_view key, std::string def);
  // A string that must be one of `choices`.
  std::string choice(std::string_view key, std::string def,
                     std::initializer_list<std::string_view> choices);

  void finish() const;
  int line() const { return v_->line(); }
  const Value& value() const { return *v_; }

 private:
  const Value* v_;
  std::string what_;
  std::vector<bool> taken_;
};

// A fixed-size array of numbers, e.g. [x, y] or [r, g, b]; throws on the wrong size/type.
std::vector<double> numbers(const Value& v, size_t n_min, size_t n_max, std::string_view what);
// The same, requiring finite values.
void read_finite(const Value& v, double* out, size_t n, std::string_view what);

}  // namespace cgpipe::json
