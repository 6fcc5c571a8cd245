// formsim's replaceable logger (logging.hpp): one shared_ptr behind a mutex, stderr by default.
#include "formsim/core/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <utility>

namespace formsim {
namespace {

std::shared_ptr<spdlog::logger> StderrLogger(spdlog::level::level_enum level) {
  // Not registered in spdlog's registry: a caller's own logger named "formsim" does not collide with it.
  auto logger = std::make_shared<spdlog::logger>("formsim", std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  logger->set_pattern("[%l] %v");
  logger->set_level(level);
  return logger;
}

struct LoggerSlot {
  std::mutex mutex;
  std::shared_ptr<spdlog::logger> logger = StderrLogger(spdlog::level::info);
};

LoggerSlot& Slot() {
  static LoggerSlot slot;  // constructed on first use (thread-safe), so logging works during static init
  return slot;
}

}  // namespace

std::shared_ptr<spdlog::logger> Logger() {
  LoggerSlot& s = Slot();
  std::lock_guard lock(s.mutex);
  return s.logger;
}

void SetLogger(std::shared_ptr<spdlog::logger> logger) {
  if (!logger) logger = std::make_shared<spdlog::logger>("formsim");  // no sinks: silent
  LoggerSlot& s = Slot();
  std::lock_guard lock(s.mutex);
  s.logger = std::move(logger);
}

bool SetupLogging(const std::string& level) {
  const auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") return false;
  auto logger = StderrLogger(lvl);
  SetLogger(logger);
  spdlog::set_default_logger(logger);
  return true;
}

std::string FormatSignificant(double value, int digits) {
  if (!(value > 0.0) || !std::isfinite(value)) return fmt::format("{}", value);
  const int integer_digits = static_cast<int>(std::floor(std::log10(value))) + 1;  // <= 0 below 1
  return fmt::format("{:.{}f}", value, std::max(0, digits - integer_digits));
}

}  // namespace formsim
