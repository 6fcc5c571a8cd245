// The controller interface: what every formation controller implements, one instance per robot (Gazebo's
// and ARGoS's controller plug-ins, Drake's system with input and output ports). docs/controllers.md has the
// contract in full; in short:
//
//   Inputs, each control step (every `task.period` seconds, on the integer tick):
//     - ControlInput: time, step index, the robot's *belief* (pose and covariance from its estimator) -
//       never the ground truth;
//     - what it heard from its neighbours: the newest message from each (Heard), per exchange round.
//   The task (RobotTask): its id, its path (the parallel of the team's base path at its offset), the
//   formation's reference motion along the base path, its formation edges (neighbour, desired separation on the
//   base path, weight, the neighbour's path), the control period, its drive limits, its own footprint and
//   the map: the world's static obstacles as footprints in the world frame. Other robots are not on the
//   map: what a robot knows of them is what it hears from them (positions in their messages). A world's
//   events may change the formation during the run: the controller is then told its new task
//   (OnTaskChange) between control steps. Faults (a dead motor, a silent radio, lost pose fixes) are never
//   announced: a controller sees them only in what it senses and hears (docs/events.md).
//   Outputs: a command (a body twist, or left/right wheel speeds) and the messages it sends.
//
// One control step is an exchange: Begin() writes the message every neighbour hears first (round 0); then
// rounds r = 1, 2, ... each give the robot what it has heard and let it send again. The step ends after
// the round in which every robot reports `converged`, or after the rounds that fit (MaxRounds(), and with
// latency the control period: docs/comms.md). A non-iterative controller wants one round: send its state,
// hear its neighbours', decide. Iterative schemes (the Nash rounds of Algorithm 1) want many. The command
// takes effect on the tick the step ends and is held until the next step ends.
//
// The exchange runs in process (every message heard at once) or over the simulated radio (latency, loss,
// range); a controller cannot tell which except by what it hears. Message contents are the controller's.
// A controller must be deterministic: the same inputs give the same outputs.
#pragma once
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "formsim/control/error_state.hpp"
#include "formsim/control/figures.hpp"
#include "formsim/geom/convex.hpp"
#include "formsim/path/path.hpp"
#include "formsim/path/reference.hpp"

namespace formsim::control {

// Capacity of a message's vector payload [doubles].
inline constexpr int kMaxMessageValues = 16;

// What one robot sends its neighbours in one round: a scalar and up to kMaxMessageValues values. The
// exchange adds the envelope (sender, step, round, send time).
struct Message {
  double scalar = 0.0;
  std::array<double, kMaxMessageValues> values{};
  int size = 0;  // values used
};

// The newest message a robot holds from one neighbour when a round starts.
struct Heard {
  RobotId from = -1;
  bool heard = false;     // false until the first message from this neighbour arrives
  bool fresh = false;     // it is the message meant for this round (not an older one kept after a loss)
  std::int64_t step = -1; // control step and round it was sent in
  int round = 0;
  const Message* msg = nullptr;  // valid during the call; nullptr when !heard
};

// Which way the formation edge points and what it asks: sigma_i - sigma_j = s^R_ij, the robots' progress on
// the base path (on the paper's circles R (s_i/R_i - s_j/R_j), eq. 10).
struct EdgeTask {
  RobotId j = -1;             // the neighbour
  double separation = 0.0;    // s^R_ij [m] (for an edge given as (j, i) in the world, the negative)
  double weight = 1.0;        // w_ij of the coupling [1/m^2]
  path::ParallelPath path_j;  // the neighbour's path (its offset from the base path)
};

// A differential drive's limits as a controller may plan with them.
struct DriveLimits {
  double wheel_radius = 0.0;  // [m]
  double track = 0.0;         // distance between the left and right wheel contacts [m]
  double max_wheel_speed = std::numeric_limits<double>::infinity();  // [rad/s]
  double max_wheel_acceleration = 0.0;  // [rad/s^2], 0 = none
};

// What robot `id` is asked to do (until a formation change gives it a new task: OnTaskChange). Its path Gamma_i is the parallel of the team's base path
// Gamma at its offset (path.base() is Gamma; the paper's circles are concentric circles of radius R_i); the
// formation's reference advances along Gamma by `reference` (speed, and where it stops on an open path).
struct RobotTask {
  RobotId id = 0;
  int team_size = 1;
  path::ParallelPath path;          // its path Gamma_i
  path::ReferenceMotion reference;  // the formation's reference along the base path
  double reference_sigma0 = 0.0;    // virtual_vehicle: trajectory - its virtual vehicle's progress at t = 0 [m]
  bool trajectory = false;          // the virtual vehicle moves on time (true) or is the robot's projection
  std::vector<EdgeTask> edges;      // its neighbours in the formation graph, in increasing id order
  double period = 0.15;       // control period T [s]
  DriveLimits drive;
  Pose2 initial_belief;       // its belief at t = 0 (e.g. to start unwrapping angles)
  // The map: every static obstacle's footprint on the ground (world frame, REP-103), one per shape, in the
  // world file's order. Known exactly and fixed for the run (docs/obstacles.md).
  std::vector<geom::Convex2> obstacles;
  geom::Convex2 footprint;    // its own collision shapes projected on the ground, in its body frame [m]
};

struct ControlInput {
  double t = 0.0;             // [s]
  std::int64_t step = 0;      // control step index (0, 1, ...)
  Pose2 belief;               // the robot's estimate of its pose
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of (x, y, yaw) [m^2, m^2 rad, rad^2]
};

// A command: a body twist, or the speeds of the left and right drive wheels.
struct Command {
  enum class Kind { kTwist, kWheelSpeeds } kind = Kind::kTwist;
  Twist2 twist;                   // kTwist: v [m/s], omega [rad/s]
  double left = 0.0, right = 0.0; // kWheelSpeeds: joint speeds [rad/s]
};

// What changed in a robot's task (RobotController::OnTaskChange).
struct TaskChange {
  double t = 0.0;           // when the formation changed [s] (the controller is told at the next control step)
  bool edges = true;        // its edges: separations or weights changed, neighbours came or went
  bool neighbours = false;  // the set of its neighbours changed (edges added or removed)
};

// What a robot reports after one round.
struct RoundOutput {
  bool converged = true;   // this robot is done; the step ends when every robot is
  double change = 0.0;     // how much its decision moved this round (e.g. ||u^{p+1} - u^p||) [controller units]
  bool send = true;        // send `out` to the neighbours
};

class RobotController {
 public:
  virtual ~RobotController() = default;
  // Exchange rounds per control step it wants at most (>= 1).
  virtual int MaxRounds() const { return 1; }
  // Start of a control step: writes the round-0 message (the state its neighbours need first). Return
  // false to send nothing.
  virtual bool Begin(const ControlInput& in, Message& out) = 0;
  // Round r (1-based): `heard` has one entry per task edge, in task order. Writes the message to send.
  virtual RoundOutput Round(int r, std::span<const Heard> heard, Message& out) = 0;
  // The command once the step has ended (after its last round).
  virtual Command Decide() = 0;
  // Figures for summary.json at the end of the run (optional), each with how the team's figure is made
  // from the robots' (figures.hpp: summed unless it says otherwise).
  virtual Figures Report() const { return {}; }
  // The robot's task changed (a formation change of the world's events): `task` is the whole new task,
  // `change` says which part changed. Called between control steps, before the Begin of the first control step
  // at or after the change. Return true when the controller has taken the new task over; false (the default)
  // and formsim replaces it by a new controller made for `task` (as at the start, with task.initial_belief the
  // robot's belief now; whatever the old one had learnt is lost). Faults are never announced here.
  virtual bool OnTaskChange(const RobotTask& /*task*/, const TaskChange& /*change*/) { return false; }
};

// A team-level controller for baselines that need every robot's belief at once (a centralized MPC). It is
// labelled centralized in run.json and summary.json. It exchanges no messages.
class TeamController {
 public:
  virtual ~TeamController() = default;
  // One control step: every robot's input (N) in, every robot's command (N) out.
  virtual void Step(std::span<const ControlInput> in, std::span<Command> out) = 0;
  virtual Figures Report() const { return {}; }
  // Every robot's task after a formation change (N, as RobotController::OnTaskChange). A team controller must
  // take it over (formsim cannot rebuild one): return true.
  virtual bool OnTaskChange(std::span<const RobotTask> /*tasks*/, const TaskChange& /*change*/) { return false; }
};

// Per control step, what the team's exchange did (the iteration counts of any controller).
struct StepInfo {
  int rounds = 0;            // rounds run, including the last
  bool converged = true;     // every robot reported converged in the last round
  double last_change = 0.0;  // max over robots of the last round's change
};

}  // namespace formsim::control
