// The controller factory: a world's `controller.type` -> one RobotController per robot (or a
// TeamController), with each robot's task. docs/controllers.md lists the types and their keys.
#pragma once
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "formsim/control/nash.hpp"
#include <mutex>

#include "formsim/control/nash_robot.hpp"
#include "formsim/control/robot_controller.hpp"
#include "formsim/runner/world.hpp"

namespace formsim::runner {

// What every controller's calls cost and sent, the same for every controller type (summary.json's common
// controller section): messages handed to the exchange (one per neighbour edge per send), and the time
// spent inside the controller's calls per control step (steady clock around each call, summed over the
// team's robots and rounds of the step; includes the two clock reads per call, ~50 ns). Machine-dependent.
// The robots' calls may run on several threads (--threads): Add and AddSent lock.
struct ControllerMeter {
  long long messages_sent = 0;
  std::vector<long long> sent_by_robot;  // messages_sent per robot controller (trace.csv msgs_sent)
  std::vector<double> step_seconds;  // per control step
  long long current_step = -1;       // robot controllers: the step the calls belong to
  std::mutex mutex;
  void Add(long long step, double seconds);
  void AddSent(std::size_t robot, long long messages);
  double MedianMicroseconds() const;
  double MeanMicroseconds() const;
};

// Makes one robot's controller for its task (the C++ door; plug-ins and Python classes are wrapped in one).
using ControllerFactory = std::function<std::unique_ptr<control::RobotController>(const control::RobotTask&)>;

struct ControllerSet {
  std::shared_ptr<void> library;  // a plug-in's handle: declared first, so it is closed after its controllers
  std::string type;                                   // the world's controller.type, or "scripted"
  bool formation = false;                             // a formation controller (not scripted commands)
  std::vector<control::RobotTask> tasks;              // one per robot
  std::vector<std::unique_ptr<control::RobotController>> team;  // per robot; empty for a team controller
  std::unique_ptr<control::TeamController> team_controller;     // centralized baselines
  std::shared_ptr<control::DmpcProblem> problem;                // nash_dmpc / centralized_mpc (formation changes rebuild it)
  double period = 0.0;                                // [s]
  std::unique_ptr<control::NashGapMonitor> nash_gap;  // nash_dmpc: the cost gap to the centralized optimum
  std::shared_ptr<ControllerMeter> meter;             // set by MeterControllers
  // A formation change (events): the controllers' tasks from the formation's (leader_follower: its star
  // graph; empty = the same tasks), and how to make a robot's controller anew when it does not take its new
  // task over (OnTaskChange returned false; plug-ins and the caller's factories; empty for the shipped types,
  // which all take it over).
  std::function<std::vector<control::RobotTask>(const std::vector<control::RobotTask>&)> retask;
  ControllerFactory remake;
};

// Wraps every controller of `set` (robot or team) so that its calls are timed and its sends counted in
// set.meter. The wrapped controllers' inputs and outputs are untouched (results stay identical).
void MeterControllers(ControllerSet& set);

// The controller parameters of a formation world (paper eq. 8-19): undirected world edges become two
// directed couplings with s^R_ji = -s^R_ij. controller.constraints become each robot's input limits; with
// `wheels: true` they take wheel radius, track and max wheel speed from `models` (one per robot).
control::DmpcParams ControllerParams(const scenario::Scenario& sc, std::span<const sim::RobotModel> models = {});

// Each robot's task: its circle, edges (both directions of every world edge), drive limits, and its
// belief at t = 0 (`initial`, N).
std::vector<control::RobotTask> RobotTasks(const PreparedWorld& world, std::span<const Pose2> initial);

// Appends every formation edge of the world to `tasks` (N, in robot id order), in world order and seen from
// both ends (s^R_ji = -s^R_ij), as RobotTasks does.
void AddFormationEdges(const scenario::Scenario& sc, std::vector<control::RobotTask>& tasks);
// The same for the edges of a formation graph (a formation change's, events.hpp), in their (id) order.
void AddFormationEdges(std::span<const scenario::ActiveEdge> edges, std::vector<control::RobotTask>& tasks);

// The message of the input error for `controller.type: python` outside Python (the CLI, a C++ program).
std::string PythonControllerError(const scenario::Scenario& sc);

// Builds the world's controllers. Throws InputError naming the world's key for what it cannot build.
ControllerSet MakeControllers(const PreparedWorld& world, std::span<const Pose2> initial);

}  // namespace formsim::runner
