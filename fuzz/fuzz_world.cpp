// libFuzzer harness: a world file's text through the parser and validator (scenario::ParseScenario).
// Stops before anything is loaded or simulated (URDFs are only named, not read).
#include <spdlog/spdlog.h>

#include <cstddef>
#include <cstdint>

#include "formsim/scenario/scenario.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  spdlog::set_level(spdlog::level::off);  // warnings are expected; the outcome is what is checked
  try {
    formsim::scenario::ParseScenario(formsim::fuzz::AsText(data, size), "fuzz_world.yaml");
  } catch (const formsim::InputError& e) {
    formsim::fuzz::CheckInputError(e);
  }
  return 0;
}
