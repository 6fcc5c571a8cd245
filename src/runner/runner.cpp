#include "formsim/runner/runner.hpp"

#include "formsim/runner/parallel.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>

#include "formsim/runner/controller_registry.hpp"
#include "formsim/runner/run_writer.hpp"
#include "health_hook.hpp"
#include "formsim/runner/settings.hpp"
#include "formsim/sim/urdf_loader.hpp"

namespace formsim::runner {

PreparedWorld Prepare(const std::string& world_path, const std::vector<scenario::Override>& overrides) {
  PreparedWorld pw;
  pw.scenario = scenario::LoadScenario(world_path, overrides);
  const std::string& sc_file = scenario::ValuesFile(pw.scenario);
  Diagnostics diags;
  for (const auto& r : pw.scenario.robots) {
    sim::ModelOptions opt;
    opt.model_paths = pw.scenario.model_paths;
    opt.left_wheels = r.left_wheels;
    opt.right_wheels = r.right_wheels;
    opt.wheels_location = r.wheels_location;
    opt.wheel_radius = r.wheel_radius;
    opt.track = r.track;
    opt.max_torque = r.max_torque;
    opt.max_speed = r.max_speed;
    opt.motor_lag = r.motor_lag;
    opt.max_acceleration = r.motor_max_acceleration;
    opt.location = r.location;
    try {
      pw.models.push_back(sim::LoadRobotModel(r.urdf, opt));
    } catch (const InputError& e) {
      // The URDF's own place, and the world's line that named it.
      const SourceLocation& u = r.urdf_location;
      const std::string from = " (the URDF of robots[" + std::to_string(pw.models.size()) + "].urdf at " + u.file + ":" +
                               std::to_string(u.line) + ":" + std::to_string(u.column) + ")";
      for (const auto& d : e.diagnostics()) diags.Error(d.where, d.where.file == sc_file ? d.message : d.message + from);
      pw.models.emplace_back();  // keeps models[k] aligned with robots[k] for the messages that follow
      continue;
    }
    const sim::RobotModel& m = pw.models.back();
    for (const auto& [link, spec] : r.link_surfaces) {
      if (std::find(m.links.begin(), m.links.end(), link) == m.links.end())
        diags.Error(r.links_location, "friction override for link '" + link + "', which " + r.urdf + " does not have");
    }
  }
  const auto& sc = pw.scenario;
  if (!diags.HasErrors()) CheckStartOverlaps(pw, ToPhysics(sc.physics), diags);
  if (sc.controller.enabled) {
    if (sc.comms.enabled && sc.formation.virtual_vehicle == scenario::VirtualVehicle::kTrajectory)
      diags.Error(sc.comms_location, "the message-based Nash rounds ('comms') support virtual_vehicle: path_following only");
    if (sc.estimator == scenario::EstimatorKind::kEkf) {
      try {
        sim::ValidateSensorDef(ToSensorDef(sc.sensors), sc.physics.dt, "sensors");
      } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
          SourceLocation where = sc.sensors_location;
          where.key = d.where.key;
          diags.Error(where, d.message);
        }
      }
    }
    // The controller's own validation names parameters (Q[1], radii[0], ...): point each at the world's place.
    const Diagnostics problems = control::ValidateParams(ControllerParams(sc, pw.models), scenario::ValuesFile(sc));
    for (const auto& d : problems.All()) {
      const std::string& key = d.where.key;
      SourceLocation where = sc.controller_location;
      where.key = "controller." + key;
      const auto open = key.find('['), close = key.find(']');
      if (open != std::string::npos && close != std::string::npos) {
        const std::string name = key.substr(0, open);
        const std::size_t i = std::strtoul(key.c_str() + open + 1, nullptr, 10);
        const bool per_robot = i < sc.robots.size() && ((name == "Q" && sc.robots[i].q) || (name == "S" && sc.robots[i].s) || name == "radii");
        if (per_robot) {
          where = sc.robots[i].location;
          where.key = "robots[" + std::to_string(i) + "]." + (name == "radii" ? "path_radius" : name);
        } else if (name == "Q" || name == "S") {
          where = name == "Q" ? sc.controller_q_location : sc.controller_s_location;
          where.key = "controller." + name;
        }
      }
      diags.Error(where, "controller: " + d.message);
    }
  }
  CheckControllerSection(sc, diags);  // the type, the keys it takes, its own checks (controller_registry.hpp)
  // A plug-in is opened and its controllers built once here, so that a bad library, a missing entry symbol,
  // an ABI mismatch or a refused parameter is an input error before anything runs or is written.
  if (!diags.HasErrors() && sc.controller.enabled && ControllerTypeOf(sc).build_to_check) {
    std::vector<Pose2> starts;
    for (const auto& r : sc.robots) starts.push_back(r.start);
    try {
      MakeControllers(pw, starts);
    } catch (const InputError& e) {
      for (const auto& d : e.diagnostics()) diags.Error(d.where, d.message);
    }
  }
  if (!diags.HasErrors()) pw.warnings = CheckWorld(sc, pw.models, diags);
  diags.ThrowIfErrors();
  return pw;
}

namespace {

// Forwards each record tick to RunOptions::on_record (a live renderer, a test).
class RecordCallback final : public Observer {
 public:
  explicit RecordCallback(const std::function<void(const RecordedTick&)>& f) : f_(f) {}
  void OnRecord(const Simulation& sim) override { f_(sim.last_record()); }

 private:
  const std::function<void(const RecordedTick&)>& f_;
};

}  // namespace

namespace {
RunResult RunSimulation(Simulation& sim, const RunOptions& options, std::chrono::steady_clock::time_point setup0);
}  // namespace

RunResult Run(const PreparedWorld& world, const RunOptions& options) {
  const auto setup0 = std::chrono::steady_clock::now();
  Simulation sim(world);
  return RunSimulation(sim, options, setup0);
}

RunResult Run(Simulation& sim, const RunOptions& options) {
  return RunSimulation(sim, options, std::chrono::steady_clock::now());
}

namespace {

// The loop of Run: `setup0` is when building the simulation began (its set-up time counts from there).
RunResult RunSimulation(Simulation& sim, const RunOptions& options, std::chrono::steady_clock::time_point setup0) {
  const PreparedWorld& world = sim.world();
  FORMSIM_ASSERT(sim.tick() == 0, "runner::Run: the simulation has stepped already");
  sim.SetThreads(options.threads);
  RunWriter writer(sim, options.out_dir);
  sim.AddObserver(&writer);
  RecordCallback forward(options.on_record);
  if (options.on_record) sim.AddObserver(&forward);

  const auto wall0 = std::chrono::steady_clock::now();
  const double setup = options.prepare_time + std::chrono::duration<double>(wall0 - setup0).count();
  const long long total = sim.total_ticks();
  const long long progress_every = std::max<long long>(1, total / 100);
  while (!sim.Done() && !sim.failed()) {
    if (options.stop && options.stop->load(std::memory_order_relaxed)) break;
    const long long tick = sim.tick();
    sim.Step();
    if (options.progress && tick % progress_every == 0) options.progress(static_cast<double>(tick) / static_cast<double>(total));
  }
  const bool complete = sim.Done() && !sim.failed();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  sim.Finish(complete);
  if (options.progress) options.progress(complete ? 1.0 : static_cast<double>(sim.tick()) / static_cast<double>(total));

  std::vector<std::string> warnings = world.scenario.warnings;
  for (const auto& m : world.models)
    for (const auto& w : m.warnings) warnings.push_back(w);
  for (const auto& w : world.warnings) warnings.push_back(w.Format());
  for (const auto& w : sim.state().warnings) warnings.push_back(w);
  const std::string status = sim.failed() ? "failed" : complete ? "complete" : "interrupted";
  RunResult result;
  result.summary = Summarize(sim, status, {wall, setup, sim.parallel().threads()}, std::move(warnings));
  result.judgement = Judge(result.summary, world.scenario.expect);
  writer.Write(result.summary, result.judgement);
  return result;
}

}  // namespace

}  // namespace formsim::runner
