// A controller that keeps the contract (docs/controllers.md, "The contract") until it breaks it on purpose:
// on control step `step` robot `robot` does `fault` (one of Fault) in Begin, Round or Decide; every other
// call sends a valid message and returns a zero twist. Used by the boundary tests as a program's factory
// controller (tests/integration/test_controller_boundary.cpp) and as a plug-in (faulty_plugin.cpp).
#pragma once
#include <chrono>
#include <cstdlib>
#include <limits>
#include <thread>
#include <stdexcept>
#include <string>

#include "formsim/control/robot_controller.hpp"

namespace formsim::test_support {

enum class Fault {
  kNone = 0,
  kBeginSize17,       // Begin: a message of size 17
  kBeginSizeNegative, // Begin: size -1
  kRoundValueNaN,     // Round: values[0] NaN
  kRoundScalarInf,    // Round: scalar +Inf
  kRoundSize17,       // Round: size 17
  kDecideNaN,         // Decide: v NaN
  kDecideInf,         // Decide: omega +Inf
  kDecideWheelNaN,    // Decide: wheel speeds, left NaN
  kDecideBadKind,     // Decide: kind 7
  kDecideHuge,        // Decide: v = omega = 1e308 (finite: saturated by the drive, not a fault)
  kThrowInt,          // Round: throw 42
  kThrowStd,          // Decide: throw std::runtime_error
  kMaxRoundsZero,     // MaxRounds() == 0
  kReportThrows,      // Report: throw std::logic_error
  kCrash,             // Decide: abort() (a crash: the process dies, run.json is left "running")
  kSlow,              // Decide: takes 0.3 s on every step (a run to kill or interrupt)
  kCount
};

class FaultyController final : public control::RobotController {
 public:
  FaultyController(const control::RobotTask& task, Fault fault, int robot, long long step)
      : fault_(task.id == robot ? fault : Fault::kNone), step_(step) {}
  int MaxRounds() const override { return fault_ == Fault::kMaxRoundsZero ? 0 : 2; }
  bool Begin(const control::ControlInput& in, control::Message& out) override {
    now_ = in.step == step_;
    out = Valid();
    if (Now(Fault::kBeginSize17)) out.size = 17;
    if (Now(Fault::kBeginSizeNegative)) out.size = -1;
    return true;
  }
  control::RoundOutput Round(int r, std::span<const control::Heard>, control::Message& out) override {
    out = Valid();
    if (Now(Fault::kRoundValueNaN)) out.values[0] = std::numeric_limits<double>::quiet_NaN();
    if (Now(Fault::kRoundScalarInf)) out.scalar = std::numeric_limits<double>::infinity();
    if (Now(Fault::kRoundSize17)) out.size = 17;
    if (Now(Fault::kThrowInt)) throw 42;
    return {.converged = r >= 2, .change = 0.0, .send = true};
  }
  control::Command Decide() override {
    control::Command c;
    if (Now(Fault::kDecideNaN)) c.twist.v = std::numeric_limits<double>::quiet_NaN();
    if (Now(Fault::kDecideInf)) c.twist.omega = std::numeric_limits<double>::infinity();
    if (Now(Fault::kDecideWheelNaN)) {
      c.kind = control::Command::Kind::kWheelSpeeds;
      c.left = std::numeric_limits<double>::quiet_NaN();
    }
    if (Now(Fault::kDecideBadKind)) c.kind = static_cast<control::Command::Kind>(7);
    if (fault_ == Fault::kDecideHuge && now_) c.twist = {1e308, 1e308};
    if (Now(Fault::kThrowStd)) throw std::runtime_error("the controller's own error");
    if (Now(Fault::kCrash)) std::abort();
    if (fault_ == Fault::kSlow) std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return c;
  }
  control::Figures Report() const override {
    if (fault_ == Fault::kReportThrows) throw std::logic_error("no figures today");
    return {};
  }

 private:
  bool Now(Fault f) const { return fault_ == f && now_; }
  static control::Message Valid() {
    control::Message m;
    m.scalar = 1.0;
    m.size = 2;
    m.values[0] = 0.5;
    m.values[1] = -0.5;
    return m;
  }
  Fault fault_;
  long long step_;
  bool now_ = false;
};

}  // namespace formsim::test_support
