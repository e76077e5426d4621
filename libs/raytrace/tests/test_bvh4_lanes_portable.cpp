// The BVH4 kernel tests of bvh4_lanes_tests.hpp on the portable kernels (no SSE), which no
// x86 build of the library uses: the same results bit for bit.
#define CGPIPE_BVH4_PORTABLE 1
#define CGPIPE_LANES_SUITE PackLanesPortable
#include "bvh4_lanes_tests.hpp"
