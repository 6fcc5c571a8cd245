// Writing a controller plug-in: a shared library built against the installed formsim package that a world
// names as `controller: {type: plugin, library: ./libmyctl.so, params: {...}}`. The library defines a
// class deriving from formsim::control::RobotController with a constructor
//     MyController(const formsim::control::RobotTask& task, const formsim::control::PluginParams& params)
// and registers it once with FORMSIM_REGISTER_CONTROLLER(MyController). formsim creates one instance per
// robot. A constructor that throws (e.g. std::invalid_argument for a bad parameter) is reported as an input
// error naming the world's key. docs/controllers.md has an example; examples/controllers/ a whole one.
#pragma once
#include <cstddef>
#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include "formsim/control/robot_controller.hpp"

// Bumped whenever RobotController, RobotTask, ControlInput, Message, Heard, Command or Figure change
// layout. 2: RobotTask gives the robot's path (path::ParallelPath, any path kind) and the reference motion
// instead of a CirclePath, and a Figure carries its Aggregate (Report() returned name-value pairs in 1).
// 3: RobotTask carries the map (obstacles, geom::Convex2 footprints in the world frame) and the robot's own
// footprint.
// 4: RobotController::OnTaskChange (a formation change during the run; the default returns false and formsim
// makes a new controller for the new task through formsim_create_controller).
#define FORMSIM_PLUGIN_ABI_VERSION 4

namespace formsim::control {
using PluginParams = std::map<std::string, double>;
}  // namespace formsim::control

extern "C" {
// The ABI version the plug-in was compiled with.
typedef int (*FormsimPluginAbiFn)();
// Creates robot task.id's controller, or returns nullptr and writes a message into `error`.
typedef formsim::control::RobotController* (*FormsimCreateControllerFn)(const formsim::control::RobotTask* task,
                                                                       const formsim::control::PluginParams* params,
                                                                       char* error, std::size_t error_size);
}

#define FORMSIM_REGISTER_CONTROLLER(Class)                                                                     \
  extern "C" int formsim_plugin_abi_version() { return FORMSIM_PLUGIN_ABI_VERSION; }                          \
  extern "C" formsim::control::RobotController* formsim_create_controller(                                     \
      const formsim::control::RobotTask* task, const formsim::control::PluginParams* params, char* error,      \
      std::size_t error_size) {                                                                                \
    try {                                                                                                      \
      return new Class(*task, *params);                                                                        \
    } catch (const std::exception& e) {                                                                        \
      std::snprintf(error, error_size, "%s", e.what());                                                        \
      return nullptr;                                                                                          \
    }                                                                                                          \
  }
