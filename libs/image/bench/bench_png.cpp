// PNG encoding of a rendered-looking 1920x1080 RGB8 frame: ours (default options, all cores
// and one core) against libpng at its defaults (zlib level 6, adaptive filters) and at
// level 1 with the Up filter, in the same run. Prints time (median of runs) and size, and
// the ratios on one line. Usage: bench_png [runs] [save_frame.png]
#include <png.h>
#include <stb_image.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <vector>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/image/io.hpp"

using namespace cgpipe;

namespace {

// Sky gradient, a checkered floor in perspective, three Lambert-shaded spheres with soft
// shadows, and a little per-pixel noise like a path tracer's.
Image8 render_frame(int w, int h) {
  Image8 img(w, h, 3);
  std::mt19937 rng(12345);
  std::normal_distribution<float> noise(0.0f, 0.012f);
  struct Sphere { float x, y, z, r, cr, cg, cb; };
  const Sphere spheres[] = {{-1.2f, 0.5f, -4.0f, 0.5f, 0.9f, 0.3f, 0.2f},
                            {0.3f, 0.8f, -5.0f, 0.8f, 0.2f, 0.6f, 0.9f},
                            {1.6f, 0.35f, -3.5f, 0.35f, 0.9f, 0.85f, 0.3f}};
  const float lx = -0.5f, ly = 0.8f, lz = 0.3f, ll = std::sqrt(lx * lx + ly * ly + lz * lz);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      // Camera at (0, 1, 0) looking down -z, 50 degree vertical field of view.
      float px = (2.0f * (i + 0.5f) / w - 1.0f) * std::tan(0.436f) * float(w) / float(h);
      float py = (2.0f * (j + 0.5f) / h - 1.0f) * std::tan(0.436f);
      float dx = px, dy = py, dz = -1.0f, dl = std::sqrt(dx * dx + dy * dy + dz * dz);
      dx /= dl, dy /= dl, dz /= dl;
      float r = 0.55f + 0.3f * dy, g = 0.7f + 0.2f * dy, b = 0.95f;  // sky
      float best = 1e30f;
      for (const Sphere& s : spheres) {
        float ox = -s.x, oy = 1.0f - s.y, oz = -s.z;
        float bb = ox * dx + oy * dy + oz * dz, cc = ox * ox + oy * oy + oz * oz - s.r * s.r;
        float disc = bb * bb - cc;
        if (disc < 0) continue;
        float t = -bb - std::sqrt(disc);
        if (t <= 0 || t >= best) continue;
        best = t;
        float nx = (dx * t - s.x) / s.r, ny = (1.0f + dy * t - s.y) / s.r, nz = (dz * t - s.z) / s.r;
        float lam = std::max(0.0f, (nx * lx + ny * ly + nz * lz) / ll);
        r = s.cr * (0.15f + 0.85f * lam), g = s.cg * (0.15f + 0.85f * lam), b = s.cb * (0.15f + 0.85f * lam);
      }
      if (best == 1e30f && dy < 0) {  // floor y = 0
        float t = -1.0f / dy, fx = dx * t, fz = dz * t;
        bool check = (int(std::floor(fx)) + int(std::floor(fz))) & 1;
        float shade = 1.0f;
        for (const Sphere& s : spheres) {
          float d2 = (fx - s.x) * (fx - s.x) + (fz - s.z) * (fz - s.z);
          shade *= 1.0f - 0.6f * std::exp(-d2 / (s.r * s.r * 1.5f));
        }
        float fog = std::exp(-0.04f * t);
        float base = check ? 0.8f : 0.3f;
        r = (base * shade) * fog + 0.6f * (1 - fog), g = (base * shade) * fog + 0.7f * (1 - fog);
        b = (base * shade * 0.9f) * fog + 0.9f * (1 - fog);
      }
      uint8_t* p = img.pixel(i, j);
      const float c[3] = {r, g, b};
      for (int k = 0; k < 3; ++k)
        p[k] = uint8_t(std::lround(std::clamp(c[k] + noise(rng), 0.0f, 1.0f) * 255.0f));
    }
  return img;
}

void png_append(png_structp png, png_bytep data, png_size_t n) {
  auto* v = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
  v->insert(v->end(), data, data + n);
}
void png_no_flush(png_structp) {}

// libpng with its defaults, or with a given zlib level and filter set (-1: default).
std::vector<uint8_t> libpng_encode(const Image8& img, int level, int filters) {
  std::vector<uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    std::fprintf(stderr, "libpng failed\n");
    std::exit(1);
  }
  png_set_write_fn(png, &out, png_append, png_no_flush);
  png_set_IHDR(png, info, png_uint_32(img.width()), png_uint_32(img.height()), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (level >= 0) png_set_compression_level(png, level);
  if (filters >= 0) png_set_filter(png, PNG_FILTER_TYPE_BASE, filters);
  png_write_info(png, info);
  for (int r = img.height() - 1; r >= 0; --r) png_write_row(png, img.row(r));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return out;
}

struct Result {
  double ms;
  size_t bytes;
};

Result measure(int runs, const std::function<std::vector<uint8_t>()>& f, const Image8& expect) {
  std::vector<double> t;
  size_t bytes = 0;
  for (int i = 0; i < runs; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    std::vector<uint8_t> png = f();
    auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    bytes = png.size();
    if (i == 0) {  // every encoder's output must decode to the frame
      Image8 back = decode_image8(png);
      if (!(back == expect)) {
        std::fprintf(stderr, "decode mismatch\n");
        std::exit(1);
      }
    }
  }
  std::sort(t.begin(), t.end());
  return {t[t.size() / 2], bytes};
}

}  // namespace

int main(int argc, char** argv) {
  int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  Image8 frame = render_frame(1920, 1080);
  if (argc > 2) write_png(argv[2], frame);
  Result ours = measure(runs, [&] { return encode_png(frame); }, frame);
  Result ours1;
  {
    ThreadLimit one(1);
    ours1 = measure(runs, [&] { return encode_png(frame); }, frame);
  }
  Result def = measure(runs, [&] { return libpng_encode(frame, -1, -1); }, frame);
  Result fast = measure(runs, [&] { return libpng_encode(frame, 1, PNG_FILTER_UP); }, frame);
  std::printf("png 1920x1080 RGB8 (%d threads): ours %.1f ms %zu B | ours 1 thread %.1f ms %zu B | "
              "libpng default %.1f ms %zu B | libpng level 1+Up %.1f ms %zu B\n",
              thread_count(), ours.ms, ours.bytes, ours1.ms, ours1.bytes, def.ms, def.bytes, fast.ms, fast.bytes);
  std::printf("ours: %.1fx faster than libpng default at %.2fx its size (1 thread: %.1fx); "
              "%.1fx faster than libpng level 1+Up at %.2fx its size\n",
              def.ms / ours.ms, double(ours.bytes) / double(def.bytes), def.ms / ours1.ms, fast.ms / ours.ms,
              double(ours.bytes) / double(fast.bytes));
  return 0;
}
