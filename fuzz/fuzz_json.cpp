// Fuzz target for the JSON parser: arbitrary bytes either fail with cgpipe::Error or parse;
// what parses must dump, reparse and dump again to the same text (compact and pretty).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "cgpipe/core/check.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  cgpipe::json::Value v;
  try {
    v = cgpipe::json::parse(text);
  } catch (const cgpipe::Error&) {
    return 0;  // malformed input is expected
  }
  std::string first = v.dump();
  std::string pretty = v.dump(2);
  cgpipe::json::Value again;
  try {
    again = cgpipe::json::parse(first);
  } catch (const cgpipe::Error& e) {
    CGPIPE_CHECK_MSG(false, e.what());  // our own output must parse
  }
  CGPIPE_CHECK(again.dump() == first);
  CGPIPE_CHECK(cgpipe::json::parse(pretty).dump() == first);
  return 0;
}
