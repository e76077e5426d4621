// The three parts of the OpenGL agreement test (main.cpp runs them): fixed-function scenes,
// cube-map environment lookups, shadow-map depth and lookups. Each prints one line per case
// and returns false when a case exceeds its limits.
#pragma once

#include "cgpipe/core/rng.hpp"
#include "compare.hpp"
#include "gl_context.hpp"

namespace cgpipe::osmesa {

bool run_fixed_function(GlContext& ctx);
bool run_cube_maps(GlContext& ctx);
bool run_shadow_maps(GlContext& ctx);

// Deterministic uniform reals for building scenes.
struct Rng {
  explicit Rng(uint64_t seed) : pcg(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * pcg.uniform_double(); }
  Pcg32 pcg;
};

}  // namespace cgpipe::osmesa
