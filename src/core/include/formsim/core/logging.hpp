#pragma once
#include <optional>
#include <string>

namespace formsim {
// Configures the default spdlog logger (stderr) at `level` ("trace", "debug", "info", "warn", "error",
// "critical", "off"). Returns false for an unknown level name.
bool SetupLogging(const std::string& level);
}  // namespace formsim
