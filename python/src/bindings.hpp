// The parts of the _formsim extension (python/formsim is the package around it): each Bind* adds one group
// of classes and functions to the module. docs/python.md is the user's view.
#pragma once
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "formsim/core/diagnostics.hpp"
#include "formsim/runner/world.hpp"

namespace formsim::python {

namespace py = pybind11;

// A validated world as Python holds it: the prepared world (shared with every Simulation built from it)
// and, for `controller.type: python`, the controller class the world file names, imported at load time.
struct PyWorld {
  std::shared_ptr<const runner::PreparedWorld> prepared;
  py::object controller_class;  // None unless type: python
};

void BindErrors(py::module_& m);      // formsim.InputError and its translation from formsim::InputError
void BindTypes(py::module_& m);       // Pose2, RobotTask, ControlInput, Message, Heard, Command, ...
void BindWorld(py::module_& m);       // World, load_world
void BindSimulation(py::module_& m);  // Simulation, run

// Raises formsim.InputError (a Python exception) holding every diagnostic of `e`.
[[noreturn]] void RaiseInputError(const InputError& e);

}  // namespace formsim::python
