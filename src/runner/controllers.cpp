#include "formsim/runner/controllers.hpp"

#include <algorithm>
#include <chrono>

#include "formsim/control/centralized.hpp"
#include "formsim/control/nash_robot.hpp"
#include "formsim/runner/controller_registry.hpp"
#include "formsim/runner/formation_geometry.hpp"
#include "formsim/runner/plugin.hpp"
#include "formsim/sim/diff_drive.hpp"
#include "formsim/sim/physics_world.hpp"

namespace formsim::runner {
namespace {

// A world-file weight matrix as an N x N Eigen matrix (the scenario has checked its size).
template <int N>
Eigen::Matrix<double, N, N> ToMatrix(const scenario::MatrixSpec& m) {
  Eigen::Matrix<double, N, N> out;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) out(r, c) = m(r, c);
  return out;
}

// Scripted commands (no formation controller): each robot's segment at t, every physics tick. Sends nothing.
class ScriptedController final : public control::RobotController {
 public:
  explicit ScriptedController(const scenario::Script& script) : script_(script) {}
  bool Begin(const control::ControlInput& in, control::Message&) override {
    t_ = in.t;
    return false;
  }
  control::RoundOutput Round(int, std::span<const control::Heard>, control::Message&) override { return {true, 0.0, false}; }
  control::Command Decide() override {
    control::Command c;
    double a = 0.0, b = 0.0;  // after the last segment the robot stops
    for (const auto& seg : script_.segments) {
      if (t_ < seg.until) {
        a = seg.a;
        b = seg.b;
        break;
      }
    }
    if (script_.kind == scenario::Script::Kind::kWheelSpeeds) {
      c.kind = control::Command::Kind::kWheelSpeeds;
      c.left = a;
      c.right = b;
    } else {
      c.twist = {a, b};
    }
    return c;
  }

 private:
  const scenario::Script& script_;
  double t_ = 0.0;
};

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// A robot controller with its calls timed and its sends counted (ControllerMeter).
// A task change the controller does not take over makes it anew from `remake`.
class MeteredController final : public control::RobotController {
 public:
  MeteredController(std::unique_ptr<control::RobotController> inner, std::shared_ptr<ControllerMeter> meter, std::size_t robot,
                    int fanout, ControllerFactory remake)
      : inner_(std::move(inner)), meter_(std::move(meter)), robot_(robot), fanout_(fanout), remake_(std::move(remake)) {}
  int MaxRounds() const override { return inner_->MaxRounds(); }
  bool Begin(const control::ControlInput& in, control::Message& out) override {
    step_ = in.step;
    const auto t0 = Clock::now();
    const bool send = inner_->Begin(in, out);
    meter_->Add(step_, Seconds(t0, Clock::now()));
    if (send) meter_->AddSent(robot_, fanout_);
    return send;
  }
  control::RoundOutput Round(int r, std::span<const control::Heard> heard, control::Message& out) override {
    const auto t0 = Clock::now();
    const control::RoundOutput o = inner_->Round(r, heard, out);
    meter_->Add(step_, Seconds(t0, Clock::now()));
    if (o.send) meter_->AddSent(robot_, fanout_);
    return o;
  }
  control::Command Decide() override {
    const auto t0 = Clock::now();
    const control::Command c = inner_->Decide();
    meter_->Add(step_, Seconds(t0, Clock::now()));
    return c;
  }
  control::Figures Report() const override { return inner_->Report(); }
  bool OnTaskChange(const control::RobotTask& task, const control::TaskChange& change) override {
    fanout_ = static_cast<int>(task.edges.size());
    if (inner_->OnTaskChange(task, change)) return true;
    FORMSIM_ASSERT(static_cast<bool>(remake_), "a controller that does not take its new task over needs a factory to be made anew");
    std::unique_ptr<control::RobotController> fresh = remake_(task);
    FORMSIM_ASSERT(fresh != nullptr, "the controller factory returned no controller for the new task");
    inner_ = std::move(fresh);
    return true;
  }

 private:
  std::unique_ptr<control::RobotController> inner_;
  std::shared_ptr<ControllerMeter> meter_;
  std::size_t robot_;
  int fanout_;
  ControllerFactory remake_;
  long long step_ = 0;
};

class MeteredTeamController final : public control::TeamController {
 public:
  MeteredTeamController(std::unique_ptr<control::TeamController> inner, std::shared_ptr<ControllerMeter> meter)
      : inner_(std::move(inner)), meter_(std::move(meter)) {}
  void Step(std::span<const control::ControlInput> in, std::span<control::Command> out) override {
    const auto t0 = Clock::now();
    inner_->Step(in, out);
    meter_->Add(steps_++, Seconds(t0, Clock::now()));
  }
  control::Figures Report() const override { return inner_->Report(); }
  bool OnTaskChange(std::span<const control::RobotTask> tasks, const control::TaskChange& change) override {
    return inner_->OnTaskChange(tasks, change);
  }

 private:
  std::unique_ptr<control::TeamController> inner_;
  std::shared_ptr<ControllerMeter> meter_;
  long long steps_ = 0;
};

}  // namespace

void ControllerMeter::AddSent(std::size_t robot, long long messages) {
  const std::lock_guard<std::mutex> lock(mutex);
  messages_sent += messages;
  sent_by_robot[robot] += messages;
}

void ControllerMeter::Add(long long step, double seconds) {
  const std::lock_guard<std::mutex> lock(mutex);
  if (step != current_step || step_seconds.empty()) {
    step_seconds.push_back(0.0);
    current_step = step;
  }
  step_seconds.back() += seconds;
}

double ControllerMeter::MedianMicroseconds() const {
  if (step_seconds.empty()) return 0.0;
  std::vector<double> v = step_seconds;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return 1e6 * v[v.size() / 2];
}

double ControllerMeter::MeanMicroseconds() const {
  double sum = 0.0;
  for (double x : step_seconds) sum += x;
  return step_seconds.empty() ? 0.0 : 1e6 * sum / static_cast<double>(step_seconds.size());
}

void MeterControllers(ControllerSet& set) {
  set.meter = std::make_shared<ControllerMeter>();
  set.meter->sent_by_robot.assign(set.team.size(), 0);
  for (std::size_t i = 0; i < set.team.size(); ++i) {
    const int fanout = i < set.tasks.size() ? static_cast<int>(set.tasks[i].edges.size()) : 0;
    set.team[i] = std::make_unique<MeteredController>(std::move(set.team[i]), set.meter, i, fanout, set.remake);
  }
  if (set.team_controller)
    set.team_controller = std::make_unique<MeteredTeamController>(std::move(set.team_controller), set.meter);
}

control::DmpcParams ControllerParams(const scenario::Scenario& sc, std::span<const sim::RobotModel> models) {
  const auto& c = sc.controller;
  control::DmpcParams p;
  p.N = static_cast<int>(sc.robots.size());
  for (const auto& r : sc.robots) {
    p.Q.push_back(ToMatrix<3>(r.q.value_or(c.q)));
    p.S.push_back(ToMatrix<2>(r.s.value_or(c.s)));
  }
  p.T = c.period;
  if (sc.formation.paper_circle) {  // the paper's circles: radii, R and omega_r, as eq. 8-19 write them
    for (const auto& r : sc.robots) p.radii.push_back(r.path_radius > 0.0 ? r.path_radius : sc.formation.base_radius - (sc.formation.omega_r < 0 ? -r.offset : r.offset));
    p.R_base = sc.formation.base_radius;
    p.omega_r = sc.formation.omega_r;
  } else if (sc.formation.base) {  // any other path: each robot's reference where its controller starts
    const FormationGeometry g = MakeFormationGeometry(sc);
    for (std::size_t i = 0; i < sc.robots.size(); ++i) {
      const bool traj = sc.formation.virtual_vehicle == scenario::VirtualVehicle::kTrajectory;
      const double at = traj ? g.reference_sigma0[i] : g.start_sigma[i];
      control::StepReference step;
      control::ReferenceSchedule(g.paths[i], g.reference, at, 0.0, p.T, std::span<control::StepReference>(&step, 1));
      p.nominal.push_back({step, control::Gains(g.paths[i], g.reference, at, 0.0, p.T)});
    }
  }
  p.P = c.prediction_horizon;
  p.M = c.control_horizon;
  for (const auto& e : sc.formation.edges) {
    p.couplings.push_back({e.i, e.j, e.weight, e.separation});
    p.couplings.push_back({e.j, e.i, e.weight, -e.separation});
  }
  p.tail = c.tail == scenario::PredictionTail::kHold ? control::Tail::kHold : control::Tail::kZero;
  // auto: the paper's eq. 12 where it holds (every robot on a circle), first order in the speed elsewhere.
  const bool circles = sc.formation.paper_circle || (sc.formation.base && sc.formation.base->kind() == path::Kind::kCircle);
  switch (c.arc_progress) {
    case scenario::ArcProgressModel::kAuto: p.arc_progress = circles ? control::ArcProgress::kOmega : control::ArcProgress::kSpeed; break;
    case scenario::ArcProgressModel::kOmega: p.arc_progress = control::ArcProgress::kOmega; break;
    case scenario::ArcProgressModel::kSpeed: p.arc_progress = control::ArcProgress::kSpeed; break;
  }
  p.eps = c.eps;
  p.max_iter = c.max_iter;
  if (const auto& k = c.constraints; k.enabled) {  // the same limits for every robot
    for (std::size_t i = 0; i < sc.robots.size(); ++i) {
      control::InputConstraints lim;
      if (k.v) { lim.v_min = (*k.v)[0]; lim.v_max = (*k.v)[1]; }
      if (k.min_forward_speed) lim.v_min = std::max(lim.v_min, *k.min_forward_speed);
      if (k.omega) { lim.omega_min = (*k.omega)[0]; lim.omega_max = (*k.omega)[1]; }
      if (k.wheels) {
        const sim::DriveModel* d = i < models.size() ? &models[i].drive : nullptr;
        lim.wheel_radius = d ? d->wheel_radius : 0.0;
        lim.track = d ? d->track : 0.0;
        lim.wheel_speed_max = k.wheel_speed_max.value_or(d ? d->max_speed : 0.0);
      }
      if (k.accel_v) lim.accel_v = *k.accel_v;
      if (k.accel_omega) lim.accel_omega = *k.accel_omega;
      p.constraints.push_back(lim);
    }
  }
  return p;
}

std::vector<control::RobotTask> RobotTasks(const PreparedWorld& world, std::span<const Pose2> initial) {
  const scenario::Scenario& sc = world.scenario;
  const std::size_t n = sc.robots.size();
  std::vector<control::RobotTask> tasks(n);
  FormationGeometry g;
  if (sc.formation.enabled) g = MakeFormationGeometry(sc);
  for (std::size_t i = 0; i < n; ++i) {
    control::RobotTask& t = tasks[i];
    const sim::DriveModel& d = world.models[i].drive;
    t.id = static_cast<RobotId>(i);
    t.team_size = static_cast<int>(n);
    if (sc.formation.enabled) {
      t.path = g.paths[i];
      t.reference = g.reference;
      t.reference_sigma0 = g.reference_sigma0[i];
    }
    t.trajectory = sc.formation.virtual_vehicle == scenario::VirtualVehicle::kTrajectory;
    t.period = sc.controller.enabled ? sc.controller.period : sc.physics.dt;
    t.drive = {d.wheel_radius, d.track, d.max_speed, d.max_acceleration};
    t.initial_belief = initial[i];
    for (const scenario::ObstacleSpec& o : sc.obstacles)
      for (geom::Convex2& f : o.body.Footprints()) t.obstacles.push_back(std::move(f));
    t.footprint = sim::RobotFootprint(world.models[i], sc.physics.sphere_wheels);
  }
  AddFormationEdges(sc, tasks);
  return tasks;
}

void AddFormationEdges(std::span<const scenario::ActiveEdge> edges, std::vector<control::RobotTask>& tasks) {
  for (const auto& e : edges) {
    const auto i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
    tasks[i].edges.push_back({e.j, e.separation, e.weight, tasks[j].path});
    tasks[j].edges.push_back({e.i, -e.separation, e.weight, tasks[i].path});
  }
}

void AddFormationEdges(const scenario::Scenario& sc, std::vector<control::RobotTask>& tasks) {
  // Edges in world order, each seen from both ends (s^R_ji = -s^R_ij).
  for (const auto& e : sc.formation.edges) {
    const auto i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
    tasks[i].edges.push_back({e.j, e.separation, e.weight, tasks[j].path});
    tasks[j].edges.push_back({e.i, -e.separation, e.weight, tasks[i].path});
  }
}

std::string PythonControllerError(const scenario::Scenario& sc) {
  return "controller type 'python' (class '" + sc.controller.python_class +
         "') runs only from Python: formsim.run(formsim.load_world(\"" + sc.file +
         "\"), out=...) or formsim.Simulation(world) (docs/python.md); formsim run does not embed Python";
}

ControllerSet MakeControllers(const PreparedWorld& world, std::span<const Pose2> initial) {
  const scenario::Scenario& sc = world.scenario;
  ControllerSet set;
  set.tasks = RobotTasks(world, initial);
  if (!sc.controller.enabled) {
    set.type = "scripted";
    set.period = sc.physics.dt;
    for (const auto& r : sc.robots) set.team.push_back(std::make_unique<ScriptedController>(r.script));
    return set;
  }
  set.formation = true;
  set.type = sc.controller.type;
  set.period = sc.controller.period;
  const ControllerTypeDef* type = FindControllerType(sc.controller.type);
  if (!type) throw InputError(sc.controller.type_location, "controller type '" + sc.controller.type + "' is not built into this formsim");
  type->make(world, set);
  MeterControllers(set);
  return set;
}

}  // namespace formsim::runner
