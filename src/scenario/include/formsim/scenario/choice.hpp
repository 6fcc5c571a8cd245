// A world-file choice: an enum value and the name the world file spells it by (scenario.hpp's tables).
#pragma once
#include <array>
#include <cstddef>

namespace formsim::scenario {

template <class E>
struct Choice {
  E value;
  const char* name;
};

// The world file's name of `value` in `table` ("?" if it has none).
template <class E, std::size_t N>
constexpr const char* NameOf(E value, const std::array<Choice<E>, N>& table) {
  for (const Choice<E>& c : table)
    if (c.value == value) return c.name;
  return "?";
}

}  // namespace formsim::scenario
