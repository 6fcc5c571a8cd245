// The run-time boundary between formsim and a controller (docs/controllers.md, "The contract"): every call
// into a controller - shipped, plug-in, a program's factory or Python - is checked where it returns.
// A call that throws (anything: a std::exception or not), a message whose size is outside
// 0..kMaxMessageValues or that holds NaN/Inf, a command of an unknown kind or with NaN/Inf in it, and a
// MaxRounds() below 1 end the run as a runtime failure (Simulation::failed(), run.json "failed", exit 1)
// whose message names the robot, the control step, the time and the callback. A finite command beyond the
// drive's limits is not a fault: the drive saturates it (physics plant) as documented.
#pragma once
#include <cstdint>
#include <exception>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "formsim/control/robot_controller.hpp"

namespace formsim::runner {

// Where a controller call went wrong and how.
struct ControllerFault {
  std::size_t robot = 0;     // robot index (a team controller: the robot whose command was bad, else 0)
  bool team = false;         // a TeamController's call
  bool robot_known = true;   // false: a team controller's exception (no one robot)
  std::int64_t step = 0;     // control step
  double t = 0.0;            // [s]
  std::string callback;      // "Begin", "Round 3", "Decide", "MaxRounds", "Step", "Report"
  std::string what;          // what was wrong
  std::exception_ptr exception;  // what it threw, if it threw (the Python package re-raises it)
};

// What is wrong with a message a controller wrote, or nullopt.
std::optional<std::string> CheckMessage(const control::Message& m);
// What is wrong with a command a controller returned, or nullopt.
std::optional<std::string> CheckCommand(const control::Command& c);
// Inside a catch block: "threw std::runtime_error: <what()>", "threw an exception that is not a
// std::exception (int)", "raised ValueError: ..." (a Python controller's).
std::string DescribeCurrentException();

// Runs `f` (which returns std::optional<std::string>: what is wrong with the call's outputs) and turns a
// complaint or any exception into `fault`. `callback` and `round` (> 0 for "Round r") name the call.
template <class F>
void GuardCall(std::optional<ControllerFault>& fault, std::size_t robot, std::int64_t step, double t,
               const char* callback, int round, F&& f) {
  auto make = [&](std::string what, std::exception_ptr e) {
    fault = ControllerFault{robot, false, true, step, t,
                            round > 0 ? std::string(callback) + " " + std::to_string(round) : std::string(callback),
                            std::move(what), std::move(e)};
  };
  try {
    if (std::optional<std::string> bad = f()) make(std::move(*bad), nullptr);
  } catch (...) {
    make(DescribeCurrentException(), std::current_exception());
  }
}

// A controller's exception outside the stepping loop (Report, at the end of the run) with FormatFault's message;
// `original` is what the controller threw (the Python package raises a Python controller's own again).
class ControllerError : public std::runtime_error {
 public:
  ControllerError(const std::string& message, std::exception_ptr original)
      : std::runtime_error(message), original_(std::move(original)) {}
  const std::exception_ptr& original() const { return original_; }

 private:
  std::exception_ptr original_;
};

// A team controller's step (every robot's input in, every command out), checked like a robot's Decide.
std::optional<ControllerFault> GuardTeamStep(control::TeamController& c, std::span<const control::ControlInput> in,
                                             std::span<control::Command> out);
// Report() at the end of the run; an exception from it becomes a std::runtime_error with FormatFault's
// message (callback "Report"; `steps` control steps had ended, at time `t`): a ControllerError.
control::Figures GuardReport(const control::RobotController& c, std::size_t robot, std::int64_t steps, double t,
                             const std::string& robot_name);
control::Figures GuardReport(const control::TeamController& c, std::int64_t steps, double t);

// The run's error message: "controller failure: robot 'r1' at control step 12 (t = 1.8 s), in Round 3:
// its message has size 17, outside 0..16".
std::string FormatFault(const ControllerFault& f, const std::string& robot_name);

}  // namespace formsim::runner
