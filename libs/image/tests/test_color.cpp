// HSV and HSL against known colors, against the closed-form alternative formulas (the
// "f(n)" forms of the same hexcone models), and round trips on many random colors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cgpipe/image/color.hpp"

using namespace cgpipe;

namespace {
// Closed forms: HSV f(n) = v - v·s·max(0, min(k, 4 - k, 1)), k = (n + h/60) mod 6;
// HSL f(n) = l - a·max(-1, min(k - 3, 9 - k, 1)), k = (n + h/30) mod 12, a = s·min(l, 1-l).
Rgb hsv_closed_form(const Hsv& c) {
  auto f = [&](double n) {
    double k = std::fmod(n + c.h / 60.0, 6.0);
    return c.v - c.v * c.s * std::max(0.0, std::min({k, 4.0 - k, 1.0}));
  };
  return {f(5), f(3), f(1)};
}
Rgb hsl_closed_form(const Hsl& c) {
  double a = c.s * std::min(c.l, 1.0 - c.l);
  auto f = [&](double n) {
    double k = std::fmod(n + c.h / 30.0, 12.0);
    return c.l - a * std::max(-1.0, std::min({k - 3.0, 9.0 - k, 1.0}));
  };
  return {f(0), f(8), f(4)};
}
void expect_rgb_near(const Rgb& a, const Rgb& b, double eps) {
  EXPECT_NEAR(a.r, b.r, eps);
  EXPECT_NEAR(a.g, b.g, eps);
  EXPECT_NEAR(a.b, b.b, eps);
}
}  // namespace

TEST(Hsv, KnownColors) {
  struct Case { Rgb rgb; Hsv hsv; };
  const Case cases[] = {
      {{1, 0, 0}, {0, 1, 1}},     {{1, 1, 0}, {60, 1, 1}},    {{0, 1, 0}, {120, 1, 1}},
      {{0, 1, 1}, {180, 1, 1}},   {{0, 0, 1}, {240, 1, 1}},   {{1, 0, 1}, {300, 1, 1}},
      {{0, 0, 0}, {0, 0, 0}},     {{1, 1, 1}, {0, 0, 1}},     {{0.5, 0.5, 0.5}, {0, 0, 0.5}},
      {{0.5, 0.25, 0.25}, {0, 0.5, 0.5}}, {{0.2, 0.4, 0.1}, {100, 0.75, 0.4}},
  };
  for (const Case& c : cases) {
    Hsv h = rgb_to_hsv(c.rgb);
    EXPECT_NEAR(h.h, c.hsv.h, 1e-9);
    EXPECT_NEAR(h.s, c.hsv.s, 1e-12);
    EXPECT_NEAR(h.v, c.hsv.v, 1e-12);
    expect_rgb_near(hsv_to_rgb(c.hsv), c.rgb, 1e-12);
  }
  expect_rgb_near(hsv_to_rgb({360, 1, 1}), {1, 0, 0}, 1e-12);
  expect_rgb_near(hsv_to_rgb({-120, 1, 1}), {0, 0, 1}, 1e-12);
}

TEST(Hsl, KnownColors) {
  struct Case { Rgb rgb; Hsl hsl; };
  const Case cases[] = {
      {{1, 0, 0}, {0, 1, 0.5}},     {{0, 1, 0}, {120, 1, 0.5}},   {{0, 0, 1}, {240, 1, 0.5}},
      {{1, 1, 1}, {0, 0, 1}},       {{0, 0, 0}, {0, 0, 0}},       {{0.75, 0.25, 0.25}, {0, 0.5, 0.5}},
      {{0.5, 1, 0.5}, {120, 1, 0.75}}, {{0.25, 0.25, 0.5}, {240, 1.0 / 3.0, 0.375}},
  };
  for (const Case& c : cases) {
    Hsl h = rgb_to_hsl(c.rgb);
    EXPECT_NEAR(h.h, c.hsl.h, 1e-9);
    EXPECT_NEAR(h.s, c.hsl.s, 1e-12);
    EXPECT_NEAR(h.l, c.hsl.l, 1e-12);
    expect_rgb_near(hsl_to_rgb(c.hsl), c.rgb, 1e-12);
  }
}

TEST(ColorModels, RandomRoundTripsAndClosedForms) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    Rgb c{u(rng), u(rng), u(rng)};
    if (i % 10 == 0) c.g = c.r;  // ties between channels
    if (i % 17 == 0) c = {c.r, c.r, c.r};
    Hsv hsv = rgb_to_hsv(c);
    Hsl hsl = rgb_to_hsl(c);
    ASSERT_GE(hsv.h, 0.0);
    ASSERT_LT(hsv.h, 360.0);
    ASSERT_GE(hsl.s, 0.0);
    ASSERT_LE(hsl.s, 1.0 + 1e-12);
    expect_rgb_near(hsv_to_rgb(hsv), c, 1e-12);
    expect_rgb_near(hsl_to_rgb(hsl), c, 1e-12);
    expect_rgb_near(hsv_closed_form(hsv), c, 1e-12);
    expect_rgb_near(hsl_closed_form(hsl), c, 1e-12);
    // And the other way: random HSV/HSL agree with the closed forms.
    Hsv rh{u(rng) * 360.0, u(rng), u(rng)};
    expect_rgb_near(hsv_to_rgb(rh), hsv_closed_form(rh), 1e-12);
    Hsl rl{u(rng) * 360.0, u(rng), u(rng)};
    expect_rgb_near(hsl_to_rgb(rl), hsl_closed_form(rl), 1e-12);
    // HSV round trip in the other direction where hue and saturation are defined.
    if (rh.s > 1e-3 && rh.v > 1e-3) {
      Hsv back = rgb_to_hsv(hsv_to_rgb(rh));
      double dh = std::fabs(back.h - rh.h);
      EXPECT_LT(std::min(dh, 360.0 - dh), 1e-7);
      EXPECT_NEAR(back.s, rh.s, 1e-9);
      EXPECT_NEAR(back.v, rh.v, 1e-12);
    }
  }
}
