// Color models: RGB <-> HSV (hexcone) and RGB <-> HSL (double hexcone), after A. R. Smith,
// "Color Gamut Transform Pairs" (SIGGRAPH 1978) and Foley, van Dam, Feiner & Hughes,
// "Computer Graphics: Principles and Practice", 2nd ed., section 13.3.4-13.3.5.
#pragma once

namespace cgpipe {

struct Rgb {
  double r = 0, g = 0, b = 0;  // each in [0, 1]
};
struct Hsv {
  double h = 0, s = 0, v = 0;  // hue in degrees [0, 360), saturation and value in [0, 1]
};
struct Hsl {
  double h = 0, s = 0, l = 0;  // hue in degrees [0, 360), saturation and lightness in [0, 1]
};

// The hue of an achromatic color (r = g = b, Foley's UNDEFINED) is returned as 0, and its
// saturation is 0. Hue inputs outside [0, 360) are wrapped.
Hsv rgb_to_hsv(const Rgb& c);
Rgb hsv_to_rgb(const Hsv& c);
Hsl rgb_to_hsl(const Rgb& c);
Rgb hsl_to_rgb(const Hsl& c);

}  // namespace cgpipe
