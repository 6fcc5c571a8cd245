// Simulation: a prepared world stepped one physics tick at a time (MuJoCo's mj_step over mjModel/mjData,
// Box2D's b2World_Step). The world (Scenario + RobotModels) is the immutable model; SimState is the plain
// state a user reads between steps; the plant, sensors, estimators and controllers are the workers.
//
// One Step() at tick k (t = k dt) runs these stages, in this order (the work of tick k begins with the
// Events stage at the end of the previous Step, or at construction for tick 0):
//   Control   - on control ticks the controllers run on the beliefs (their exchange rounds in process, or
//               over the simulated radio, where rounds fall on later ticks); a command takes effect on the
//               tick its step ends and is held until the next one. Scripted robots take their segment at t.
//   Actuate   - each command becomes wheel joint targets (inverse kinematics, saturation at the limits).
//   Record    - on record ticks, the state at t goes to the metrics and to every observer (trace.csv,
//               formation.csv, a live renderer...).
//   Advance   - the plant moves from t to t + dt; the tick becomes k + 1.
//   Proximity - the step's contacts (the plant's) and the footprint distances at k + 1 into the run's
//               contact and clearance figures (proximity.hpp), for every run and every controller.
//   Events    - the world's events due at k + 1 (the first tick at or after their `at`, file order for equal
//               ticks: docs/events.md) are applied: drive faults, sensors and the radio switched, a robot's
//               controller stopped, the formation changed (the controllers are told at the next control tick).
//   Sense     - the ground truth at k + 1 is read; each robot's sensors sample it and its estimator
//               predicts and updates: the belief the next Control stage sees.
// There is no hidden delay: a command computed at tick k drives the wheels from tick k on. After the
// last tick (Done()), Finish() records the final state. Construction senses tick 0.
#pragma once
#include <Eigen/Core>

#include <array>
#include <atomic>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "formsim/control/error_state.hpp"
#include "formsim/control/robot_controller.hpp"
#include "formsim/core/types.hpp"
#include "formsim/runner/controllers.hpp"
#include "formsim/runner/events.hpp"
#include "formsim/runner/metrics.hpp"
#include "formsim/runner/plant.hpp"
#include "formsim/runner/proximity.hpp"
#include "formsim/runner/safety_layer.hpp"
#include "formsim/runner/world.hpp"
#include "formsim/sim/health.hpp"

namespace formsim::sim { class RobotSensors; class WorldHealth; }
namespace formsim::estimation { class Estimator; }
namespace formsim::control { class DmpcProblem; }

namespace formsim::runner {

class Exchange;
struct ControllerFault;
class Parallel;

// A robot's faults in force (RobotSimState::faults, trace.csv `faults`): one bit each, set by the world's
// events (docs/events.md) and cleared by those that undo them (sensor_on, link_up).
enum FaultBit : unsigned {
  kFaultMotorOff = 1u << 0,
  kFaultWheelStuck = 1u << 1,
  kFaultWheelLimit = 1u << 2,
  kFaultEncoders = 1u << 3,
  kFaultGyro = 1u << 4,
  kFaultFixes = 1u << 5,
  kFaultRadio = 1u << 6,    // its whole radio is down
  kFaultStopped = 1u << 7,  // its controller stopped (robot_stop)
};

// One robot's part of the state.
struct RobotSimState {
  TruthState truth;                   // ground truth at the current tick
  Pose2 belief;                       // what its controller sees (estimate + any configured bias)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of the estimate (x, y, yaw)
  control::ErrorState truth_error;    // ground-truth path errors (eq. 3), progress and arc position
  control::Command command;           // the controller's or script's command in force
  Twist2 drive_command;               // what the drive executes: the command after saturation
  sim::WheelTargets targets;          // wheel targets in force (physics plant)
  // counters
  long long saturated_ticks = 0;      // ticks whose wheel command was scaled down at the speed limit
  bool tipped = false;
  double tipped_at = -1.0;            // [s]
  double max_tilt = 0.0;              // [rad]
  unsigned faults = 0;                // FaultBit of the faults in force
  bool stopped = false;               // robot_stop: its controller no longer runs; it is commanded to rest
};

// The controllers' part of the state.
struct ControlSimState {
  bool stepped_once = false;          // a control step has ended
  control::StepInfo last;             // of the latest step
  long long steps = 0;                // control steps ended
  long long rounds_sum = 0, rounds_max = 0, not_converged_steps = 0;
};

// An event of the world's schedule once it has been applied.
struct AppliedEvent {
  std::size_t index = 0;  // into scenario.events
  long long tick = 0;     // the tick it was applied on
  double t = 0.0;         // [s]
};

struct SimState {
  long long tick = 0;
  double t = 0.0;  // [s]
  std::vector<RobotSimState> robots;
  // Per formation edge id (scenario.formation_edges; the world's edges first), at the last record tick [m];
  // NaN for an edge not in the formation (removed by an event, or not yet added).
  std::vector<double> edge_separation, edge_error;
  std::vector<AppliedEvent> events;  // in the order applied
  ControlSimState control;
  std::vector<std::string> warnings;
};

// Wall time spent in each stage of Simulation::Step since the start [s] (as MuJoCo's mjData.timer): what
// a slow run spends its time on, and how each stage scales with the thread count. Not part of the results.
struct StageTimes {
  double control = 0.0;  // the controllers (their exchange rounds) on control ticks
  double actuate = 0.0;  // commands -> wheel targets
  double record = 0.0;   // metrics and the observers (trace, video) on record ticks
  double physics = 0.0;  // the plant step and reading its state
  double health = 0.0;   // the physics health check
  double safety = 0.0;     // the safety layer's filters (safety:)
  double proximity = 0.0;  // contacts and footprint distances
  double errors = 0.0;   // the true path errors
  double sense = 0.0;    // sensors and estimators
  double events = 0.0;   // the world's events (and telling the controllers of a formation change, in control)
  // The stages by name, in the order of Step (run.json's stage_wall_time_s, Python's stage_times).
  std::array<std::pair<const char*, double>, 10> Named() const {
    return {{{"control", control}, {"safety", safety}, {"actuate", actuate}, {"record", record}, {"physics", physics},
             {"health", health}, {"proximity", proximity}, {"events", events}, {"errors", errors}, {"sense", sense}}};
  }
};

// A plain record of one record tick, shared by the run writer and the renderer. NaN = not available.
struct RecordedRobot {
  double x, y, yaw;              // ground truth [m, m, rad]
  double est_x, est_y, est_yaw;  // the belief its controller sees
  double x_e, y_e, alpha_e;      // path errors from ground truth
  int ctrl_iter;                 // exchange rounds of the latest control step; -1 = none
  unsigned faults = 0;           // FaultBit of the faults in force
};
struct RecordedTick {
  long long tick = 0;
  double t = 0.0;
  std::vector<RecordedRobot> robots;
  std::vector<double> s_ij, desired, error;  // per formation edge in force [m]
  std::vector<int> edge_ids;                 // their ids (scenario.formation_edges), increasing
};

// Watches a simulation: called on record ticks and at the end. Observers never change the state.
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void OnRecord(const class Simulation& sim) {}
  virtual void OnFinish(const class Simulation& sim, bool complete) {}
};

class Simulation {
 public:
  // Builds the plant, sensors, estimators and controllers of `world` (which must outlive it) and senses
  // tick 0. Throws InputError for a controller configuration it cannot build.
  explicit Simulation(const PreparedWorld& world);
  // The same with the caller's controllers instead of the world's `controller.type`: `make` is called once
  // per robot, in id order, with that robot's task. The world must have a formation and a controller
  // section (its period, comms and estimator apply). `type` names them in run.json and summary.json.
  // It is also called when a formation change gives a robot a new task that its controller does not take
  // over (RobotController::OnTaskChange returned false).
  using ControllerFactory = runner::ControllerFactory;
  Simulation(const PreparedWorld& world, const ControllerFactory& make, std::string type = "user");
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // One tick (the stages above); after the plant step every robot's state is checked (physics health).
  // FORMSIM_ASSERT !Done() && !failed().
  void Step();
  // Steps until t >= t_end [s] or Done().
  void StepUntil(double t_end);
  // The whole run: steps until Done() (or `stop` is set), then Finish(). Returns true if complete.
  bool Run(const std::atomic<bool>* stop = nullptr);
  // After the last tick: records the final state and tells the observers. Idempotent.
  void Finish(bool complete = true);

  bool Done() const { return state_.tick >= total_ticks_; }
  // A runtime failure ended the run: a physics health failure (sim/health.hpp: a robot's state became
  // NaN/Inf or far beyond what the world allows; failure() names the robot, tick, time and quantity) or a
  // controller that broke the contract (controller_guard.hpp: failure() names the robot, control step,
  // time and callback). Step() is then refused.
  bool failed() const { return failure_.has_value(); }
  const std::string& failure() const { return *failure_; }
  // What the controller threw when a controller failure was an exception (else null): the Python package
  // re-raises a Python controller's own exception.
  std::exception_ptr controller_exception() const { return controller_exception_; }
  const sim::WorldHealth* health() const { return health_.get(); }
  long long tick() const { return state_.tick; }
  double time() const { return state_.t; }
  long long total_ticks() const { return total_ticks_; }
  long long record_every() const { return record_every_; }
  const SimState& state() const { return state_; }
  const PreparedWorld& world() const { return world_; }
  const Plant& plant() const { return *plant_; }
  const RunMetrics& metrics() const { return metrics_; }
  const RecordedTick& last_record() const { return recorded_; }
  const StageTimes& stage_times() const { return stage_times_; }

  // The controller: its world type, whether it is centralized, and its own figures (summary.json).
  const std::string& controller_type() const { return ctl_.type; }
  bool centralized() const { return ctl_.team_controller != nullptr; }
  bool has_estimates() const { return !estimators_.empty(); }
  bool has_controller() const { return ctl_.formation; }
  const control::DmpcProblem* dmpc_problem() const { return ctl_.problem.get(); }
  const std::vector<control::RobotTask>& tasks() const { return ctl_.tasks; }
  // The world's events on their ticks (events.hpp), and the formation graph in force (id order).
  const std::vector<ScheduledEvent>& event_schedule() const { return schedule_; }
  const std::vector<scenario::ActiveEdge>& formation_edges() const { return edges_; }
  control::Figures ControllerFigures() const;
  // Each robot controller's own Report() (empty for a team controller), before they are made the team's.
  std::vector<control::Figures> RobotFigures() const;
  const ControllerMeter* controller_meter() const { return ctl_.meter.get(); }  // messages sent, time per step
  const Exchange* exchange() const { return exchange_.get(); }
  // Contacts and footprint distances so far (every run).
  const ProximityMonitor& proximity() const { return *proximity_; }
  // The safety layer (safety:), nullptr without one.
  const SafetyLayer* safety() const { return safety_.get(); }
  const sim::RobotSensors* sensors(std::size_t i) const;
  const estimation::Estimator* estimator(std::size_t i) const;

  // Threads for the per-robot stages (sensing and estimation, the controllers' rounds) and the physics shards
  // (one arena for both): 0 = the cores available, 1 (the default) = the calling thread only. The results are
  // the same bytes for every count.
  void SetThreads(int threads);
  const Parallel& parallel() const { return *parallel_; }

  // Observers are called in the order added; they must outlive the simulation's run.
  void AddObserver(Observer* o) { observers_.push_back(o); }

 private:
  Simulation(const PreparedWorld& world, const ControllerFactory* make, std::string type);
  void Control();
  void Actuate();
  void Record();
  void Advance();
  void Safety();
  void Proximity();
  void Sense();
  void SenseRobot(std::size_t i);
  void ReadTruth();
  void UpdateTruthErrors();
  void Fail(const ControllerFault& fault);
  void ApplyEvents();  // the events due at the current tick
  void ApplyEvent(const ScheduledEvent& e);
  void ApplyFault(const scenario::EventAction& a);
  void DeliverTasks();  // a formation change to the controllers (at a control tick)

  const PreparedWorld& world_;
  std::size_t n_;
  double dt_;
  long long total_ticks_ = 0, record_every_ = 1, control_every_ = 1;
  SimState state_;
  std::unique_ptr<Parallel> parallel_;  // per-robot stages; before plant_ (which may run in its arena)
  std::unique_ptr<Plant> plant_;
  std::vector<path::ParallelPath> paths_;   // formation worlds: each robot's path
  path::ReferenceMotion reference_;          // and the formation's reference along the base path
  std::vector<double> reference_sigma0_;     // virtual_vehicle: trajectory - each virtual vehicle's progress at t = 0
  std::vector<std::unique_ptr<sim::RobotSensors>> sensors_;
  std::vector<std::unique_ptr<estimation::Estimator>> estimators_;
  ControllerSet ctl_;
  std::unique_ptr<Exchange> exchange_;
  std::vector<control::ControlInput> inputs_;
  std::vector<control::Command> commands_;
  std::vector<Pose2> positions_;
  std::vector<Pose2> truth_poses_;            // ground-truth poses at the current tick (proximity)
  std::unique_ptr<ProximityMonitor> proximity_;
  std::unique_ptr<SafetyLayer> safety_;
  std::vector<Pose2> beliefs_;  // the safety layer's broadcast
  RunMetrics metrics_;
  RecordedTick recorded_;
  StageTimes stage_times_;
  std::vector<Observer*> observers_;
  bool finished_ = false;
  std::unique_ptr<sim::WorldHealth> health_;  // physical plants: the per-step health check
  std::vector<sim::KinematicLimits> kinematic_limits_;  // the kinematic plant's (health_hook.hpp)
  std::optional<std::string> failure_;
  std::exception_ptr controller_exception_;
  // Events
  std::vector<ScheduledEvent> schedule_;
  std::size_t next_event_ = 0;
  std::vector<scenario::ActiveEdge> edges_;     // the formation graph in force, id order
  std::vector<control::RobotTask> base_tasks_;  // the robots' tasks without edges (paths, limits, period)
  bool tasks_pending_ = false;                  // a formation change the controllers have not been told of
  double tasks_changed_at_ = 0.0;               // [s]
  double spectral_radius_max_ = 0.0;            // nash_dmpc: the largest rho(G^-1 T) over the graphs of the run
  bool graph_changed_ = false;
};

}  // namespace formsim::runner
