// Inputs found by the libFuzzer campaigns (fuzz/fuzz_*.cpp) that once broke a mesh reader;
// each must now end in cgpipe::Error (the same bytes are kept in fuzz/corpus/ for replay).
#include <gtest/gtest.h>

#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/mesh/mesh_io.hpp"

namespace cgpipe::mesh {
namespace {

// OFF: "nv + nf" of the header's counts overflowed int64 (UBSan: signed overflow) before the
// "more than the file can hold" check, so a huge face count slipped past it.
TEST(FuzzRegressions, OffCountsNearInt64MaxAreRefused) {
  EXPECT_THROW(read_off("10 9223372036854775807"), Error);
  EXPECT_THROW(read_off("OFF\n9223372036854775807 9223372036854775807 0\n"), Error);
  EXPECT_THROW(read_off("OFF\n1 9223372036854775807 0\n0 0 0\n"), Error);
  // The check still admits counts the file can hold.
  IndexedMesh m = read_off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(m.num_vertices(), 3u);
  EXPECT_EQ(m.num_faces(), 1u);
}

}  // namespace
}  // namespace cgpipe::mesh
