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
