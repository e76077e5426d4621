// The small pixel interface every raster2d algorithm emits through: a rectangle of visible
// pixels (Bounds) and non-owning callbacks (FunctionRef) for pixels, weighted pixels and
// spans, so that clipping to the image and painting stay separate from the algorithms.
#pragma once

#include <cstdint>
#include <type_traits>
#include <utility>

namespace cgpipe::raster2d {

// Integer rasterizers take coordinates and radii with |v| <= kMaxCoord (2^52 ≈ 4.5e15 pixel
// units); inside that range every decision variable and closed form is exact (64-bit walk,
// __int128 entry computations). Larger inputs are a contract violation (CGPIPE_CHECK); the
// drawing interpreter clips geometrically before it gets there (drawing.hpp).
inline constexpr int64_t kMaxCoord = int64_t(1) << 52;

// The visible pixels: columns xmin..xmax and rows ymin..ymax, inclusive. Nothing outside is
// ever emitted, and no algorithm walks steps that lie wholly outside.
struct Bounds {
  int64_t xmin = 0, ymin = 0, xmax = -1, ymax = -1;
  static Bounds image(int width, int height) { return {0, 0, int64_t(width) - 1, int64_t(height) - 1}; }
  bool contains(int64_t x, int64_t y) const { return x >= xmin && x <= xmax && y >= ymin && y <= ymax; }
  bool empty() const { return xmin > xmax || ymin > ymax; }
};

// A non-owning reference to a callable (like C++26 std::function_ref): two pointers, no
// allocation, cheap to pass by value into hot loops.
template <typename Signature>
class FunctionRef;

template <typename R, typename... Args>
class FunctionRef<R(Args...)> {
 public:
  template <typename F, typename = std::enable_if_t<!std::is_same_v<std::decay_t<F>, FunctionRef>>>
  FunctionRef(F&& f)  // NOLINT(google-explicit-constructor): implicit like std::function_ref
      : object_(const_cast<void*>(static_cast<const void*>(&f))),
        call_([](void* o, Args... args) -> R {
          return (*static_cast<std::remove_reference_t<F>*>(o))(std::forward<Args>(args)...);
        }) {}
  R operator()(Args... args) const { return call_(object_, std::forward<Args>(args)...); }

 private:
  void* object_;
  R (*call_)(void*, Args...);
};

// One pixel (x, y) of a shape, inside the Bounds.
using PixelFn = FunctionRef<void(int x, int y)>;
// One pixel with a coverage (weight) in [0, 1], inside the Bounds (Xiaolin Wu).
using CoverageFn = FunctionRef<void(int x, int y, float coverage)>;
// The pixels x_begin <= x < x_end of row y (x_begin < x_end, all inside the Bounds).
using SpanFn = FunctionRef<void(int y, int x_begin, int x_end)>;

}  // namespace cgpipe::raster2d
