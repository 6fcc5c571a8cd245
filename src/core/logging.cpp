#include "formsim/core/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace formsim {
bool SetupLogging(const std::string& level) {
  const auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") return false;
  auto logger = spdlog::stderr_color_mt("formsim");
  logger->set_pattern("[%l] %v");
  logger->set_level(lvl);
  spdlog::set_default_logger(logger);
  return true;
}
}  // namespace formsim
