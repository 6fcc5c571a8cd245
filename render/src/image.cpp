#include "formsim/render/image.hpp"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "formsim/core/atomic_file.hpp"
#include "formsim/core/diagnostics.hpp"

namespace formsim::render {

// A PNG that cannot be written (a full disk, a folder gone) is a runtime failure (exit 1), not bad input: the
// commands check their output folders before anything is drawn. Nothing half-written is left.
void WritePng(const Image& image, const std::string& path, int compression_level) {
  std::unique_ptr<AtomicFile> file;
  try {
    file = std::make_unique<AtomicFile>(path);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": cannot write the PNG: " + std::strerror(errno));
  }
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng: out of memory");
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3);
  for (std::size_t i = 0, n = rgb.size() / 3; i < n; ++i) std::memcpy(&rgb[i * 3], &image.rgba[i * 4], 3);
  for (int y = 0; y < image.height; ++y)
    rows[static_cast<std::size_t>(y)] = &rgb[static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) * 3];
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    file->Discard();
    throw std::runtime_error(path + ": writing the PNG failed (" + std::strerror(errno) + ")");
  }
  png_init_io(png, file->stream());
  png_set_compression_level(png, compression_level);
  png_set_filter(png, 0, compression_level <= 3 ? PNG_FILTER_SUB : PNG_ALL_FILTERS);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  try {
    file->Commit();
  } catch (const std::runtime_error& e) {
    file->Discard();
    throw std::runtime_error(path + ": " + e.what());
  }
}

Image ReadPng(const std::string& path) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    throw InputError(SourceLocation{path, 0, 0, {}}, std::string("cannot read the PNG: ") + img.message);
  img.format = PNG_FORMAT_RGBA;
  Image out;
  out.width = static_cast<int>(img.width);
  out.height = static_cast<int>(img.height);
  out.rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr)) {
    png_image_free(&img);
    throw InputError(SourceLocation{path, 0, 0, {}}, std::string("cannot read the PNG: ") + img.message);
  }
  return out;
}

}  // namespace formsim::render
