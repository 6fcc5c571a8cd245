#include "text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "formsim/core/diagnostics.hpp"

namespace formsim::render {

std::u32string DecodeUtf8(const std::string& s) {
  std::u32string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    int len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + len > s.size()) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    char32_t cp = len == 1 ? c : len == 2 ? (c & 0x1F) : len == 3 ? (c & 0x0F) : (c & 0x07);
    for (int k = 1; k < len; ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
    out.push_back(cp);
    i += static_cast<std::size_t>(len);
  }
  return out;
}

static FT_Face LoadFace(FT_Library lib, const std::string& path) {
  if (!std::filesystem::exists(path))
    throw InputError(SourceLocation{path, 0, 0, {}},
                     "font file not found (install the Debian package fonts-dejavu-core, or pass --font)");
  FT_Face face = nullptr;
  if (FT_New_Face(lib, path.c_str(), 0, &face) != 0)
    throw InputError(SourceLocation{path, 0, 0, {}}, "FreeType cannot read this font file");
  return face;
}

TextRasterizer::TextRasterizer(const std::string& regular_path, const std::string& bold_path) {
  if (FT_Init_FreeType(&library_) != 0) throw std::runtime_error("FreeType initialisation failed");
  try {
    regular_ = LoadFace(library_, regular_path);
    bold_ = LoadFace(library_, bold_path);
  } catch (...) {
    if (regular_) FT_Done_Face(regular_);
    FT_Done_FreeType(library_);
    throw;
  }
}

TextRasterizer::~TextRasterizer() {
  cache_.clear();
  if (bold_) FT_Done_Face(bold_);
  if (regular_) FT_Done_Face(regular_);
  if (library_) FT_Done_FreeType(library_);
}

const TextRasterizer::Glyph& TextRasterizer::GlyphFor(char32_t code, int px, bool bold) {
  const auto key = std::make_tuple(code, px, bold);
  auto it = cache_.find(key);
  if (it != cache_.end()) return it->second;
  FT_Face face = bold ? bold_ : regular_;
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px));
  Glyph g;
  FT_UInt index = FT_Get_Char_Index(face, code);
  if (index == 0) index = FT_Get_Char_Index(face, U'?');
  if (FT_Load_Glyph(face, index, FT_LOAD_RENDER | FT_LOAD_TARGET_LIGHT) == 0) {
    const FT_GlyphSlot slot = face->glyph;
    const FT_Bitmap& bm = slot->bitmap;
    g.width = static_cast<int>(bm.width);
    g.rows = static_cast<int>(bm.rows);
    g.left = slot->bitmap_left;
    g.top = slot->bitmap_top;
    g.advance = static_cast<double>(slot->advance.x) / 64.0;
    g.coverage.resize(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.rows));
    for (int r = 0; r < g.rows; ++r)
      std::copy_n(bm.buffer + static_cast<std::ptrdiff_t>(r) * bm.pitch, g.width,
                  g.coverage.begin() + static_cast<std::ptrdiff_t>(r) * g.width);
  }
  return cache_.emplace(key, std::move(g)).first->second;
}

TextExtent TextRasterizer::Measure(const std::string& utf8, int px, bool bold) {
  TextExtent e;
  FT_Face face = bold ? bold_ : regular_;
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px));
  e.ascent = static_cast<double>(face->size->metrics.ascender) / 64.0;
  e.descent = -static_cast<double>(face->size->metrics.descender) / 64.0;
  for (char32_t c : DecodeUtf8(utf8)) e.width += GlyphFor(c, px, bold).advance;
  return e;
}

void TextRasterizer::Draw(Image& image, const std::string& utf8, double x, double y, int px, bool bold,
                          Rgba color) {
  double pen = std::round(x);
  const int base = static_cast<int>(std::lround(y));
  for (char32_t c : DecodeUtf8(utf8)) {
    const Glyph& g = GlyphFor(c, px, bold);
    const int x0 = static_cast<int>(std::lround(pen)) + g.left;
    const int y0 = base - g.top;
    for (int r = 0; r < g.rows; ++r) {
      const int yy = y0 + r;
      if (yy < 0 || yy >= image.height) continue;
      for (int col = 0; col < g.width; ++col) {
        const int xx = x0 + col;
        if (xx < 0 || xx >= image.width) continue;
        const int cov = g.coverage[static_cast<std::size_t>(r) * static_cast<std::size_t>(g.width) +
                                   static_cast<std::size_t>(col)];
        if (cov == 0) continue;
        const int a = static_cast<int>(std::lround(cov * color.a));  // 0..255
        std::uint8_t* p = &image.rgba[(static_cast<std::size_t>(yy) * static_cast<std::size_t>(image.width) +
                                       static_cast<std::size_t>(xx)) * 4];
        const int src[3] = {static_cast<int>(std::lround(color.r * 255.0F)),
                            static_cast<int>(std::lround(color.g * 255.0F)),
                            static_cast<int>(std::lround(color.b * 255.0F))};
        for (int ch = 0; ch < 3; ++ch) p[ch] = static_cast<std::uint8_t>((src[ch] * a + p[ch] * (255 - a) + 127) / 255);
      }
    }
    pen += g.advance;
  }
}

}  // namespace formsim::render
