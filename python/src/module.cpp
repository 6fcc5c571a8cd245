// The _formsim extension module: formsim's simulation library as Python sees it (pybind11). The pure-Python
// package python/formsim wraps it (read_run, plots, the Controller base class); docs/python.md.
#include <pybind11/pybind11.h>

#include <string>

#include "bindings.hpp"
#include "formsim/core/logging.hpp"
#include "formsim/core/version.hpp"

namespace {

// formsim.set_log_level: the level of formsim's own log lines (stderr, "[level] text").
void SetLogLevel(const std::string& level) {
  static const char* const kLevels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};
  for (const char* l : kLevels)
    if (level == l) {
      formsim::Logger()->set_level(spdlog::level::from_str(level));
      return;
    }
  throw pybind11::value_error("log level '" + level + "': use trace, debug, info, warn, error, critical or off");
}

}  // namespace

PYBIND11_MODULE(_formsim, m) {
  namespace fp = formsim::python;
  m.doc() =
      "formsim's compiled core: load_world, Simulation, run and the controller interface types. "
      "Import the package `formsim`, not this module.";
  m.attr("__version__") = formsim::kVersion;
  fp::BindErrors(m);
  fp::BindTypes(m);
  fp::BindWorld(m);
  fp::BindSimulation(m);
  m.def("set_log_level", &SetLogLevel, pybind11::arg("level"),
        "Sets the level of formsim's own log lines on stderr ('[info] ...'): trace, debug, info (the default), "
        "warn, error, critical or off.");
}
