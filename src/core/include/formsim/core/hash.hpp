#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace formsim {
// 64-bit FNV-1a of `bytes`: identifies a file's content in run records (not cryptographic).
std::uint64_t Fnv1a64(std::string_view bytes);
// The same as 16 lowercase hex digits.
std::string Fnv1a64Hex(std::string_view bytes);
}  // namespace formsim
