// Image files: PNG/JPG/TGA/BMP/HDR/PFM/PPM in (stb_image + our PFM/PPM readers), PNG (our
// fast libdeflate-based encoder), PPM and PFM out. Every write is atomic (SPEC.md section 2).
// Images in memory have row 0 at the bottom; files store the top row first (PFM bottom first,
// as that format defines), so readers and writers flip as needed.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cgpipe/image/image.hpp"

namespace cgpipe {

// PNG row filters (PNG spec section 9). Adaptive picks, per row, the filter whose output
// has the smallest sum of absolute values taken as signed bytes (the heuristic of the PNG
// spec section 12.8 and libpng).
enum class PngFilter { Adaptive, None, Sub, Up, Average, Paeth };

struct PngOptions {
  int level = 1;  // deflate level 0..12 (libdeflate); the default favours speed
  PngFilter filter = PngFilter::Adaptive;
};

// 8-bit images with the file's channel count (1-4). Throws cgpipe::Error(path) on failure.
Image8 read_image8(const std::string& path);
Image8 decode_image8(std::span<const uint8_t> bytes);  // from memory (errors have no file)
// Float images: HDR/PFM as stored, 8-bit formats as byte / 255.
ImageF read_imagef(const std::string& path);
ImageF decode_imagef(std::span<const uint8_t> bytes);

std::vector<uint8_t> encode_png(const Image8& img, const PngOptions& opt = {});
void write_png(const std::string& path, const Image8& img, const PngOptions& opt = {});
void write_ppm(const std::string& path, const Image8& img);  // P5 (1 channel) or P6 (3)
void write_pfm(const std::string& path, const ImageF& img);  // Pf (1 channel) or PF (3)
// By extension: .png, .ppm/.pgm, (8-bit) — throws on an unknown extension.
void write_image(const std::string& path, const Image8& img);

// In-memory forms of the PPM/PFM writers (same bytes as the files).
std::vector<uint8_t> encode_ppm(const Image8& img);
std::vector<uint8_t> encode_pfm(const ImageF& img);

}  // namespace cgpipe
