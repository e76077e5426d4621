#include "cgpipe/clip/polygon.hpp"

#include <cmath>

namespace cgpipe::clip {

double signed_area(const Ring& r) {
  double a = 0;
  size_t n = r.size();
  for (size_t i = 0, j = n ? n - 1 : 0; i < n; j = i++) a += r[j].x * r[i].y - r[i].x * r[j].y;
  return 0.5 * a;
}

double area(const Polygon& p) {
  double a = 0;
  for (size_t i = 0; i < p.rings.size(); ++i) {
    double ri = std::abs(signed_area(p.rings[i]));
    a += i == 0 ? ri : -ri;
  }
  return a;
}

double area(const MultiPolygon& m) {
  double a = 0;
  for (const auto& p : m) a += area(p);
  return a;
}

}  // namespace cgpipe::clip
