// The world's `events:` list parsed into typed values (events.hpp): every action, file order kept, the
// formation graph after each change in time order, the warnings and the errors with their places.
#include <gtest/gtest.h>

#include <string>
#include <variant>

#include "formsim/core/diagnostics.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::scenario {
namespace {

const std::string kUrdf = std::string(FORMSIM_SOURCE_DIR) + "/models/formsim_diffbot.urdf";

// Three robots of the paper's chain (r1 - r2 - r3), an ideal radio, `events` appended.
std::string World(const std::string& events, const std::string& extra = "comms: {}\n") {
  return "duration: 10.0\nformation:\n  omega_r: 1.5\n  base_radius: 1.0\n  edges:\n"
         "    - {i: r1, j: r2, separation: 0.5}\n    - {i: r2, j: r3, separation: 0.5}\n"
         "controller: {period: 0.15}\n" + extra + "robots:\n"
         "  - {name: r1, urdf: " + kUrdf + ", path_radius: 2.0, start: {angle: 0.5, distance: 2.0, heading_error: 0}}\n"
         "  - {name: r2, urdf: " + kUrdf + ", path_radius: 1.0, start: {angle: 0.0, distance: 1.0, heading_error: 0}}\n"
         "  - {name: r3, urdf: " + kUrdf + ", path_radius: 2.0, start: {angle: -0.5, distance: 2.0, heading_error: 0}}\n"
         "events:\n" + events;
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, "w.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Events, EveryActionIsATypedValueInFileOrder) {
  const Scenario sc = ParseScenario(World("  - {at: 3.0, name: dead, motor_off: {robot: r2, side: left}}\n"
                                          "  - {at: 1.0, wheel_stuck: {robot: r1}}\n"
                                          "  - {at: 1.0, wheel_limit: {robot: r3, max_speed: 20}}\n"
                                          "  - {at: 2.0, sensor_off: {robot: r1, sensor: gyro}}\n"
                                          "  - {at: 2.5, sensor_on: {robot: r1, sensor: gyro}}\n"
                                          "  - {at: 4.0, robot_stop: {robot: r3}}\n"
                                          "  - {at: 5.0, link_down: {i: r1, j: r2}}\n"
                                          "  - {at: 6.0, link_up: {robot: r2}}\n"
                                          "  - {at: 7.0, comms: {loss: 0.25}}\n"),
                                    "w.yaml");
  ASSERT_EQ(sc.events.size(), 9u);
  const auto& m = std::get<MotorOff>(sc.events[0].action);
  EXPECT_EQ(m.robot, 1);
  EXPECT_EQ(m.side, WheelSide::kLeft);
  EXPECT_EQ(sc.events[0].name, "dead");
  EXPECT_DOUBLE_EQ(sc.events[0].at, 3.0);
  EXPECT_EQ(std::get<WheelStuck>(sc.events[1].action).side, WheelSide::kBoth);
  EXPECT_DOUBLE_EQ(std::get<WheelLimit>(sc.events[2].action).max_speed, 20.0);
  const auto& s = std::get<SensorSwitch>(sc.events[3].action);
  EXPECT_EQ(s.sensor, SensorKind::kGyro);
  EXPECT_FALSE(s.on);
  EXPECT_TRUE(std::get<SensorSwitch>(sc.events[4].action).on);
  EXPECT_EQ(std::get<RobotStop>(sc.events[5].action).robot, 2);
  const auto& l = std::get<LinkSwitch>(sc.events[6].action);
  EXPECT_EQ(l.i, 0);
  EXPECT_EQ(l.j, 1);
  EXPECT_FALSE(l.up);
  EXPECT_EQ(std::get<LinkSwitch>(sc.events[7].action).j, -1);
  EXPECT_DOUBLE_EQ(*std::get<CommsChange>(sc.events[8].action).loss, 0.25);
  EXPECT_FALSE(std::get<CommsChange>(sc.events[8].action).latency.has_value());
  EXPECT_EQ(EventLabel(sc, 0), "dead");
  EXPECT_EQ(EventLabel(sc, 6), "link_down r1-r2");
  EXPECT_EQ(EventLabel(sc, 7), "link_up r2");
  EXPECT_STREQ(ActionKey(sc.events[4].action), "sensor_on");
  EXPECT_TRUE(IsFault(sc.events[0].action));
  EXPECT_EQ(sc.events[1].location.line, 16);  // the entry's place: errors and the summary name it
}

TEST(Events, FormationChangesGiveTheGraphAfterEachInTimeOrder) {
  // Listed out of time order: the change at 2 s removes r2-r3 and adds r1-r3; the one at 4 s (first in the
  // file) sets r1-r3's separation, seen from r3 (so negated on the edge as first given, r1 -> r3).
  const Scenario sc = ParseScenario(World("  - at: 4.0\n    formation: {separations: [{i: r3, j: r1, separation: -0.9}]}\n"
                                          "  - at: 2.0\n    formation:\n      remove_edges: [{i: r3, j: r2}]\n"
                                          "      add_edges: [{i: r1, j: r3, separation: 1.0, weight: 50}]\n"
                                          "  - at: 6.0\n    formation: {leave: [r3]}\n"),
                                    "w.yaml");
  ASSERT_EQ(sc.formation_edges.size(), 3u);  // ids 0, 1 the world's, 2 added
  EXPECT_EQ(sc.formation_edges[2].i, 0);
  EXPECT_EQ(sc.formation_edges[2].j, 2);
  const auto& at2 = std::get<FormationChange>(sc.events[1].action).after;
  ASSERT_EQ(at2.size(), 2u);
  EXPECT_EQ(at2[0].id, 0);
  EXPECT_EQ(at2[1].id, 2);
  EXPECT_DOUBLE_EQ(at2[1].separation, 1.0);
  EXPECT_DOUBLE_EQ(at2[1].weight, 50.0);
  const auto& at4 = std::get<FormationChange>(sc.events[0].action).after;
  ASSERT_EQ(at4.size(), 2u);
  EXPECT_DOUBLE_EQ(at4[1].separation, 0.9);
  const auto& at6 = std::get<FormationChange>(sc.events[2].action);
  ASSERT_EQ(at6.after.size(), 1u);  // r3 left: only r1 - r2
  EXPECT_EQ(at6.after[0].id, 0);
  EXPECT_EQ(at6.left_after, std::vector<int>{2});
}

TEST(Events, AnEventAfterTheEndIsAWarning) {
  const Scenario sc = ParseScenario(World("  - {at: 12.0, robot_stop: {robot: r1}}\n"), "w.yaml");
  ASSERT_EQ(sc.events.size(), 1u);
  ASSERT_FALSE(sc.warnings.empty());
  EXPECT_NE(sc.warnings.back().find("w.yaml:15:10: warning: event 'robot_stop' at 12 s is after the end of the run"),
            std::string::npos)
      << sc.warnings.back();
}

TEST(Events, BadEntriesAreErrorsWithTheirPlace) {
  EXPECT_NE(ErrorOf(World("  - {at: 1.0}\n")).find("w.yaml:15:5: error: an event needs one action"), std::string::npos);
  EXPECT_NE(ErrorOf(World("  - {at: 1.0, robot_stop: {robot: r1}, motor_off: {robot: r1}}\n")).find("holds one action"),
            std::string::npos);
  EXPECT_NE(ErrorOf(World("  - {at: 1.0, robot_stop: {robot: r9}}\n")).find("no robot named 'r9'"), std::string::npos);
  EXPECT_NE(ErrorOf(World("  - {at: 1.0, motor_off: {robot: r1, wheel: left}}\n")).find("unknown key 'wheel'"), std::string::npos);
  EXPECT_NE(ErrorOf(World("  - {at: 1.0, sensor_off: {robot: r1, sensor: lidar}}\n")).find("is not one of: encoders, gyro, fixes"),
            std::string::npos);
  EXPECT_NE(ErrorOf(World("  - {at: -1.0, robot_stop: {robot: r1}}\n")).find("'at' = -1 is out of range"), std::string::npos);
  EXPECT_NE(ErrorOf(World("  - {at: 1.0, link_down: {robot: r1}}\n", "")).find("needs a 'comms' section"), std::string::npos);
  EXPECT_NE(ErrorOf(World("  - {at: 1.0, formation: {remove_edges: [{i: r1, j: r3}]}}\n")).find("no edge r1-r3 in the formation at t = 1 s"),
            std::string::npos);
  EXPECT_NE(ErrorOf(World("  - {at: 1.0, formation: {add_edges: [{i: r1, j: r2, separation: 0.5}]}}\n")).find("is already in the formation"),
            std::string::npos);
  EXPECT_NE(ErrorOf(World("  - {at: 1.0, name: a, robot_stop: {robot: r1}}\n  - {at: 2.0, name: a, robot_stop: {robot: r2}}\n"))
                .find("duplicate event name 'a'"),
            std::string::npos);
}

TEST(Events, RecoveryExpectationsNameAnEvent) {
  const Scenario sc = ParseScenario(World("  - {at: 1.0, name: stop1, robot_stop: {robot: r1}}\n") +
                                        "expect:\n  recovery_time_max: {stop1: 5.0}\n  recovery_peak_max: 0.2\n",
                                    "w.yaml");
  ASSERT_EQ(sc.expect.size(), 2u);
  EXPECT_EQ(sc.expect[0].metric, "recovery_time_max");
  EXPECT_EQ(sc.expect[0].event, "stop1");
  EXPECT_DOUBLE_EQ(sc.expect[0].limit, 5.0);
  EXPECT_TRUE(sc.expect[1].event.empty());
  EXPECT_NE(ErrorOf(World("  - {at: 1.0, name: stop1, robot_stop: {robot: r1}}\n") + "expect:\n  recovery_time_max: {nope: 5.0}\n")
                .find("no event named 'nope'"),
            std::string::npos);
  const Expectation flag = ParseExpectation("recovery_time_max.stop1=3", {"--expect", 0, 0, "--expect"});
  EXPECT_EQ(flag.event, "stop1");
  EXPECT_DOUBLE_EQ(flag.limit, 3.0);
}

}  // namespace
}  // namespace formsim::scenario
