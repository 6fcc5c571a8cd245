// Events: things that happen during a run (worlds/README.md "events", docs/events.md). A world's `events:`
// list is parsed once into these values - an action is one alternative of a std::variant, every choice an
// enum - and the runner applies them on the first physics tick at or after `at`, in file order for equal
// times. Faults (drive, sensors, radio, a robot's controller) are never announced to the controllers; a
// formation change reaches them through their interface (control::RobotController::OnTaskChange).
#pragma once
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/scenario/choice.hpp"

namespace formsim::scenario {

// Which drive wheels a fault hits (a side: every wheel on it).
enum class WheelSide { kBoth, kLeft, kRight };
// A robot's sensors that can be switched off and on.
enum class SensorKind { kEncoders, kGyro, kFixes };
// The names the world file spells them by (an event's `side` and `sensor`; scenario.hpp's other tables).
inline constexpr std::array<Choice<WheelSide>, 3> kWheelSideNames{
    {{WheelSide::kBoth, "both"}, {WheelSide::kLeft, "left"}, {WheelSide::kRight, "right"}}};
inline constexpr std::array<Choice<SensorKind>, 3> kSensorKindNames{
    {{SensorKind::kEncoders, "encoders"}, {SensorKind::kGyro, "gyro"}, {SensorKind::kFixes, "fixes"}}};

// The motors of the side(s) give no torque from now on: the wheels turn freely (joint damping and friction).
struct MotorOff {
  int robot = 0;
  WheelSide side = WheelSide::kBoth;
};
// The wheels of the side(s) are held at zero speed (a jammed gearbox): the motor's target is 0 whatever
// the command, at kStuckTorqueFactor times its torque limit.
struct WheelStuck {
  int robot = 0;
  WheelSide side = WheelSide::kBoth;
};
// The robot's motor controllers get a new speed limit [rad/s]: commands above it are scaled down (both
// sides by the same factor, as motor.max_speed). Its controller is not told (its task keeps the old limit).
struct WheelLimit {
  int robot = 0;
  double max_speed = 0.0;  // [rad/s], > 0
};
// A sensor of one robot stops (or starts again): encoders read a frozen count, a gyro sends no rate, pose
// fixes are not measured (as during sensors.fix.outages). Its estimator sees only what arrives.
struct SensorSwitch {
  int robot = 0;
  SensorKind sensor = SensorKind::kFixes;
  bool on = false;
};
// The robot's controller stops: it sends nothing and commands nothing more; the drive brakes to rest
// (wheel targets 0) and the robot stays in the world, an obstacle.
struct RobotStop {
  int robot = 0;
};
// The radio links between i and j (both directions) go down (or up again); j = -1: every link of robot i
// (its whole radio). A message sent over a link that is down is lost (counted as dropped_down).
struct LinkSwitch {
  int i = 0;
  int j = -1;
  bool up = false;
};
// The radio's loss and latency change for every link from now on (what is not given stays).
struct CommsChange {
  std::optional<double> loss;     // [0, 1]
  std::optional<double> latency;  // [s]
};

// An edge of the formation graph as events know it: every edge the formation ever has gets an id (the
// world's `formation.edges` are ids 0 .. E-1 in their order, an edge an event adds for a new pair of robots
// the next id; an edge removed and added again keeps its id).
struct ActiveEdge {
  int id = 0;
  int i = 0, j = 0;           // robot ids, as the edge was first given
  double separation = 0.0;    // s^R_ij: desired sigma_i - sigma_j [m]
  double weight = 1.0;        // w_ij [1/m^2]
};

// The formation changes: new separations for some edges, edges added or removed, robots leaving (their
// edges removed; a robot that left follows its own path alone and may be given edges again later).
struct FormationChange {
  struct Separation {
    int i = 0, j = 0;
    double separation = 0.0;  // [m], sigma_i - sigma_j for the (i, j) written here
    SourceLocation location;
  };
  struct Edge {
    int i = 0, j = 0;
    double separation = 0.0;  // [m]
    double weight = 1.0;      // [1/m^2]
    SourceLocation location;
  };
  std::vector<Separation> separations;
  std::vector<Edge> add;
  std::vector<Edge> remove;  // separation and weight unused
  std::vector<int> leave;    // robot ids
  // The whole graph once this change is applied (and every earlier one), in id order: what the robots' tasks
  // are built from. Filled by the parser.
  std::vector<ActiveEdge> after;
  // Robots that have left the formation and not been given an edge again, after this change (sorted).
  std::vector<int> left_after;
};

using EventAction = std::variant<MotorOff, WheelStuck, WheelLimit, SensorSwitch, RobotStop, LinkSwitch, CommsChange, FormationChange>;

struct Event {
  double at = 0.0;      // [s]
  std::string name;     // the world's `name`, or empty (then `label` below names it)
  EventAction action;
  SourceLocation location;         // the list entry
  SourceLocation action_location;  // its action key
};

// The world-file key of an event's action: "motor_off", "sensor_on", "link_down", "formation", ...
const char* ActionKey(const EventAction& action);
// The robot an action is about, or -1 (radio-wide comms changes, formation changes).
int ActionRobot(const EventAction& action);
// True for faults (not announced to the controllers); false for formation changes (told through the interface).
bool IsFault(const EventAction& action);
const char* ToString(WheelSide side);
const char* ToString(SensorKind sensor);

}  // namespace formsim::scenario
