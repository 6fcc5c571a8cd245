// An RGBA8 image, top row first, and PNG output.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace formsim::render {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4 bytes, top row first

  const std::uint8_t* Pixel(int x, int y) const { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
};

// Writes `image` as an RGB PNG at `path`, atomically ("<path>.partial", then renamed). compression_level
// 0..9 (zlib). Throws InputError naming the path when it cannot be written.
void WritePng(const Image& image, const std::string& path, int compression_level = 3);

// Reads an 8-bit RGB or RGBA PNG (for tests and tools). Throws InputError naming the path.
Image ReadPng(const std::string& path);

}  // namespace formsim::render
