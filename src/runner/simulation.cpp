#include "formsim/runner/simulation.hpp"

#include "formsim/core/logging.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <variant>

#include "formsim/estimation/ekf.hpp"
#include "formsim/runner/controller_guard.hpp"
#include "formsim/runner/exchange.hpp"
#include "formsim/runner/formation_geometry.hpp"
#include "formsim/runner/parallel.hpp"
#include "formsim/sim/health.hpp"
#include "health_hook.hpp"
#include "formsim/runner/settings.hpp"
#include "formsim/sim/sensors.hpp"

namespace formsim::runner {
namespace {

// Slip statistics leave out the first second: spin-up from rest is grip-limited and slips by design.
constexpr double kSlipSettleS = 1.0;
// The EKF's initial uncertainty: the robot is placed at its start pose to within 2 cm and 0.02 rad.
const Eigen::Matrix3d kInitialCovariance = Eigen::Vector3d(0.02 * 0.02, 0.02 * 0.02, 0.02 * 0.02).asDiagonal();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// What one robot costs the small per-robot stages on one thread [s] (Parallel::For runs a loop inline below
// kMinParallelWorkS of work): run.json stage_wall_time_s per robot-step of worlds/swarm_100.yaml, --threads 1,
// 2-vCPU AMD EPYC, 2026-12-22.
constexpr double kActuateRobotS = 0.03e-6;
constexpr double kPathErrorRobotS = 0.10e-6;

std::unique_ptr<Plant> MakePlant(const PreparedWorld& world) {
  const scenario::Scenario& sc = world.scenario;
  std::vector<PlantRobot> robots;
  for (std::size_t i = 0; i < sc.robots.size(); ++i)
    robots.push_back({&world.models[i], sc.robots[i].start, ToSurfaces(sc.robots[i])});
  std::vector<geom::StaticBodyDef> statics;
  for (const scenario::ObstacleSpec& o : sc.obstacles) statics.push_back(o.body);
  if (sc.plant == scenario::Plant::kBullet)
    return MakePhysicsPlant(ToPhysics(sc.physics), {ToMaterial(sc.ground.surface), sc.ground.contact_stiffness, sc.ground.contact_damping},
                            robots, statics);
  return MakeUnicyclePlant(sc.physics.dt, robots);
}

}  // namespace

Simulation::Simulation(const PreparedWorld& world) : Simulation(world, nullptr, "") {}

Simulation::Simulation(const PreparedWorld& world, const ControllerFactory& make, std::string type)
    : Simulation(world, &make, std::move(type)) {}

Simulation::Simulation(const PreparedWorld& world, const ControllerFactory* make, std::string type)
    : world_(world), n_(world.scenario.robots.size()), dt_(world.scenario.physics.dt), parallel_(std::make_unique<Parallel>(1)) {
  const scenario::Scenario& sc = world.scenario;
  plant_ = MakePlant(world);
  if (plant_->physics_world()) health_ = MakeHealth(world, ToPhysics(sc.physics));
  else kinematic_limits_ = MakeKinematicLimits(world);
  state_.robots.resize(n_);
  truth_poses_.resize(n_);
  ReadTruth();
  std::vector<geom::Convex2> footprints_for_safety;
  {
    std::vector<geom::Convex2> footprints;
    for (const sim::RobotModel& m : world.models) footprints.push_back(sim::RobotFootprint(m, sc.physics.sphere_wheels));
    footprints_for_safety = footprints;
    std::vector<geom::StaticBodyDef> statics;
    for (const scenario::ObstacleSpec& o : sc.obstacles) statics.push_back(o.body);
    proximity_ = std::make_unique<ProximityMonitor>(std::move(footprints), statics,
                                                    plant_->contacts_simulated() ? ContactSource::kManifolds : ContactSource::kFootprintOverlap,
                                                    parallel_.get());
    proximity_->Update(0.0, 0.0, truth_poses_, {});
  }
  std::vector<Pose2> initial(n_);
  for (std::size_t i = 0; i < n_; ++i) initial[i] = state_.robots[i].truth.pose;
  if (sc.formation.enabled) {
    const FormationGeometry g = MakeFormationGeometry(sc);
    paths_ = g.paths;
    reference_ = g.reference;
    reference_sigma0_ = g.reference_sigma0;
    for (std::size_t i = 0; i < n_; ++i)
      state_.robots[i].truth_error.hint = paths_[i].Project({initial[i].x, initial[i].y}, std::nan("")).param;
  }
  // Controllers start from the beliefs at t = 0, which are the true poses.
  for (std::size_t i = 0; i < n_; ++i) state_.robots[i].belief = initial[i];
  if (make) {
    if (!sc.controller.enabled)
      throw InputError(SourceLocation{sc.file, 1, 1, "controller"},
                       "a simulation with the caller's controllers needs a world with a formation and a 'controller' section");
    ctl_.type = type;
    ctl_.formation = true;
    ctl_.period = sc.controller.period;
    ctl_.tasks = RobotTasks(world, initial);
    for (const control::RobotTask& t : ctl_.tasks) {
      ctl_.team.push_back((*make)(t));
      FORMSIM_ASSERT(ctl_.team.back() != nullptr, "Simulation: the controller factory returned no controller");
    }
    ctl_.remake = *make;  // a robot whose controller does not take a new task over gets a new one
    MeterControllers(ctl_);
  } else {
    ctl_ = MakeControllers(world, initial);
  }
  control_every_ = std::llround(ctl_.period / dt_);
  comms::LinkDef link;  // the world's radio (comms:)
  link.latency = sc.comms.latency;
  link.loss = sc.comms.loss;
  if (sc.comms.range > 0) link.range = sc.comms.range;
  if (sc.safety.enabled) {
    std::vector<double> radii;
    std::vector<control::DriveLimits> drives;
    for (std::size_t i = 0; i < n_; ++i) {
      radii.push_back(geom::BoundingRadius(footprints_for_safety[i], {0.0, 0.0}));
      const sim::DriveModel& d = world.models[i].drive;
      drives.push_back({d.wheel_radius, d.track, d.max_speed, d.max_acceleration});
    }
    std::vector<geom::Convex2> map;
    for (const scenario::ObstacleSpec& o : sc.obstacles)
      for (geom::Convex2& f : o.body.Footprints()) map.push_back(std::move(f));
    std::optional<BeaconRadio> beacons;  // with comms the beacons go over a radio of their own (safety_layer.hpp)
    if (sc.comms.enabled) beacons = BeaconRadio{link, sc.seed, dt_};
    std::vector<Pose2> starts;
    for (const scenario::RobotSpec& r : sc.robots) starts.push_back(r.start);
    safety_ = std::make_unique<SafetyLayer>(sc.safety, std::move(radii), drives, std::move(map), dt_, control_every_, starts, beacons);
    beliefs_.resize(n_);
  }
  if (!ctl_.team.empty()) {
    std::optional<RadioSettings> radio;
    if (sc.comms.enabled && sc.controller.enabled) {  // scripts send nothing: their comms is the beacons'
      radio.emplace();
      radio->link = link;
      radio->seed = sc.seed;
      radio->dt = dt_;
      radio->deadline_ticks = std::llround(sc.comms.command_deadline / dt_);
    }
    exchange_ = std::make_unique<Exchange>(ctl_.team, ctl_.tasks, control_every_, radio, parallel_.get());
    if (exchange_->fault()) Fail(*exchange_->fault());  // MaxRounds() < 1: the run fails before step 0
  }
  // Sensors and estimators: each robot believes what its encoders, gyro and pose fixes tell its EKF.
  for (std::size_t i = 0; ctl_.formation && i < n_; ++i) {
    if (sc.estimator == scenario::EstimatorKind::kEkf) {
      sensors_.push_back(std::make_unique<sim::RobotSensors>(ToSensorDef(sc.sensors), world.models[i].drive, sc.seed,
                                                             "robot" + std::to_string(i), dt_));
      estimators_.push_back(std::make_unique<estimation::Ekf>(ToEkfConfig(sc.sensors, world.models[i].drive), 0,
                                                              sc.robots[i].start, kInitialCovariance));
    } else {
      estimators_.push_back(std::make_unique<estimation::GroundTruthEstimator>(0, sc.robots[i].start));
    }
  }
  inputs_.resize(n_);
  commands_.resize(n_);
  positions_.resize(n_);

  total_ticks_ = std::llround(sc.duration / dt_);
  record_every_ = sc.output.trace_rate > 0 ? std::max<long long>(1, std::llround(1.0 / (sc.output.trace_rate * dt_))) : 1;
  if (sc.output.trace_rate > 0 && std::abs(record_every_ * dt_ * sc.output.trace_rate - 1.0) > 1e-9)
    state_.warnings.push_back(sc.file + ": warning: output.trace_rate " + std::to_string(sc.output.trace_rate) +
                              " Hz is not a whole number of physics steps; recording every " +
                              std::to_string(record_every_) + " steps (" + std::to_string(1.0 / (record_every_ * dt_)) + " Hz)");
  metrics_.edges.resize(sc.formation.edges.size());
  metrics_.tracking.resize(n_);
  metrics_.estimation.resize(n_);
  metrics_.slip_max_abs.assign(n_, 0.0);
  metrics_.slip_sum_sq.assign(n_, 0.0);
  metrics_.slip_count.assign(n_, 0);
  // Events: the schedule, the formation graph in force, the robots' tasks without edges (for a formation change).
  metrics_.edges.resize(std::max(sc.formation.edges.size(), sc.formation_edges.size()));
  state_.edge_separation.assign(metrics_.edges.size(), kNaN);
  state_.edge_error.assign(metrics_.edges.size(), kNaN);
  if (sc.formation.enabled) edges_ = InitialEdges(sc);
  schedule_ = ScheduleEvents(sc, total_ticks_);
  base_tasks_ = ctl_.tasks;
  for (control::RobotTask& t : base_tasks_) t.edges.clear();
  if (ctl_.problem) spectral_radius_max_ = ctl_.problem->convergence().spectral_radius;
  ApplyEvents();  // those at t = 0
  UpdateTruthErrors();
  Sense();
}

Simulation::~Simulation() = default;

void Simulation::SetThreads(int threads) {
  parallel_->SetThreads(threads);  // in place: the exchange holds its address
  plant_->SetThreads(parallel_->threads() > 1 ? 0 : 1);  // 0: the shards run in parallel_'s arena (Advance)
}

const sim::RobotSensors* Simulation::sensors(std::size_t i) const { return sensors_.empty() ? nullptr : sensors_[i].get(); }
const estimation::Estimator* Simulation::estimator(std::size_t i) const {
  return estimators_.empty() ? nullptr : estimators_[i].get();
}

// The per-robot stages below touch only robot i's state, so robots run in parallel (results do not depend
// on the thread count).
void Simulation::ReadTruth() {
  parallel_->For(n_, [this](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      state_.robots[i].truth = plant_->Truth(i);
      truth_poses_[i] = state_.robots[i].truth.pose;
    }
  });
}

void Simulation::UpdateTruthErrors() {
  if (paths_.empty()) return;
  const bool trajectory = world_.scenario.formation.virtual_vehicle == scenario::VirtualVehicle::kTrajectory;
  // [this, trajectory]: small enough for std::function's own storage (no allocation per step).
  parallel_->For(n_, [this, trajectory](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      RobotSimState& r = state_.robots[i];
      const double hint = r.truth_error.hint;
      r.truth_error = trajectory ? control::TrajectoryError(r.truth.pose, paths_[i],
                                                            control::TrajectoryProgress(reference_, reference_sigma0_[i], state_.t), hint)
                                 : control::PathFollowingError(r.truth.pose, paths_[i], hint);
    }
  }, 8, kPathErrorRobotS);
}

// Sense: each robot's sensors sample the truth at this tick; its estimator predicts and updates.
void Simulation::Sense() {
  parallel_->For(estimators_.size(), [this](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) SenseRobot(i);
  });
}

// One robot's sensors and estimator: touches only robot i's state (own RNG streams), so robots run in parallel.
void Simulation::SenseRobot(std::size_t i) {
  RobotSimState& r = state_.robots[i];
  estimation::Estimator& est = *estimators_[i];
  if (!sensors_.empty()) {
    sim::RobotSensors& sen = *sensors_[i];
    sen.Sample(state_.tick, r.truth.pose, r.truth.wheels->wheel_angle);
    if (sen.has_odometry()) {
      const sim::OdometryReading& o = sen.odometry();
      est.Predict({o.tick, o.dt, o.d_left, o.d_right, o.has_gyro, o.gyro_rate});
    }
    for (const sim::PoseFixReading& f : sen.arrived_fixes())
      est.Update({f.tick_measured, f.pose, f.has_heading, estimation::FixCovariance(f.pos_std, f.yaw_std)});
  } else {
    est.ObserveTruth(state_.tick, r.truth.pose);
  }
  const estimation::PoseEstimate e = est.Estimate();
  const Pose2& b = world_.scenario.robots[i].estimate_bias;
  r.belief = {e.pose.x + b.x, e.pose.y + b.y, e.pose.yaw + b.yaw};
  r.covariance = e.covariance;
  positions_[i] = r.truth.pose;
}

// Control: the controllers run on the beliefs (their rounds over the exchange); commands are held between steps.
void Simulation::Control() {
  const long long tick = state_.tick;
  if (tasks_pending_ && tick % control_every_ == 0) {
    DeliverTasks();
    if (failure_) return;
  }
  for (std::size_t i = 0; i < n_; ++i)
    inputs_[i] = {state_.t, tick / control_every_, state_.robots[i].belief, state_.robots[i].covariance};
  bool stepped = false;
  control::StepInfo info;
  if (ctl_.team_controller) {
    if (tick % control_every_ == 0) {
      if (auto fault = GuardTeamStep(*ctl_.team_controller, inputs_, commands_)) return Fail(*fault);
      stepped = true;
      info = {1, true, 0.0};
    }
  } else {
    stepped = exchange_->Advance(tick, inputs_, positions_, commands_);
    if (exchange_->fault()) return Fail(*exchange_->fault());
    info = exchange_->last();
  }
  if (!stepped) return;
  for (std::size_t i = 0; i < n_; ++i)
    if (!state_.robots[i].stopped) state_.robots[i].command = commands_[i];  // a stopped robot stays commanded to rest
  if (!ctl_.formation) return;
  if (ctl_.nash_gap) ctl_.nash_gap->AfterStep();
  ControlSimState& c = state_.control;
  c.stepped_once = true;
  c.last = info;
  ++c.steps;
  c.rounds_sum += info.rounds;
  c.rounds_max = std::max<long long>(c.rounds_max, info.rounds);
  if (!info.converged) ++c.not_converged_steps;
}

// Actuate: the command becomes wheel joint targets (saturated at the wheel limits).
void Simulation::Actuate() {
  parallel_->For(n_, [this](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      RobotSimState& r = state_.robots[i];
      Actuation a{r.drive_command, std::move(r.targets)};  // last tick's targets: their storage is reused
      plant_->Actuate(i, r.command, a);
      r.drive_command = a.executed;
      r.targets = std::move(a.targets);
      if (r.targets.saturated) ++r.saturated_ticks;
    }
  }, 8, kActuateRobotS);
}

// Record: the state at t into the metrics and to the observers.
void Simulation::Record() {
  const double t = state_.t;
  const bool formation = !paths_.empty();
  recorded_.tick = state_.tick;
  recorded_.t = t;
  recorded_.robots.clear();
  recorded_.s_ij.clear();
  recorded_.desired.clear();
  recorded_.error.clear();
  recorded_.edge_ids.clear();
  const int iter = ctl_.formation && state_.control.stepped_once ? state_.control.last.rounds : -1;
  for (std::size_t i = 0; i < n_; ++i) {
    const RobotSimState& r = state_.robots[i];
    const Pose2& p = r.truth.pose;
    const Eigen::Vector3d& e = r.truth_error.x;
    const bool est = has_estimates();
    recorded_.robots.push_back({p.x, p.y, p.yaw, est ? r.belief.x : kNaN, est ? r.belief.y : kNaN, est ? r.belief.yaw : kNaN,
                                formation ? e(0) : kNaN, formation ? e(1) : kNaN, formation ? e(2) : kNaN, iter, r.faults});
    if (formation)
      for (int c = 0; c < 3; ++c) metrics_.tracking[i][static_cast<std::size_t>(c)].Add(t, e(c));
    if (est) metrics_.estimation[i].Add(t, std::hypot(r.belief.x - p.x, r.belief.y - p.y));
    if (r.truth.wheels && t >= kSlipSettleS) {
      for (double slip : r.truth.wheels->wheel_slip) {
        metrics_.slip_max_abs[i] = std::max(metrics_.slip_max_abs[i], std::abs(slip));
        metrics_.slip_sum_sq[i] += slip * slip;
        ++metrics_.slip_count[i];
      }
    }
  }
  if (formation) {
    double worst = 0.0;
    for (const scenario::ActiveEdge& e : edges_) {  // the graph in force; without events the world's edges
      const auto k = static_cast<std::size_t>(e.id);
      const auto i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
      // Measured along the base path: the robots' progress sigma_i - sigma_j (eq. 10 on the circles).
      const control::ErrorState& ei = state_.robots[i].truth_error;
      const control::ErrorState& ej = state_.robots[j].truth_error;
      const double s_ij = path::ProgressDifference(paths_[i], ei.arc, ei.sigma, paths_[j], ej.arc, ej.sigma);
      const double err = s_ij - e.separation;
      metrics_.edges[k].Add(t, err);
      state_.edge_separation[k] = s_ij;
      state_.edge_error[k] = err;
      recorded_.s_ij.push_back(s_ij);
      recorded_.desired.push_back(e.separation);
      recorded_.error.push_back(err);
      recorded_.edge_ids.push_back(e.id);
      worst = std::max(worst, std::abs(err));
    }
    if (!edges_.empty()) metrics_.formation_error.Add(t, worst);
  }
  for (Observer* o : observers_) o->OnRecord(*this);
}

// Advance: the plant moves one step; the tick becomes k + 1; tipping is noted.
void Simulation::Advance() {
  parallel_->Execute([this] { plant_->Step(); });
  ++state_.tick;
  state_.t = static_cast<double>(state_.tick) * dt_;
  ReadTruth();
  for (std::size_t i = 0; i < n_; ++i) {
    RobotSimState& r = state_.robots[i];
    r.max_tilt = std::max(r.max_tilt, r.truth.tilt);
    if (r.truth.tipped && !r.tipped) {
      r.tipped = true;
      r.tipped_at = state_.t;
      const std::string& name = world_.scenario.robots[i].name;
      state_.warnings.push_back("robot '" + name + "' tipped over at t = " + std::to_string(r.tipped_at) + " s");
      Logger()->warn("robot '{}' tipped over at t = {:.3f} s (tilt {:.1f} deg)", name, r.tipped_at, r.truth.tilt * 57.29577951308232);
    }
  }
}

// Safety: every robot's command in force (commands_, the controller's or script's) through its CBF-QP filter,
// with its belief, the positions heard from the others' beacons (sent every beacon period; over the radio
// with comms:), and the map (safety_layer.hpp). Scripted robots have no estimator: they know their true pose
// (as their script does not need one).
void Simulation::Safety() {
  if (!safety_) return;
  const bool est = has_estimates();
  const Tick tick = state_.tick;
  auto own = [&](std::size_t i) -> const Pose2& { return est ? state_.robots[i].belief : state_.robots[i].truth.pose; };
  if (tick % safety_->beacon_ticks() == 0)
    for (std::size_t i = 0; i < n_; ++i) beliefs_[i] = own(i);
  safety_->Beacons(tick, beliefs_, truth_poses_);
  parallel_->For(n_, [&](std::size_t begin, std::size_t end) {  // captures this and own: no allocation per step
    for (std::size_t i = begin; i < end; ++i)
      if (!state_.robots[i].stopped)  // a stopped robot stays commanded to rest (robot_stop)
        state_.robots[i].command = safety_->Filter(i, state_.tick, own(i), commands_[i]);
  });
}

// Proximity: the step's contacts and the footprint distances at the new tick (proximity.hpp).
void Simulation::Proximity() { proximity_->Update(state_.t, dt_, truth_poses_, plant_->Contacts()); }

void Simulation::Step() {
  FORMSIM_ASSERT(!Done() && !failed(), "Simulation::Step after the last tick or a failure");
  using Clock = std::chrono::steady_clock;
  Clock::time_point t0 = Clock::now();
  auto lap = [&t0](double& stage) {  // adds the time since the last lap to `stage`
    const Clock::time_point t = Clock::now();
    stage += std::chrono::duration<double>(t - t0).count();
    t0 = t;
  };
  StageTimes& st = stage_times_;
  Control();
  lap(st.control);
  if (failure_) return;  // a controller broke the contract (controller_guard.hpp)
  Safety();
  lap(st.safety);
  Actuate();
  lap(st.actuate);
  if (state_.tick % record_every_ == 0) {
    Record();
    lap(st.record);
  }
  Advance();
  lap(st.physics);
  failure_ = health_ ? CheckHealth(*health_, *plant_->physics_world(), world_.scenario, state_.tick, *parallel_)
                     : CheckKinematicHealth(*plant_, kinematic_limits_, world_.scenario, state_.tick);
  lap(st.health);
  if (failure_) return;
  Proximity();
  lap(st.proximity);
  if (next_event_ < schedule_.size()) {
    ApplyEvents();
    lap(st.events);
  }
  UpdateTruthErrors();
  lap(st.errors);
  Sense();
  lap(st.sense);
}

void Simulation::StepUntil(double t_end) {
  while (!Done() && !failed() && state_.t < t_end) Step();
}

bool Simulation::Run(const std::atomic<bool>* stop) {
  while (!Done() && !failed()) {
    if (stop && stop->load(std::memory_order_relaxed)) break;
    Step();
  }
  const bool complete = Done() && !failed();
  Finish(complete);
  return complete;
}

void Simulation::Finish(bool complete) {
  if (finished_) return;
  finished_ = true;
  if (complete && state_.tick % record_every_ == 0) Record();
  for (Observer* o : observers_) o->OnFinish(*this, complete);
}

void Simulation::Fail(const ControllerFault& fault) {
  failure_ = FormatFault(fault, world_.scenario.robots[fault.robot].name);
  controller_exception_ = fault.exception;
}

// ---- Events (docs/events.md) ----

void Simulation::ApplyEvents() {
  while (next_event_ < schedule_.size() && schedule_[next_event_].tick <= state_.tick) ApplyEvent(schedule_[next_event_++]);
}

void Simulation::ApplyEvent(const ScheduledEvent& se) {
  const scenario::Scenario& sc = world_.scenario;
  const scenario::Event& ev = sc.events[se.index];
  state_.events.push_back({se.index, state_.tick, state_.t});
  Logger()->info("t = {:.4g} s: event {} ({})", state_.t, scenario::EventLabel(sc, se.index), scenario::ActionKey(ev.action));
  if (const auto* fc = std::get_if<scenario::FormationChange>(&ev.action)) {
    // The graph in force from this tick: the metrics and formation.csv at once, the controllers at the next
    // control tick (DeliverTasks).
    edges_ = fc->after;
    std::vector<char> active(state_.edge_error.size(), 0);
    for (const scenario::ActiveEdge& e : edges_) active[static_cast<std::size_t>(e.id)] = 1;
    for (std::size_t k = 0; k < active.size(); ++k)
      if (!active[k]) state_.edge_separation[k] = state_.edge_error[k] = kNaN;
    tasks_pending_ = true;
    tasks_changed_at_ = state_.t;
    return;
  }
  ApplyFault(ev.action);
}

// A fault: the plant, a robot's sensors, its controller or the radio change; nobody is told.
void Simulation::ApplyFault(const scenario::EventAction& a) {
  using namespace scenario;
  auto wheels = [&](int robot, WheelSide side, sim::WheelFault fault, unsigned bit) {
    const auto i = static_cast<std::size_t>(robot);
    const auto& drive = world_.models[i].drive;
    for (std::size_t k = 0; k < drive.wheels.size(); ++k) {
      const bool left = drive.wheels[k].side == sim::WheelSide::kLeft;
      if (side == WheelSide::kBoth || (side == WheelSide::kLeft) == left) plant_->SetWheelFault(i, k, fault);
    }
    state_.robots[i].faults |= bit;
  };
  if (const auto* m = std::get_if<MotorOff>(&a)) {
    wheels(m->robot, m->side, sim::WheelFault::kMotorOff, kFaultMotorOff);
  } else if (const auto* w = std::get_if<WheelStuck>(&a)) {
    wheels(w->robot, w->side, sim::WheelFault::kStuck, kFaultWheelStuck);
  } else if (const auto* l = std::get_if<WheelLimit>(&a)) {
    plant_->SetMaxWheelSpeed(static_cast<std::size_t>(l->robot), l->max_speed);
    state_.robots[static_cast<std::size_t>(l->robot)].faults |= kFaultWheelLimit;
  } else if (const auto* s = std::get_if<SensorSwitch>(&a)) {
    const auto i = static_cast<std::size_t>(s->robot);
    FORMSIM_ASSERT(!sensors_.empty(), "a sensor event needs the robots' sensors (the scenario checks it)");
    sim::RobotSensors& sen = *sensors_[i];
    unsigned bit = 0;
    switch (s->sensor) {
      case SensorKind::kEncoders: sen.SetEncodersOn(s->on); bit = kFaultEncoders; break;
      case SensorKind::kGyro: sen.SetGyroOn(s->on); bit = kFaultGyro; break;
      case SensorKind::kFixes: sen.SetFixesOn(s->on); bit = kFaultFixes; break;
    }
    if (s->on) state_.robots[i].faults &= ~bit;
    else state_.robots[i].faults |= bit;
  } else if (const auto* r = std::get_if<RobotStop>(&a)) {
    RobotSimState& rs = state_.robots[static_cast<std::size_t>(r->robot)];
    rs.stopped = true;
    rs.command = {};  // the drive is commanded to rest
    rs.faults |= kFaultStopped;
    if (exchange_) exchange_->SetSilent(static_cast<std::size_t>(r->robot));
  } else if (const auto* k = std::get_if<LinkSwitch>(&a)) {
    if (exchange_) exchange_->SetLinks(k->i, k->j, k->up);
    if (safety_) safety_->SetLinks(k->i, k->j, k->up);  // the beacons' radio too
    if (k->j < 0) {
      unsigned& f = state_.robots[static_cast<std::size_t>(k->i)].faults;
      f = k->up ? (f & ~unsigned(kFaultRadio)) : (f | kFaultRadio);
    }
  } else if (const auto* c = std::get_if<CommsChange>(&a)) {
    if (exchange_) exchange_->ChangeLinks(c->loss, c->latency);
    if (safety_) safety_->ChangeLinks(c->loss, c->latency);
  }
}

// A formation change reaches the controllers at a control tick, between exchange steps: each robot whose task
// changed is told (OnTaskChange; one that does not take it over is made anew), the exchange gets the new
// neighbour lists, and the Nash DMPC's convergence figure is computed for the new graph.
void Simulation::DeliverTasks() {
  tasks_pending_ = false;
  graph_changed_ = true;
  std::vector<control::RobotTask> tasks = base_tasks_;
  for (std::size_t i = 0; i < n_; ++i) tasks[i].initial_belief = state_.robots[i].belief;
  AddFormationEdges(edges_, tasks);
  if (ctl_.retask) tasks = ctl_.retask(tasks);
  auto same_edges = [](const control::RobotTask& a, const control::RobotTask& b, bool* same_neighbours) {
    bool same = a.edges.size() == b.edges.size();
    *same_neighbours = same;
    for (std::size_t k = 0; same && k < a.edges.size(); ++k) {
      const control::EdgeTask &x = a.edges[k], &y = b.edges[k];
      if (x.j != y.j) *same_neighbours = false;
      same = x.j == y.j && x.separation == y.separation && x.weight == y.weight;
    }
    return same;
  };
  control::TaskChange change;
  change.t = tasks_changed_at_;
  bool any_neighbours = false;
  for (std::size_t i = 0; i < n_; ++i) {
    bool same_neighbours = true;
    if (same_edges(tasks[i], ctl_.tasks[i], &same_neighbours)) continue;
    control::TaskChange ci = change;
    ci.neighbours = !same_neighbours;
    any_neighbours = any_neighbours || ci.neighbours;
    if (i >= ctl_.team.size()) continue;
    std::optional<ControllerFault> fault;  // checked like every controller call (controller_guard.hpp)
    GuardCall(fault, i, state_.control.steps, state_.t, "OnTaskChange", 0, [&]() -> std::optional<std::string> {
      ctl_.team[i]->OnTaskChange(tasks[i], ci);
      return std::nullopt;
    });
    if (fault) return Fail(*fault);
  }
  if (ctl_.team_controller) {
    change.neighbours = any_neighbours;
    std::optional<ControllerFault> fault;
    GuardCall(fault, 0, state_.control.steps, state_.t, "OnTaskChange", 0, [&]() -> std::optional<std::string> {
      if (ctl_.team_controller->OnTaskChange(tasks, change)) return std::nullopt;
      return "it did not take the formation change over (a team controller must)";
    });
    if (fault) {
      fault->team = true;
      fault->robot_known = false;
      return Fail(*fault);
    }
  }
  ctl_.tasks = std::move(tasks);
  if (exchange_ && !exchange_->SetTasks(ctl_.tasks)) return Fail(*exchange_->fault());
  if (ctl_.problem) spectral_radius_max_ = std::max(spectral_radius_max_, ctl_.problem->UpdateConvergence().spectral_radius);
}

control::Figures Simulation::ControllerFigures() const {
  control::Figures f;
  if (ctl_.problem && !ctl_.team_controller) f.push_back({"spectral_radius", ctl_.problem->convergence().spectral_radius});
  if (ctl_.problem && !ctl_.team_controller && graph_changed_) f.push_back({"spectral_radius_max", spectral_radius_max_});
  if (ctl_.nash_gap)
    for (auto& x : ctl_.nash_gap->Report()) f.push_back(x);
  if (ctl_.team_controller) {
    for (auto& x : GuardReport(*ctl_.team_controller, state_.control.steps, state_.t)) f.push_back(x);
    return f;
  }
  // the robot controllers' figures, made into the team's (figures.hpp)
  for (auto& x : control::AggregateOverTeam(RobotFigures())) f.push_back(std::move(x));
  return f;
}

std::vector<control::Figures> Simulation::RobotFigures() const {
  std::vector<control::Figures> reports;
  for (std::size_t i = 0; i < ctl_.team.size(); ++i)
    reports.push_back(GuardReport(*ctl_.team[i], i, state_.control.steps, state_.t, world_.scenario.robots[i].name));
  return reports;
}

}  // namespace formsim::runner
