// formsim's logger: every library module (src/*, render/) logs through formsim::Logger(), never through
// spdlog's default logger, so that a program using formsim decides where its messages go. By default it
// writes "[level] text" lines to stderr at level info (never to the caller's stdout). SetLogger replaces
// it (e.g. with the caller's own spdlog logger, or one with a callback sink); SetLogger(nullptr) silences
// formsim. The formsim CLI calls SetupLogging for its --log-level flag.
#pragma once
#include <spdlog/logger.h>

#include <memory>
#include <string>

namespace formsim {

// The logger formsim's library code writes to (never null). Safe to call from any thread.
std::shared_ptr<spdlog::logger> Logger();
// Replaces it; nullptr installs a logger without sinks (formsim says nothing). Safe from any thread.
void SetLogger(std::shared_ptr<spdlog::logger> logger);

// The CLI's set-up: a stderr logger "[level] text" at `level` ("trace", "debug", "info", "warn",
// "error", "critical", "off"), installed as formsim's logger and as spdlog's default. Returns false for
// an unknown level name (and changes nothing).
bool SetupLogging(const std::string& level);

// `value` with `digits` significant digits in fixed notation, for log lines whose numbers span decades
// (a real-time factor of 1012, 92.3 or 0.471): no exponent, at least the integer part; 0, negative and
// non-finite values as fmt prints them.
std::string FormatSignificant(double value, int digits);

}  // namespace formsim
