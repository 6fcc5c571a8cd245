// Issue 22: events during a run (docs/events.md). The schedule lands on the first tick at or after `at`; a
// pose-fix outage given as events is the outages key byte for byte; faults act on the plant, the sensors and the
// radio and are never announced; a formation change is told through the controller interface at the next
// control tick (or the controller is made anew); every shipped controller re-converges to new separations and
// closes a gap; recovery is measured per event; the bytes do not depend on the thread count.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "formsim/control/nash_robot.hpp"
#include "formsim/control/reference.hpp"
#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/events.hpp"
#include "formsim/runner/run_writer.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim/runner/simulation.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
const std::string kUrdf = (fs::path(FORMSIM_SOURCE_DIR) / "models" / "formsim_diffbot.urdf").string();
constexpr double kDt = 1.0 / 240.0;
// The formation has settled again: every edge within the settle tolerance [m] (summary's own criterion).
constexpr double kToleranceM = kSettleToleranceM;

// The paper's three robots (r1 - r2 - r3, s^R = pi/6 on the 1 m base path). `plant` bullet or unicycle;
// `controller` extra keys (type ...); `extra` appended at the top level (events, comms, sensors).
std::string Paper(double duration, const std::string& plant, const std::string& extra, const std::string& controller = "") {
  std::ostringstream w;
  w << "name: ev\nseed: 1\nduration: " << duration << "\nplant: " << plant << "\nphysics: {dt: 0.004166666666666667}\n"
    << "formation:\n  omega_r: 1.5\n  base_radius: 1.0\n  edges:\n"
    << "    - {i: r1, j: r2, separation: 0.5235987755982988, weight: 100}\n"
    << "    - {i: r2, j: r3, separation: 0.5235987755982988, weight: 100}\n"
    << "controller: {period: 0.15, Q: 100, S: 1, arc_progress: omega, max_iter: 1000" << controller << "}\nrobots:\n"
    << "  - {name: r1, urdf: " << kUrdf << ", path_radius: 2.0, start: {angle: 0.15, distance: 2.4, heading_error: -0.35}}\n"
    << "  - {name: r2, urdf: " << kUrdf << ", path_radius: 1.0, start: {angle: 0.0, distance: 0.6, heading_error: 0.30}}\n"
    << "  - {name: r3, urdf: " << kUrdf << ", path_radius: 2.0, start: {angle: -1.0, distance: 1.6, heading_error: -0.25}}\n"
    << "output: {trace_rate: 60}\n" << extra;
  return w.str();
}

PreparedWorld PrepareText(const test_support::ScratchDir& dir, const std::string& text, const std::string& name = "world.yaml") {
  const std::string path = (dir.path() / name).string();
  WriteFileAtomically(path, text);
  return Prepare(path);
}

RunResult RunTo(const PreparedWorld& w, const fs::path& out, int threads = 1) {
  RunOptions opt;
  opt.out_dir = out.string();
  opt.threads = threads;
  RunResult r = Run(w, opt);
  EXPECT_EQ(r.summary.status, "complete");
  return r;
}

// trace.csv as rows of cells, by column name.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Col(const std::string& name) const {
    for (std::size_t c = 0; c < header.size(); ++c)
      if (header[c] == name) return static_cast<int>(c);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double At(std::size_t r, const std::string& name) const { return std::stod(rows[r][static_cast<std::size_t>(Col(name))]); }
};

Table ReadTable(const fs::path& file) {
  Table t;
  std::istringstream in(ReadFile(file.string()));
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (first) t.header = cells;
    else t.rows.push_back(cells);
    first = false;
  }
  return t;
}

// The table without one column (for comparing two runs that differ only in it).
std::string Without(const Table& t, const std::string& column) {
  const int skip = t.Col(column);
  std::string out;
  for (const auto& r : t.rows)
    for (std::size_t c = 0; c < r.size(); ++c)
      if (static_cast<int>(c) != skip) out += r[c] + (c + 1 < r.size() ? "," : "\n");
  return out;
}

TEST(EventTick, IsTheFirstTickAtOrAfterAt) {
  EXPECT_EQ(EventTick(0.0, kDt), 0);
  EXPECT_EQ(EventTick(20.0, kDt), 4800);
  EXPECT_EQ(EventTick(0.001, kDt), 1);
  for (long long k : {1LL, 7LL, 36LL, 4800LL, 123457LL}) {
    const double t = static_cast<double>(k) * kDt;  // what the clock shows at tick k
    EXPECT_EQ(EventTick(t, kDt), k);
    EXPECT_EQ(EventTick(std::nextafter(t, 1e9), kDt), k + 1);
  }
}

// A pose-fix outage for every robot as events (sensor_off / sensor_on at the outage's ends) gives the same
// trace, to the byte, as `sensors.fix.outages`, and the same fix counters: the events land on the same ticks.
TEST(Events, FixOutageEventsAreTheOutagesKeyByteForByte) {
  const test_support::ScratchDir tmp;
  const PreparedWorld key = PrepareText(tmp, Paper(5.0, "bullet", "sensors: {fix: {outages: [[1.5, 3.2]]}}\n"), "key.yaml");
  std::string events = "events:\n";
  for (const char* r : {"r1", "r2", "r3"})
    events += std::string("  - {at: 1.5, sensor_off: {robot: ") + r + ", sensor: fixes}}\n  - {at: 3.2, sensor_on: {robot: " + r +
              ", sensor: fixes}}\n";
  const PreparedWorld ev = PrepareText(tmp, Paper(5.0, "bullet", events), "ev.yaml");
  const RunResult a = RunTo(key, tmp.path() / "key");
  const RunResult b = RunTo(ev, tmp.path() / "ev");
  const Table ta = ReadTable(tmp.path() / "key" / "trace.csv"), tb = ReadTable(tmp.path() / "ev" / "trace.csv");
  EXPECT_TRUE(Without(ta, "faults") == Without(tb, "faults"));
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(a.summary.robots[i].pose_fixes->skipped_outage, b.summary.robots[i].pose_fixes->skipped_outage);
    EXPECT_EQ(a.summary.robots[i].pose_fixes->applied, b.summary.robots[i].pose_fixes->applied);
  }
  EXPECT_EQ(a.summary.robots[0].pose_fixes->skipped_outage, 17);  // 10 Hz over [1.5, 3.2): 1.5, 1.6, ..., 3.1 s
  // The trace marks the fault while it is in force: bit kFaultFixes from 1.5 s until 3.2 s.
  for (std::size_t r = 0; r < tb.rows.size(); ++r) {
    const double t = tb.At(r, "t");
    const bool off = t >= 1.5 - 1e-12 && t < 3.2 - 1e-12;
    EXPECT_EQ(static_cast<unsigned>(tb.At(r, "faults")), off ? unsigned(kFaultFixes) : 0u) << "t = " << t;
  }
}

// A controller for the tests of the interface: a proportional path follower on the base-path progress of
// its neighbours (as examples/controllers/proportional_follower.cpp), recording what it is told.
struct Told {
  std::vector<std::pair<double, control::RobotTask>> changes;  // (time of the next Begin, the new task)
  std::vector<double> begins;
};

class Recorder final : public control::RobotController {
 public:
  Recorder(const control::RobotTask& task, Told* told, bool take) : task_(task), told_(told), take_(take) {}
  bool Begin(const control::ControlInput& in, control::Message& out) override {
    told_->begins.push_back(in.t);
    if (pending_) {
      told_->changes.back().first = in.t;
      pending_ = false;
    }
    const control::ErrorState e = control::PathFollowingError(in.belief, task_.path, hint_);
    hint_ = e.hint;
    sigma_ = e.sigma;
    x_ = e.x;
    control::ReferenceSchedule(task_.path, task_.reference, sigma_, in.t, task_.period, std::span<control::StepReference>(&ref_, 1));
    gain_ = control::Gains(task_.path, task_.reference, sigma_, in.t, task_.period).speed;
    out.scalar = sigma_;
    return true;
  }
  control::RoundOutput Round(int, std::span<const control::Heard> heard, control::Message&) override {
    coupling_ = 0.0;
    for (std::size_t k = 0; k < heard.size(); ++k)
      if (heard[k].heard) coupling_ += sigma_ - heard[k].msg->scalar - task_.edges[k].separation;
    return {true, 0.0, false};
  }
  control::Command Decide() override {
    control::Command c;
    c.twist = {(ref_.v - coupling_ / gain_) * std::cos(x_(2)) + x_(0), ref_.omega + ref_.v * (2.0 * x_(1) + 2.0 * std::sin(x_(2)))};
    return c;
  }
  bool OnTaskChange(const control::RobotTask& task, const control::TaskChange& change) override {
    told_->changes.push_back({-1.0, task});
    pending_ = take_;
    EXPECT_TRUE(change.edges);
    if (take_) task_ = task;
    return take_;
  }

 private:
  control::RobotTask task_;
  Told* told_;
  bool take_;
  bool pending_ = false;
  double hint_ = std::nan(""), sigma_ = 0.0, coupling_ = 0.0, gain_ = 1.0;
  control::StepReference ref_;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
};

// Faults are never announced; a formation change is told at the first control tick at or after it, only to the
// robots whose edges changed, with their whole new task; a controller that does not take it over is made anew.
TEST(Events, AFormationChangeIsToldThroughTheInterfaceAndFaultsAreNot) {
  const test_support::ScratchDir tmp;
  const PreparedWorld w = PrepareText(tmp, Paper(3.0, "unicycle",
                                                 "events:\n  - {at: 0.5, robot_stop: {robot: r3}}\n"
                                                 "  - at: 1.01\n    formation: {separations: [{i: r1, j: r2, separation: 0.7}]}\n"));
  std::map<int, Told> told;
  int made = 0;
  Simulation sim(w, [&](const control::RobotTask& t) {
    ++made;
    return std::make_unique<Recorder>(t, &told[t.id], t.id != 1);  // r2 does not take a new task over
  });
  sim.Run();
  EXPECT_EQ(made, 4);  // three at the start, r2 again for its new task
  ASSERT_EQ(told[0].changes.size(), 1u);
  EXPECT_NEAR(told[0].changes[0].first, 1.05, 1e-9);  // the control tick after 1.01 s (T = 0.15 s)
  EXPECT_DOUBLE_EQ(told[0].changes[0].second.edges.at(0).separation, 0.7);
  ASSERT_EQ(told[1].changes.size(), 1u);
  EXPECT_DOUBLE_EQ(told[1].changes[0].second.edges.at(0).separation, -0.7);  // seen from r2: s^R_21 = -s^R_12
  EXPECT_TRUE(told[2].changes.empty());  // r3: its edge (r2 - r3) did not change; its stop is not announced
  // r3's controller stopped at 0.5 s: no Begin after it, and the robot is at rest and marked.
  EXPECT_LT(told[2].begins.back(), 0.5);
  EXPECT_TRUE(sim.state().robots[2].stopped);
  EXPECT_EQ(sim.state().robots[2].faults, unsigned(kFaultStopped));
  EXPECT_DOUBLE_EQ(sim.state().robots[2].truth.twist.v, 0.0);
  ASSERT_EQ(sim.state().events.size(), 2u);
  EXPECT_EQ(sim.state().events[1].tick, EventTick(1.01, kDt));
}

// The radio's faults: a robot's links down drop every message to and from it (counted), others not; up again,
// messages flow; nobody is told. Loss changes from its time on.
TEST(Events, RadioEventsActOnTheLinks) {
  const test_support::ScratchDir tmp;
  const PreparedWorld w = PrepareText(tmp, Paper(4.0, "unicycle", "comms: {}\nevents:\n  - {at: 1.0, link_down: {robot: r2}}\n"
                                                                  "  - {at: 2.0, link_up: {robot: r2}}\n"
                                                                  "  - {at: 3.0, comms: {loss: 1.0}}\n"));
  const RunResult r = RunTo(w, tmp.path() / "radio");
  ASSERT_TRUE(r.summary.controller && r.summary.controller->links);
  const Json s = Json::parse(ReadFile((tmp.path() / "radio" / "summary.json").string()));
  long long down = 0;
  for (const auto& l : s["links"]) {
    const long long sent = l["sent"], delivered = l["delivered"], dropped = l["dropped"], dd = l["dropped_down"];
    EXPECT_EQ(delivered + dropped, sent) << l;  // nothing in flight at the end (latency 0)
    EXPECT_GT(dd, 0) << l;                      // both links of the chain touch r2
    EXPECT_GT(dropped - dd, 0) << l;            // from 3 s every message is lost
    EXPECT_GT(delivered, 0) << l;
    down += dd;
  }
  EXPECT_EQ(s["links"].size(), 4u);
  // 1 s of Nash rounds on every link touching r2 (its two neighbours, both directions).
  EXPECT_GT(down, 4 * 6);
}

// The drive faults in Bullet: motor_off leaves no torque on the robot's wheels, wheel_stuck holds a wheel at 0,
// wheel_limit caps the wheel speeds (and the commands are counted as saturated).
TEST(Events, DriveFaultsActOnTheWheels) {
  const test_support::ScratchDir tmp;
  const PreparedWorld w = PrepareText(tmp, Paper(3.0, "bullet", "events:\n  - {at: 1.0, motor_off: {robot: r1}}\n"
                                                                "  - {at: 1.0, wheel_stuck: {robot: r2, side: left}}\n"
                                                                "  - {at: 1.0, wheel_limit: {robot: r3, max_speed: 20}}\n"));
  const RunResult r = RunTo(w, tmp.path() / "drive");
  const Table t = ReadTable(tmp.path() / "drive" / "trace.csv");
  const Json run = Json::parse(ReadFile((tmp.path() / "drive" / "run.json").string()));
  const int left2 = run["robots"][1]["wheels"][0]["side"] == "left" ? 0 : 1;
  constexpr double kStuckRadps = 0.05;   // a held wheel: the solver's residual speed (measured < 1e-3 rad/s)
  constexpr double kLimitMarginRadps = 0.5;  // the motor reaches its target from below; Bullet overshoots a little
  bool saw_after = false;
  for (std::size_t row = 0; row < t.rows.size(); ++row) {
    const double time = t.At(row, "t");
    const int robot = static_cast<int>(t.At(row, "robot"));
    if (time < 1.2) continue;
    saw_after = true;
    if (robot == 0) {
      EXPECT_EQ(t.At(row, "w0_torque"), 0.0);  // no motor rows: nothing applied
      EXPECT_EQ(t.At(row, "w1_torque"), 0.0);
      EXPECT_EQ(static_cast<unsigned>(t.At(row, "faults")), unsigned(kFaultMotorOff));
    } else if (robot == 1) {
      EXPECT_LT(std::abs(t.At(row, "w" + std::to_string(left2) + "_speed")), kStuckRadps) << time;
    } else {
      EXPECT_LE(std::abs(t.At(row, "w0_speed")), 20.0 + kLimitMarginRadps);
      EXPECT_LE(std::abs(t.At(row, "w1_speed")), 20.0 + kLimitMarginRadps);
    }
  }
  EXPECT_TRUE(saw_after);
  EXPECT_GT(r.summary.robots[2].saturated_ticks, 0);  // the 2 m circle needs 64.5 rad/s on the outer wheel
}

// Every shipped controller takes a change of separations over and re-converges to the new ones (the paper's
// ideal unicycle, the r1 - r2 separation from pi/6 to pi/4 at 40 s, once every controller has converged); the recovery is measured for the event.
TEST(Events, EveryShippedControllerReconvergesToNewSeparations) {
  const test_support::ScratchDir tmp;
  const std::string events = "events:\n  - at: 40.0\n    name: wider\n"
                             "    formation: {separations: [{i: r1, j: r2, separation: 0.7853981633974483}]}\n";
  for (const std::string type : {"nash_dmpc", "centralized_mpc", "consensus", "leader_follower"}) {
    SCOPED_TRACE(type);
    const PreparedWorld w = PrepareText(tmp, Paper(100.0, "unicycle", events, ", type: " + type), type + ".yaml");
    const RunResult r = RunTo(w, tmp.path() / type);
    const RunSummary& s = r.summary;
    ASSERT_EQ(s.events.size(), 1u);
    const EventSummary& e = s.events[0];
    EXPECT_TRUE(e.applied);
    EXPECT_FALSE(e.fault);
    EXPECT_NEAR(e.t, 40.0, kDt);
    ASSERT_TRUE(e.recovery);
    EXPECT_LT(e.recovery->error_before, kToleranceM);                      // converged before the change
    EXPECT_NEAR(e.recovery->peak, 0.7853981633974483 - 0.5235987755982988, 0.01);  // the jump of the desired value
    ASSERT_TRUE(e.recovery->settle_time) << "never re-converged";
    EXPECT_LT(*e.recovery->settle_time, 30.0);
    EXPECT_EQ(r.judgement.verdict, "converged");
    EXPECT_NEAR(s.edges[0].desired, 0.7853981633974483, 1e-15);
    EXPECT_LT(s.edges[0].error.max_window, kToleranceM);
    ASSERT_EQ(s.phases.size(), 2u);
    EXPECT_EQ(s.phases[0].verdict, Verdict::kConverged);
    EXPECT_EQ(s.phases[1].verdict, Verdict::kConverged);
    ASSERT_TRUE(s.final_phase_from);
    EXPECT_NEAR(*s.final_phase_from, 40.0, kDt);
  }
}

// Edges removed and added, a robot leaving: the six-robot ring loses r4 (its controller stops at 12 s) and
// closes the gap at 13 s; the five re-converge under the Nash DMPC, and the summary reports the edges removed
// (not judged) and added, and the run as converged after the change.
TEST(Events, TheRingClosesTheGapOfARobotThatLeft) {
  const test_support::ScratchDir tmp;
  std::ostringstream w;
  w << "name: ring\nseed: 6\nduration: 40\nplant: unicycle\nformation:\n  omega_r: 1.0\n  base_radius: 2.0\n  edges:\n";
  for (int k = 1; k <= 5; ++k) w << "    - {i: r" << k << ", j: r" << k + 1 << ", separation: 1.0471975511965976, weight: 100}\n";
  w << "    - {i: r6, j: r1, separation: -5.235987755982989, weight: 100}\n"
    << "controller: {period: 0.15, Q: 100, S: 1, arc_progress: speed}\nrobots:\n";
  const double radius[] = {1, 2, 3, 3, 2, 1}, angle[] = {1.2, 0.85, 0.2, -0.3, -0.7, -1.4};
  for (int k = 0; k < 6; ++k)
    w << "  - {name: r" << k + 1 << ", urdf: " << kUrdf << ", path_radius: " << radius[k] << ", start: {angle: " << angle[k]
      << ", distance: " << radius[k] << ", heading_error: 0.1}}\n";
  w << "output: {trace_rate: 30}\nevents:\n  - {at: 12, robot_stop: {robot: r4}}\n  - at: 13\n    name: close_gap\n    formation:\n"
    << "      leave: [r4]\n      add_edges: [{i: r3, j: r5, separation: 1.0471975511965976, weight: 100}]\n"
    << "      separations: [{i: r6, j: r1, separation: -4.1887902047863905}]\n";
  const RunResult r = RunTo(PrepareText(tmp, w.str()), tmp.path() / "ring");
  const RunSummary& s = r.summary;
  ASSERT_EQ(s.edges.size(), 7u);  // six of the world, r3 - r5 added
  EXPECT_FALSE(s.edges[2].active);  // r3 - r4
  EXPECT_FALSE(s.edges[3].active);  // r4 - r5
  EXPECT_NEAR(*s.edges[2].removed_at, 13.0, kDt);
  EXPECT_TRUE(s.edges[6].active);
  EXPECT_NEAR(*s.edges[6].added_at, 13.0, kDt);
  EXPECT_EQ(r.judgement.verdict, "converged");
  ASSERT_TRUE(s.verdict);
  EXPECT_EQ(s.verdict->edges, 5u);
  ASSERT_TRUE(s.events[1].recovery && s.events[1].recovery->settle_time);
  EXPECT_GT(s.events[1].recovery->peak, 0.5);  // r5 and r6 move up 30 degrees (1.05 m of base path)
  EXPECT_LT(*s.events[1].recovery->settle_time, 20.0);
  EXPECT_FALSE(s.events[0].recovery->settle_time);  // 1 s between the stop and the change: no settling
  // The expectation metric over the named event, and over every event (the stop's phase never settles).
  std::vector<scenario::Expectation> expect(2);
  expect[0] = {"recovery_time_max", 20.0, "", "close_gap", {}};
  expect[1] = {"recovery_time_max", 20.0, "", "", {}};
  const RunJudgement j = Judge(s, expect);
  EXPECT_TRUE(j.expectations[0].passed) << j.expectations[0].message;
  EXPECT_FALSE(j.expectations[1].passed);
  EXPECT_NE(j.expectations[1].message.find("event robot_stop r4 at 12 s never settles"), std::string::npos) << j.expectations[1].message;
}

// With faults, a radio, and a formation change the bytes do not depend on the thread count.
TEST(Events, SameBytesForOneAndTwoThreads) {
  const test_support::ScratchDir tmp;
  const PreparedWorld w = PrepareText(tmp, Paper(2.5, "bullet", "comms: {latency: 0.004}\nevents:\n"
                                                                "  - {at: 0.6, link_down: {i: r1, j: r2}}\n"
                                                                "  - {at: 0.9, motor_off: {robot: r3, side: right}}\n"
                                                                "  - {at: 1.0, sensor_off: {robot: r1, sensor: gyro}}\n"
                                                                "  - {at: 1.2, comms: {latency: 0.0125}}\n"
                                                                "  - at: 1.3\n    formation: {separations: [{i: r1, j: r2, separation: 0.6}]}\n"));
  RunTo(w, tmp.path() / "t1", 1);
  RunTo(w, tmp.path() / "t2", 2);
  for (const char* f : {"trace.csv", "formation.csv", "summary.json"}) {
    std::string a = ReadFile((tmp.path() / "t1" / f).string()), b = ReadFile((tmp.path() / "t2" / f).string());
    if (std::string(f) == "summary.json") {  // less the machine's timings
      Json ja = Json::parse(a), jb = Json::parse(b);
      for (Json* j : {&ja, &jb}) {
        j->erase("real_time_factor");
        (*j)["controller"].erase("time_per_step_us");
        (*j)["controller"].erase("time_per_step_mean_us");
      }
      a = ja.dump();
      b = jb.dump();
    }
    EXPECT_TRUE(a == b) << f;
  }
}

}  // namespace
}  // namespace formsim::runner
