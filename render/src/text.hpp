// FreeType text: glyph coverage bitmaps, cached, blended into an RGBA image on the CPU (the last
// layer of a frame). Internal to render/.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "formsim/render/frame.hpp"
#include "formsim/render/image.hpp"

typedef struct FT_LibraryRec_* FT_Library;
typedef struct FT_FaceRec_* FT_Face;

namespace formsim::render {

struct TextExtent {
  double width = 0.0;    // advance width [px]
  double ascent = 0.0;   // above the baseline [px]
  double descent = 0.0;  // below the baseline [px], positive
};

class TextRasterizer {
 public:
  // Loads both fonts; throws InputError naming a font file that is missing or unreadable.
  TextRasterizer(const std::string& regular_path, const std::string& bold_path);
  ~TextRasterizer();
  TextRasterizer(const TextRasterizer&) = delete;
  TextRasterizer& operator=(const TextRasterizer&) = delete;

  TextExtent Measure(const std::string& utf8, int px, bool bold);
  // Blends `utf8` into `image` with its baseline starting at pixel (x, y) (y down).
  void Draw(Image& image, const std::string& utf8, double x, double y, int px, bool bold, Rgba color);

 private:
  struct Glyph {
    int width = 0, rows = 0, left = 0, top = 0;
    double advance = 0.0;  // [px]
    std::vector<std::uint8_t> coverage;
  };
  const Glyph& GlyphFor(char32_t code, int px, bool bold);

  FT_Library library_ = nullptr;
  FT_Face regular_ = nullptr;
  FT_Face bold_ = nullptr;
  std::map<std::tuple<char32_t, int, bool>, Glyph> cache_;
};

// Decodes UTF-8 (invalid bytes become U+FFFD).
std::u32string DecodeUtf8(const std::string& s);

}  // namespace formsim::render
