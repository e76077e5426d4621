// The JSON parser: documents round-trip through dump/parse (fixed and seeded random ones),
// values and errors carry the right line, every malformed case throws cgpipe::Error, and
// ObjectReader rejects unknown keys naming them.
#include "cgpipe/core/json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "test_util.hpp"

namespace cgpipe {
namespace {

using json::Type;
using json::Value;

// Structural equality (numbers bit for bit, including the sign of zero).
bool same(const Value& a, const Value& b) {
  if (a.type() != b.type()) return false;
  switch (a.type()) {
    case Type::Null: return true;
    case Type::Bool: return a.as_bool() == b.as_bool();
    case Type::Number:
      return a.as_number() == b.as_number() &&
             std::signbit(a.as_number()) == std::signbit(b.as_number());
    case Type::String: return a.as_string() == b.as_string();
    case Type::Array: {
      const auto &x = a.as_array(), &y = b.as_array();
      if (x.size() != y.size()) return false;
      for (size_t i = 0; i < x.size(); ++i)
        if (!same(x[i], y[i])) return false;
      return true;
    }
    case Type::Object: {
      const auto &x = a.as_object(), &y = b.as_object();
      if (x.size() != y.size()) return false;
      for (size_t i = 0; i < x.size(); ++i)
        if (x[i].first != y[i].first || !same(x[i].second, y[i].second)) return false;
      return true;
    }
  }
  return false;
}

void expect_round_trip(const Value& v) {
  std::string compact = v.dump();
  Value a = json::parse(compact);
  ASSERT_TRUE(same(a, v)) << compact;
  ASSERT_EQ(a.dump(), compact);
  Value b = json::parse(v.dump(2));
  ASSERT_TRUE(same(b, v)) << v.dump(2);
}

TEST(Json, FixedDocumentsRoundTrip) {
  const char* docs[] = {
      "null", "true", "false", "0", "-0", "1", "-1", "0.1", "1e300", "-2.5e-300", "5e-324",
      "1.7976931348623157e308", "9007199254740993", "123456789012345678901234567890",
      R"("")", R"("a\"b\\c\/d\b\f\n\r\t")", R"("\u0000\u001f\u007f")", R"("\u00e9\u20ac")",
      R"("\ud83d\ude00")", "\"\xc3\xa9 raw utf-8\"", "[]", "{}", "[[],[[]],{}]",
      R"({"a": 1, "b": [true, false, null], "c": {"d": "e", "f": [1.5, -2, 3e10]}})",
      R"({"": 0, "key with spaces": [{"x": [{}]}]})"};
  for (const char* d : docs) {
    SCOPED_TRACE(d);
    Value v = json::parse(d);
    expect_round_trip(v);
  }
  EXPECT_EQ(json::parse(R"("\u00e9")").as_string(), "\xc3\xa9");
  EXPECT_EQ(json::parse(R"("\ud83d\ude00")").as_string(), "\xf0\x9f\x98\x80");
  EXPECT_EQ(json::parse(R"("\u0000")").as_string(), std::string(1, '\0'));
  EXPECT_EQ(json::parse("0.1").as_number(), 0.1);
  EXPECT_TRUE(std::signbit(json::parse("-0").as_number()));
}

Value random_value(Pcg32& rng, int depth) {
  int kind = int(rng.uniform_int(0, depth > 4 ? 3 : 5));
  switch (kind) {
    case 0: return Value();
    case 1: return Value(rng.uniform_int(0, 1) == 1);
    case 2: {
      // Doubles from every range: random bit patterns (finite ones), small integers.
      if (rng.uniform_int(0, 1)) return Value(double(rng.uniform_int(-1000000, 1000000)));
      for (;;) {
        uint64_t bits = rng.next_u64();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        if (std::isfinite(d)) return Value(d);
      }
    }
    case 3: {
      std::string s;
      int n = int(rng.uniform_int(0, 12));
      for (int i = 0; i < n; ++i) {
        switch (rng.uniform_int(0, 3)) {
          case 0: s += char(rng.uniform_int(0, 0x1f)); break;  // control characters
          case 1: s += "\"\\/"[rng.uniform_int(0, 2)]; break;
          case 2: s += "\xe2\x82\xac"; break;  // a multi-byte character
          default: s += char(rng.uniform_int(0x20, 0x7e)); break;
        }
      }
      return Value(s);
    }
    case 4: {
      Value::Array a;
      int n = int(rng.uniform_int(0, 5));
      for (int i = 0; i < n; ++i) a.push_back(random_value(rng, depth + 1));
      return Value(std::move(a));
    }
    default: {
      Value o = Value::object();
      int n = int(rng.uniform_int(0, 5));
      for (int i = 0; i < n; ++i) o.set("k" + std::to_string(rng.uniform_int(0, 20)), random_value(rng, depth + 1));
      return o;
    }
  }
}

TEST(Json, RandomDocumentsRoundTrip) {
  Pcg32 rng(61, 1);
  for (int i = 0; i < 3000; ++i) {
    Value v = random_value(rng, 0);
    SCOPED_TRACE(i);
    expect_round_trip(v);
  }
}

TEST(Json, ValuesKnowTheirLines) {
  std::string text =
      "{\n"
      "  \"a\": 1,\n"
      "  \"b\": [\n"
      "    true,\n"
      "\n"
      "    \"s\"  ,  null\n"
      "  ],\r\n"
      "  \"c\":\n"
      "    {\"d\": 2}\n"
      "}\n";
  Value v = json::parse(text);
  EXPECT_EQ(v.line(), 1);
  EXPECT_EQ(v.find("a")->line(), 2);
  const auto& b = v.find("b")->as_array();
  EXPECT_EQ(v.find("b")->line(), 3);
  EXPECT_EQ(b[0].line(), 4);
  EXPECT_EQ(b[1].line(), 6);
  EXPECT_EQ(b[2].line(), 6);
  EXPECT_EQ(v.find("c")->line(), 9);
  EXPECT_EQ(v.find("c")->find("d")->line(), 9);
  // Type errors name the value's line.
  try {
    v.find("a")->as_string();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(e.message().find("expected a string, found a number"), std::string::npos);
  }
}

struct Bad {
  std::string text;
  int line;
  const char* message;  // a substring of the error
};

TEST(Json, MalformedDocumentsThrowWithTheirLine) {
  std::string deep(300, '[');
  std::string deep_lines;
  for (int i = 0; i < 300; ++i) deep_lines += "[\n";
  std::string huge_mantissa = "1" + std::string(500, '0') + "e-100";  // 1e400
  const Bad cases[] = {
      // truncation
      {"", 1, "unexpected end of file"},
      {"  \n  ", 2, "unexpected end of file"},
      {"{", 1, "expected a key string"},
      {"{\"a\"", 1, "expected ':'"},
      {"{\"a\":", 1, "unexpected end of file"},
      {"{\"a\": 1", 1, "unexpected end of file in an object"},
      {"[1,\n2,\n", 3, "unexpected end of file"},
      {"[1,\n2", 2, "unexpected end of file in an array"},
      {"\"abc", 1, "unterminated string"},
      {"\"abc\\", 1, "unterminated string"},
      {"tru", 1, "unexpected character 't'"},
      {"nul", 1, "unexpected character 'n'"},
      // bad escapes
      {"\n\"\\x\"", 2, "unknown escape '\\x'"},
      {"\"\\u12G4\"", 1, "malformed \\u escape"},
      {"[\"\\u12\"]", 1, "malformed \\u escape"},
      {"\"\\u12", 1, "truncated \\u escape"},
      {"\"\\U0041\"", 1, "unknown escape"},
      {"\"a\tb\"", 1, "control character"},
      {"\"a\nb\"", 1, "control character"},
      // surrogates
      {"\n\n\"\\ud800\"", 3, "unpaired surrogate"},
      {"\"\\udc00\"", 1, "unpaired surrogate"},
      {"\"\\udbff\\u0041\"", 1, "unpaired surrogate"},
      {"\"\\ud800\\ud800\"", 1, "unpaired surrogate"},
      {"\"\\ud800\\", 1, "unpaired surrogate"},
      {"\"\\ud800\\u00", 1, "truncated \\u escape"},
      // nesting limit
      {deep, 1, "nested too deeply"},
      {deep_lines, 258, "nested too deeply"},
      // duplicate keys (small objects and large ones)
      {"{\"a\": 1,\n \"a\": 2}", 2, "duplicate key 'a'"},
      {"{\"k0\":0,\"k1\":1,\"k2\":2,\"k3\":3,\"k4\":4,\"k5\":5,\"k6\":6,\"k7\":7,\"k8\":8,"
       "\"k9\":9,\"k10\":0,\"k11\":1,\"k12\":2,\"k13\":3,\"k14\":4,\"k15\":5,\"k16\":6,\n"
       "\"k17\":7,\n\"k3\":3}",
       3, "duplicate key 'k3'"},
      {"{\"k0\":0,\"k1\":1,\"k2\":2,\"k3\":3,\"k4\":4,\"k5\":5,\"k6\":6,\"k7\":7,\"k8\":8,"
       "\"k9\":9,\"k10\":0,\"k11\":1,\"k12\":2,\"k13\":3,\"k14\":4,\"k15\":5,\"k16\":6,\n"
       "\"k17\":7,\n\"k17\":3}",
       3, "duplicate key 'k17'"},
      {"{\"\\u0061\": 1, \"a\": 2}", 1, "duplicate key 'a'"},
      // trailing garbage and structure
      {"{} x", 1, "unexpected text after"},
      {"1 2", 1, "unexpected text after"},
      {"[1]]\n", 1, "unexpected text after"},
      {"{}\n\n}", 3, "unexpected text after"},
      {std::string("1\0", 2), 1, "unexpected text after"},
      {"{\"a\" 1}", 1, "expected ':'"},
      {"{\"a\":1,}", 1, "expected a key string"},
      {"[1,]", 1, "unexpected character ']'"},
      {"[1 2]", 1, "expected ',' or ']'"},
      {"{\"a\":1 \"b\":2}", 1, "expected ',' or '}'"},
      {"{1:2}", 1, "expected a key string"},
      {"\x01", 1, "unexpected character '\\x01'"},
      // numbers, including huge exponents
      {"1e400", 1, "out of range"},
      {"-1e400", 1, "out of range"},
      {"\n1e999999999999999999999999", 2, "out of range"},
      {huge_mantissa, 1, "out of range"},
      {"01", 1, "unexpected text after"},
      {"-01", 1, "unexpected text after"},
      {"1.", 1, "malformed number"},
      {"1.e5", 1, "malformed number"},
      {".5", 1, "unexpected character '.'"},
      {"-", 1, "malformed number"},
      {"-a", 1, "malformed number"},
      {"1e", 1, "malformed number"},
      {"1e+", 1, "malformed number"},
      {"+1", 1, "unexpected character '+'"},
      {"NaN", 1, "unexpected character 'N'"},
      {"[Infinity]", 1, "unexpected character 'I'"},
  };
  for (const Bad& b : cases) {
    SCOPED_TRACE(b.text.substr(0, 60));
    try {
      json::parse(b.text);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.line(), b.line) << e.message();
      EXPECT_NE(e.message().find(b.message), std::string::npos) << e.message();
      EXPECT_TRUE(e.file().empty());
    }
  }
}

TEST(Json, NestingLimitIsExact) {
  json::ParseOptions opt{.max_depth = 10};
  // Depth counts from 0 at the top: 11 nested arrays reach depth 10.
  EXPECT_NO_THROW(json::parse(std::string(11, '[') + std::string(11, ']'), opt));
  EXPECT_THROW(json::parse(std::string(12, '[') + std::string(12, ']'), opt), Error);
  EXPECT_NO_THROW(json::parse(std::string(257, '[') + std::string(257, ']')));
  // A million brackets fail at the limit without exhausting the stack.
  EXPECT_THROW(json::parse(std::string(1000000, '[')), Error);
  EXPECT_THROW(json::parse(std::string(500000, '{') ), Error);
}

TEST(Json, TinyAndZeroNumbers) {
  EXPECT_EQ(json::parse("1e-400").as_number(), 0.0);
  EXPECT_TRUE(std::signbit(json::parse("-1e-400").as_number()));
  EXPECT_EQ(json::parse("0e999999999999").as_number(), 0.0);
  EXPECT_EQ(json::parse("0." + std::string(400, '0') + "1").as_number(), 0.0);
  EXPECT_EQ(json::parse("1e-99999999999999999999").as_number(), 0.0);
  EXPECT_EQ(json::parse("1e-310").as_number(), 1e-310);  // subnormal, representable
  EXPECT_EQ(json::parse("1" + std::string(300, '0') + "e-300").as_number(), 1.0);
  EXPECT_EQ(json::parse("1E+2").as_number(), 100.0);
}

TEST(Json, LargeObjectsParseQuickly) {
  // 200000 distinct keys: a quadratic duplicate check would take minutes.
  std::string text = "{";
  for (int i = 0; i < 200000; ++i) text += (i ? ",\"" : "\"") + std::to_string(i) + "\":0";
  text += "}";
  Value v = json::parse(text);
  EXPECT_EQ(v.as_object().size(), 200000u);
  EXPECT_THROW(json::parse(text.substr(0, text.size() - 1) + ",\"199999\":1}"), Error);
}

TEST(Json, ObjectReaderRejectsUnknownKeys) {
  Value v = json::parse(
      "{\n"
      "  \"width\": 320,\n"
      "  \"mode\": \"fast\",\n"
      "  \"colour\": [1, 0, 0]\n"
      "}");
  json::ObjectReader r(v, "drawing");
  EXPECT_EQ(r.integer("width", 0, 1, 10000), 320);
  EXPECT_EQ(r.choice("mode", "slow", {"slow", "fast"}), "fast");
  EXPECT_EQ(r.number("scale", 2.5), 2.5);  // absent: the default
  EXPECT_FALSE(r.has("color"));
  try {
    r.finish();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.message(), "unknown key 'colour' in drawing");
  }
  r.optional("colour");
  EXPECT_NO_THROW(r.finish());
}

TEST(Json, ObjectReaderErrors) {
  Value v = json::parse("{\"n\": 1.5,\n \"m\": \"x\",\n \"big\": 9223372036854775807,\n \"b\": 1}");
  {
    json::ObjectReader r(v, "shape");
    try {
      r.integer("n", 0, 0, 10);
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.line(), 1);
      EXPECT_NE(e.message().find("'n'"), std::string::npos);
    }
    try {
      r.choice("m", "a", {"a", "b"});
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.line(), 2);
      EXPECT_EQ(e.message(), "'m' must be one of 'a', 'b', found 'x'");
    }
    // 2^63 does not fit an int64 even though it compares equal to double(INT64_MAX).
    EXPECT_THROW(r.integer("big", 0, INT64_MIN, INT64_MAX), Error);
    EXPECT_THROW(r.boolean("b", false), Error);
    try {
      r.required("missing");
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.message(), "shape is missing the key 'missing'");
    }
  }
  EXPECT_THROW(json::ObjectReader(json::parse("\n[1]"), "scene"), Error);
  // numbers() and read_finite().
  Value a = json::parse("[1, 2,\n 3]");
  EXPECT_EQ(json::numbers(a, 2, 3, "point").size(), 3u);
  EXPECT_THROW(json::numbers(a, 2, 2, "point"), Error);
  EXPECT_THROW(json::numbers(json::parse("[1, \"x\"]"), 2, 2, "point"), Error);
  double out[3];
  json::read_finite(a, out, 3, "p");
  EXPECT_EQ(out[2], 3.0);
  Value big = Value(Value::Array{Value(1.0), Value(HUGE_VAL)});
  EXPECT_THROW(json::read_finite(big, out, 2, "p"), Error);
  EXPECT_EQ(big.dump(), "[1,null]");  // non-finite numbers are written as null
}

TEST(Json, ParseFileAddsTheFileName) {
  const char* outdir = std::getenv("CGPIPE_TEST_OUT");
  std::filesystem::path dir = std::filesystem::path(outdir ? outdir : "/tmp") / "core_json_test";
  std::filesystem::create_directories(dir);
  std::string path = (dir / "bad.json").string();
  write_file_atomic(path, std::string_view("{\n  \"a\": [1,\n  2,,\n]}"));
  try {
    json::parse_file(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.formatted(), path + ":3: unexpected character ','");
  }
  EXPECT_THROW(json::parse_file((dir / "missing.json").string()), Error);
}

TEST(Json, BuildingValues) {
  Value v;
  v.set("a", 1);
  v.set("b", Value::Array{Value("x"), Value(true)});
  v.set("a", 2);  // replaces
  Value arr;
  arr.push_back(Value());
  arr.push_back(3.5);
  v.set("c", arr);
  EXPECT_EQ(v.dump(), R"({"a":2,"b":["x",true],"c":[null,3.5]})");
  EXPECT_EQ(v.dump(2), "{\n  \"a\": 2,\n  \"b\": [\"x\", true],\n  \"c\": [null, 3.5]\n}");
  EXPECT_THROW(Value(1).set("x", 1), Error);
}

}  // namespace
}  // namespace cgpipe
