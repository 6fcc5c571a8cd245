// A controller written in Python as a control::RobotController: PyController calls the Python object's
// max_rounds(), begin(), round(), decide() and report() (formsim.Controller documents them), converting
// every value both ways. Each call takes the GIL (the simulation steps with it released). A Python
// exception inside a call leaves as py::error_already_set through Simulation::Step to the caller in Python,
// which gets the original exception and traceback; the simulation is then marked stopped.
#pragma once
#include <pybind11/pybind11.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "formsim/control/robot_controller.hpp"
#include "formsim/runner/simulation.hpp"

namespace formsim::python {

namespace py = pybind11;

// control::Heard as Python gets it: the message copied (Heard::msg is valid only during the call).
struct HeardCopy {
  RobotId from = -1;
  bool heard = false, fresh = false;
  std::int64_t step = -1;
  int round = 0;
  std::optional<control::Message> msg;
};

// control::RoundOutput as Python returns it: the message to send (None = send nothing) inside.
struct RoundResult {
  bool converged = true;
  double change = 0.0;
  py::object message = py::none();
};

control::Message MakeMessage(double scalar, py::iterable values);
py::tuple MessageValues(const control::Message& msg);
// Throws ValueError for more than kMaxMessageValues values or a value that is not a number.
void SetMessageValues(control::Message& msg, py::iterable values);

class PyController final : public control::RobotController {
 public:
  // `obj`: the Python controller (for robot `task.id`). Reads max_rounds() once.
  PyController(py::object obj, const control::RobotTask& task);
  ~PyController() override;

  int MaxRounds() const override { return max_rounds_; }
  bool Begin(const control::ControlInput& in, control::Message& out) override;
  control::RoundOutput Round(int r, std::span<const control::Heard> heard, control::Message& out) override;
  control::Command Decide() override;
  control::Figures Report() const override;
  // on_task_change(task, change) if the object has it: True = taken over; False (or no such method) and the
  // simulation makes the robot's controller anew from the factory.
  bool OnTaskChange(const control::RobotTask& task, const control::TaskChange& change) override;

 private:
  py::object obj_, begin_, round_, decide_;
  int max_rounds_ = 1;
  RobotId id_;
};

// The factory a Simulation calls per robot: `make(task, params)` returns the robot's Python controller
// (a formsim.Controller subclass, or any object with its methods). With `instances` (a sequence, one per
// robot) the instances are used instead and each gets its `task` and `params` attributes set.
runner::Simulation::ControllerFactory PythonFactory(py::object make, py::dict params);

}  // namespace formsim::python
