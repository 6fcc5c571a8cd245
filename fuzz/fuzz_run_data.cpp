// libFuzzer harness: the renderer's run-directory reader. One input holds scene.json, trace.csv and
// formation.csv, separated by lines "@@" (kSeparator); each part present goes through ParseScene,
// ParseTrace and ParseFormation in the order LoadRunDirectory uses them.
#include <spdlog/spdlog.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "formsim/render/run_data.hpp"
#include "fuzz_check.hpp"

namespace {

constexpr const char* kSeparator = "\n@@\n";

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t at; (at = text.find(kSeparator, start)) != std::string::npos; start = at + 4)
    parts.push_back(text.substr(start, at - start));
  parts.push_back(text.substr(start));
  return parts;
}

void Read(const std::vector<std::string>& parts) {
  using namespace formsim::render;
  const Scene scene = ParseScene(parts[0], "scene.json");
  if (parts.size() < 2) return;
  std::vector<TickSample> samples = ParseTrace(parts[1], "trace.csv", scene);
  if (parts.size() < 3) return;
  ParseFormation(parts[2], "formation.csv", samples);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  spdlog::set_level(spdlog::level::off);
  try {
    Read(Split(formsim::fuzz::AsText(data, size)));
  } catch (const formsim::InputError& e) {
    formsim::fuzz::CheckInputError(e);
  }
  return 0;
}
