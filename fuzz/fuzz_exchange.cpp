// libFuzzer harness: the controller boundary (runner/controller_guard.hpp). The input is what a team of three
// controllers returns - MaxRounds, every message (size, scalar, values, NaN/Inf bit patterns), every round's
// flags, every command (its kind and numbers) and exceptions of any type - fed through the exchange in
// process or over the radio (the first byte picks; loss 0 or 0.5, latency 0 or one hop) on the paper's
// three robots on the kinematic plant for 0.9 s (6 control steps). What is accepted:
//   - a run that fails must fail as formsim says it fails: a controller failure or the kinematic plant's
//     health failure, its message naming the robot ("robot 'r2'"), the control step or tick, and the time;
//   - a run that completes (or stops at its end) must hold nothing non-finite or out of range (the result
//     oracle): every robot's true pose, belief and executed command finite, positions within the world's
//     coordinate range x the health margin;
// anything else - a crash, an internal error (the comms' plan_size assertion), a sanitizer report, an
// exception leaving Simulation::Step - is a finding.
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "formsim/core/logging.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim/scenario/ranges.hpp"
#include "formsim/sim/health.hpp"

namespace {

using namespace formsim;

// The bytes of one input, read in order; past the end every read gives 0 (a well-behaved controller).
class Bytes {
 public:
  Bytes(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  std::uint8_t U8() { return k_ < n_ ? d_[k_++] : 0; }
  double Number() {
    switch (U8() % 8) {
      case 0: return 0.0;
      case 1: return std::numeric_limits<double>::quiet_NaN();
      case 2: return std::numeric_limits<double>::infinity();
      case 3: return -std::numeric_limits<double>::infinity();
      case 4: return 1e308;
      case 5: return static_cast<double>(static_cast<std::int8_t>(U8())) / 16.0;
      default: {  // any bit pattern
        std::uint64_t bits = 0;
        for (int b = 0; b < 8; ++b) bits = bits << 8 | U8();
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
      }
    }
  }

 private:
  const std::uint8_t* d_;
  std::size_t n_, k_ = 0;
};

struct NotAStdException {};

// Does whatever the bytes say, once in a while (most calls behave, so runs get past the first step).
class FuzzController final : public control::RobotController {
 public:
  explicit FuzzController(Bytes& b) : b_(b) { max_rounds_ = b_.U8() % 17 == 16 ? static_cast<int>(b_.U8()) - 8 : 1 + b_.U8() % 4; }
  int MaxRounds() const override { return max_rounds_; }
  bool Begin(const control::ControlInput&, control::Message& out) override {
    MaybeThrow();
    Fill(out);
    return b_.U8() % 4 != 0;
  }
  control::RoundOutput Round(int, std::span<const control::Heard> heard, control::Message& out) override {
    for (const control::Heard& h : heard)  // what was heard must be what the contract lets through
      if (h.heard && h.msg && (h.msg->size < 0 || h.msg->size > control::kMaxMessageValues)) {
        std::fprintf(stderr, "fuzz: a message of size %d was delivered\n", h.msg->size);
        std::abort();
      }
    MaybeThrow();
    Fill(out);
    const std::uint8_t f = b_.U8();
    return {.converged = (f & 1) != 0, .change = b_.Number(), .send = (f & 2) != 0};
  }
  control::Command Decide() override {
    MaybeThrow();
    control::Command c;
    const std::uint8_t k = b_.U8();
    c.kind = k % 16 == 15 ? static_cast<control::Command::Kind>(k) : k % 2 ? control::Command::Kind::kWheelSpeeds
                                                                          : control::Command::Kind::kTwist;
    if (b_.U8() % 4 == 0) {
      c.twist = {b_.Number(), b_.Number()};
      c.left = b_.Number();
      c.right = b_.Number();
    }
    return c;
  }

 private:
  void MaybeThrow() {
    switch (b_.U8() % 32) {
      case 30: throw std::runtime_error("fuzz");
      case 31: throw NotAStdException{};
      default: return;
    }
  }
  void Fill(control::Message& m) {
    m = control::Message{};
    if (b_.U8() % 4 != 0) return;  // most messages: empty and valid
    const std::uint8_t s = b_.U8();
    m.size = s % 8 == 7 ? static_cast<int>(static_cast<std::int8_t>(b_.U8())) : s % (control::kMaxMessageValues + 1);
    m.scalar = b_.Number();
    for (int k = 0; k < control::kMaxMessageValues; ++k) m.values[static_cast<std::size_t>(k)] = k < 3 ? b_.Number() : 0.0;
  }
  Bytes& b_;
  int max_rounds_ = 1;
};

const runner::PreparedWorld& World(int variant) {
  static const auto make = [](const char* comms) {
    std::vector<scenario::Override> o{{"duration", "0.9", {"fuzz", 0, 0, ""}}};
    if (comms) o.push_back({"comms", comms, {"fuzz", 0, 0, ""}});
    return std::make_unique<runner::PreparedWorld>(
        runner::Prepare(std::string(FORMSIM_SOURCE_DIR) + "/worlds/paper_three_robots_kinematic.yaml", o));
  };
  static const std::unique_ptr<runner::PreparedWorld> worlds[] = {
      make(nullptr), make("{latency: 0, loss: 0}"), make("{latency: 0, loss: 0.5}"),
      make("{latency: 0.0041666666666666667, loss: 0}")};
  return *worlds[variant % 4];
}

void Finding(const std::string& what) {
  std::fprintf(stderr, "fuzz: %s\n", what.c_str());
  std::abort();
}

bool Finite(const Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw); }

// The result oracle: what a run that did not fail may hold.
void CheckState(const runner::Simulation& sim) {
  const double max_xy = sim::kHealthMargin * scenario::kMaxCoordinateM;
  for (std::size_t i = 0; i < sim.state().robots.size(); ++i) {
    const runner::RobotSimState& r = sim.state().robots[i];
    if (!Finite(r.truth.pose) || !Finite(r.belief) || !std::isfinite(r.drive_command.v) || !std::isfinite(r.drive_command.omega))
      Finding("robot " + std::to_string(i) + ": a non-finite value in a run that did not fail");
    if (std::abs(r.truth.pose.x) > max_xy || std::abs(r.truth.pose.y) > max_xy)
      Finding("robot " + std::to_string(i) + ": beyond the coordinate range in a run that did not fail");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  formsim::SetLogger(nullptr);
  spdlog::set_level(spdlog::level::off);
  Bytes bytes(data, size);
  const runner::PreparedWorld& world = World(bytes.U8());
  runner::Simulation sim(world, [&bytes](const control::RobotTask&) { return std::make_unique<FuzzController>(bytes); },
                         "fuzz");
  try {
    while (!sim.Done() && !sim.failed()) sim.Step();
  } catch (const std::exception& e) {
    Finding(std::string("an exception left Simulation::Step: ") + e.what());
  }
  if (sim.failed()) {
    const std::string& f = sim.failure();
    const bool known = f.rfind("controller failure: robot '", 0) == 0 || f.rfind("kinematic plant failure: robot '", 0) == 0;
    if (!known || f.find(" (t = ") == std::string::npos) Finding("a failure that does not name robot and time: " + f);
    return 0;
  }
  CheckState(sim);
  return 0;
}
