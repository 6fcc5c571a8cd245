// Line and column of a byte offset, for the readers whose parser reports offsets (nlohmann::json), and
// the offset of a number that overflows (which nlohmann reports without one).
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <string>

#include "formsim/core/diagnostics.hpp"

namespace formsim {

// The 1-based line and column of byte `offset` of `text`, in `file`.
inline SourceLocation LocationAtOffset(const std::string& file, const std::string& text, std::size_t offset) {
  SourceLocation loc{file, 1, 1, ""};
  for (std::size_t k = 0; k < offset && k < text.size(); ++k) {
    if (text[k] == '\n') {
      ++loc.line;
      loc.column = 1;
    } else {
      ++loc.column;
    }
  }
  return loc;
}

// The byte offset of the first byte of `text` that is not well-formed UTF-8 (RFC 3629: no overlong forms, no
// surrogates, nothing above U+10FFFF, no truncated sequence); text.size() if every byte is.
inline std::size_t OffsetOfInvalidUtf8(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c == 0xE0) len = 3, lo = 0xA0;
    else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) len = 3;
    else if (c == 0xED) len = 3, hi = 0x9F;
    else if (c == 0xF0) len = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3) len = 4;
    else if (c == 0xF4) len = 4, hi = 0x8F;
    else return i;
    if (i + len > n || s[i + 1] < lo || s[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k)
      if (s[i + k] < 0x80 || s[i + k] > 0xBF) return i;
    i += len;
  }
  return n;
}

// Throws InputError at the line:col of the first byte of `text` (the contents of `file`, a `what` such as
// "a world file") that is not UTF-8, naming the byte: every reader refuses such text with its place.
inline void RequireUtf8(const std::string& file, const std::string& text, const std::string& what) {
  const std::size_t at = OffsetOfInvalidUtf8(text);
  if (at == text.size()) return;
  static const char* kHex = "0123456789abcdef";
  const auto b = static_cast<unsigned char>(text[at]);
  throw InputError(LocationAtOffset(file, text, at), std::string("invalid UTF-8 (byte 0x") + kHex[b >> 4] + kHex[b & 15] +
                                                         "): " + what + " must be UTF-8 text");
}

// The byte offset of the first number outside JSON strings of `text` that overflows a double (nlohmann
// reports "number overflow" without a position); text.size() if there is none.
inline std::size_t OffsetOfOverflowingNumber(const std::string& text) {
  bool in_string = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (in_string) {
      if (c == '\\') ++k;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      char* end = nullptr;
      const double v = std::strtod(text.c_str() + k, &end);
      if (std::isinf(v)) return k;
      k = static_cast<std::size_t>(end - text.c_str());
      if (k > 0) --k;
    }
  }
  return text.size();
}

}  // namespace formsim
