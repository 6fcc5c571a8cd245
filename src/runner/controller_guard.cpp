// The controller boundary's checks (controller_guard.hpp).
#include "formsim/runner/controller_guard.hpp"

#include <cxxabi.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <typeinfo>
#include <utility>

namespace formsim::runner {
namespace {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string Demangle(const char* name) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> d(abi::__cxa_demangle(name, nullptr, nullptr, &status), std::free);
  return status == 0 && d ? std::string(d.get()) : std::string(name);
}

}  // namespace

std::optional<std::string> CheckMessage(const control::Message& m) {
  if (m.size < 0 || m.size > control::kMaxMessageValues)
    return "its message has size " + std::to_string(m.size) + ", outside 0.." + std::to_string(control::kMaxMessageValues);
  if (!std::isfinite(m.scalar)) return "its message's scalar is " + Number(m.scalar);
  for (int k = 0; k < m.size; ++k)
    if (!std::isfinite(m.values[static_cast<std::size_t>(k)]))
      return "its message's values[" + std::to_string(k) + "] is " + Number(m.values[static_cast<std::size_t>(k)]);
  return std::nullopt;
}

std::optional<std::string> CheckCommand(const control::Command& c) {
  using K = control::Command::Kind;
  if (c.kind == K::kTwist) {
    if (!std::isfinite(c.twist.v)) return "its command's v is " + Number(c.twist.v);
    if (!std::isfinite(c.twist.omega)) return "its command's omega is " + Number(c.twist.omega);
    return std::nullopt;
  }
  if (c.kind == K::kWheelSpeeds) {
    if (!std::isfinite(c.left)) return "its command's left wheel speed is " + Number(c.left);
    if (!std::isfinite(c.right)) return "its command's right wheel speed is " + Number(c.right);
    return std::nullopt;
  }
  return "its command has kind " + std::to_string(static_cast<int>(c.kind)) +
         ", which is neither kTwist (0) nor kWheelSpeeds (1)";
}

std::string DescribeCurrentException() {
  try {
    throw;
  } catch (const std::exception& e) {
    const std::string type = Demangle(typeid(e).name());
    // A Python controller's exception: pybind11 carries "Type: message" in what().
    if (type == "pybind11::error_already_set") return std::string("raised ") + e.what();
    // The Python adapter's own refusals (a return value of the wrong kind) become these Python exceptions.
    static const std::pair<const char*, const char*> kPython[] = {
        {"pybind11::type_error", "TypeError"}, {"pybind11::value_error", "ValueError"}, {"pybind11::index_error", "IndexError"},
        {"pybind11::key_error", "KeyError"},   {"pybind11::cast_error", "RuntimeError"}};
    for (const auto& [cpp, py] : kPython)
      if (type == cpp) return std::string("raised ") + py + ": " + e.what();
    return "threw " + type + ": " + e.what();
  } catch (...) {
    const std::type_info* t = abi::__cxa_current_exception_type();
    return "threw an exception that is not a std::exception" + (t ? " (" + Demangle(t->name()) + ")" : std::string());
  }
}

std::optional<ControllerFault> GuardTeamStep(control::TeamController& c, std::span<const control::ControlInput> in,
                                             std::span<control::Command> out) {
  const std::int64_t step = in.empty() ? 0 : in.front().step;
  const double t = in.empty() ? 0.0 : in.front().t;
  std::optional<ControllerFault> fault;
  GuardCall(fault, 0, step, t, "Step", 0, [&]() -> std::optional<std::string> {
    c.Step(in, out);
    for (std::size_t i = 0; i < out.size(); ++i)
      if (std::optional<std::string> bad = CheckCommand(out[i])) {
        fault = ControllerFault{i, true, true, step, t, "Step", std::move(*bad), nullptr};
        return std::nullopt;
      }
    return std::nullopt;
  });
  if (fault) {
    fault->team = true;
    if (fault->exception) fault->robot_known = false;
  }
  return fault;
}

control::Figures GuardReport(const control::RobotController& c, std::size_t robot, std::int64_t steps, double t,
                             const std::string& robot_name) {
  std::optional<ControllerFault> fault;
  control::Figures f;
  GuardCall(fault, robot, steps, t, "Report", 0, [&]() -> std::optional<std::string> {
    f = c.Report();
    return std::nullopt;
  });
  if (fault) throw ControllerError(FormatFault(*fault, robot_name), fault->exception);
  return f;
}

control::Figures GuardReport(const control::TeamController& c, std::int64_t steps, double t) {
  std::optional<ControllerFault> fault;
  control::Figures f;
  GuardCall(fault, 0, steps, t, "Report", 0, [&]() -> std::optional<std::string> {
    f = c.Report();
    return std::nullopt;
  });
  if (fault) {
    fault->team = true;
    fault->robot_known = false;
    throw ControllerError(FormatFault(*fault, ""), fault->exception);
  }
  return f;
}

std::string FormatFault(const ControllerFault& f, const std::string& robot_name) {
  const std::string robot = "robot '" + robot_name + "'";
  const std::string who = !f.team ? robot : f.robot_known ? "the team controller, " + robot : "the team controller";
  return "controller failure: " + who + " at control step " + std::to_string(f.step) + " (t = " + Number(f.t) + " s), in " +
         f.callback + ": " + f.what + " (docs/controllers.md, 'The contract')";
}

}  // namespace formsim::runner
