#include "formsim/runner/plugin.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <stdexcept>

#include "formsim/control/plugin_api.hpp"

namespace formsim::runner {

void LoadPluginControllers(const scenario::Scenario& sc, ControllerSet& set) {
  const scenario::ControllerSpec& c = sc.controller;
  const SourceLocation& where = c.library_location;
  if (!std::filesystem::exists(c.library))
    throw InputError(where, "controller plug-in '" + c.library + "' does not exist");
  void* handle = dlopen(c.library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw InputError(where, "cannot load controller plug-in '" + c.library + "': " + (why ? why : "unknown error"));
  }
  set.library = std::shared_ptr<void>(handle, [](void* h) { dlclose(h); });
  auto abi = reinterpret_cast<FormsimPluginAbiFn>(dlsym(handle, "formsim_plugin_abi_version"));
  auto create = reinterpret_cast<FormsimCreateControllerFn>(dlsym(handle, "formsim_create_controller"));
  if (!abi || !create)
    throw InputError(where, "'" + c.library + "' is not a formsim controller plug-in: it lacks " +
                                (abi ? "formsim_create_controller" : "formsim_plugin_abi_version") +
                                " (register the class with FORMSIM_REGISTER_CONTROLLER)");
  if (abi() != FORMSIM_PLUGIN_ABI_VERSION)
    throw InputError(where, "controller plug-in '" + c.library + "' was built for plug-in ABI " + std::to_string(abi()) +
                                "; this formsim has ABI " + std::to_string(FORMSIM_PLUGIN_ABI_VERSION) + ": rebuild it");
  const control::PluginParams params(c.params.begin(), c.params.end());
  for (const control::RobotTask& t : set.tasks) {
    char error[512] = "";
    control::RobotController* ctl = create(&t, &params, error, sizeof error);
    if (!ctl)
      throw InputError(c.params.empty() ? c.type_location : c.params_location,
                       "controller plug-in '" + c.library + "' refused robot " + sc.robots[static_cast<std::size_t>(t.id)].name +
                           ": " + (error[0] ? error : "no reason given"));
    set.team.emplace_back(ctl);
  }
  // A controller that does not take a new task over (OnTaskChange) is made anew by the library.
  const std::string library = c.library;
  set.remake = [create, params, library](const control::RobotTask& t) -> std::unique_ptr<control::RobotController> {
    char error[512] = "";
    control::RobotController* ctl = create(&t, &params, error, sizeof error);
    if (!ctl)
      throw std::runtime_error("controller plug-in '" + library + "' refused robot " + std::to_string(t.id) +
                               "'s new task: " + (error[0] ? error : "no reason given"));
    return std::unique_ptr<control::RobotController>(ctl);
  };
}

}  // namespace formsim::runner
