#include "formsim/runner/runner.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "formsim/core/atomic_file.hpp"
#include "formsim/core/hash.hpp"
#include "formsim/core/version.hpp"
#include "formsim/runner/csv.hpp"
#include "formsim/runner/scene.hpp"
#include "formsim/sim/diff_drive.hpp"
#include "formsim/sim/physics_world.hpp"
#include "formsim/sim/urdf_loader.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// Slip statistics leave out the first second: spin-up from rest is grip-limited and slips by design.
constexpr double kSlipSettleS = 1.0;
// Format version of the run directory (docs/run-directory.md).
constexpr int kRunFormatVersion = 1;

sim::SurfaceMaterial ToMaterial(const scenario::SurfaceSpec& s) { return {s.lateral, s.rolling, s.spinning, s.restitution}; }

sim::PhysicsSettings ToPhysics(const scenario::PhysicsSpec& p) {
  sim::PhysicsSettings s;
  s.dt = p.dt;
  s.gravity = Eigen::Vector3d(p.gravity[0], p.gravity[1], p.gravity[2]);
  s.solver = p.solver == "pgs" ? sim::SolverKind::kPgs : sim::SolverKind::kMlcpDantzig;
  s.solver_iterations = p.solver_iterations;
  s.global_cfm = p.global_cfm;
  s.erp = p.erp;
  s.contact_breaking_threshold = p.contact_breaking_threshold;
  s.warm_starting = p.warm_starting;
  s.max_joint_speed = p.max_joint_speed;
  s.sphere_wheels = p.sphere_wheels;
  s.tip_angle = p.tip_angle;
  return s;
}

sim::RobotSurfaces ToSurfaces(const scenario::RobotSpec& r) {
  sim::RobotSurfaces s;
  s.wheel = ToMaterial(r.wheel_surface);
  s.caster = ToMaterial(r.caster_surface);
  s.body = ToMaterial(r.body_surface);
  for (const auto& [link, spec] : r.link_surfaces) s.per_link[link] = ToMaterial(spec);
  return s;
}

// The scripted command at time t: the segment in force, or a stop after the last one.
void ScriptAt(const scenario::Script& script, double t, double& a, double& b) {
  a = b = 0.0;
  for (const auto& seg : script.segments) {
    if (t < seg.until) {
      a = seg.a;
      b = seg.b;
      return;
    }
  }
}

const char* SideName(sim::WheelSide s) { return s == sim::WheelSide::kLeft ? "left" : "right"; }

}  // namespace

PreparedWorld Prepare(const std::string& world_path) {
  PreparedWorld pw;
  pw.scenario = scenario::LoadScenario(world_path);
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
    opt.location = r.location;
    try {
      pw.models.push_back(sim::LoadRobotModel(r.urdf, opt));
    } catch (const InputError& e) {
      for (const auto& d : e.diagnostics()) diags.Error(d.where, d.message);
      continue;
    }
    const sim::RobotModel& m = pw.models.back();
    for (const auto& [link, spec] : r.link_surfaces) {
      if (std::find(m.links.begin(), m.links.end(), link) == m.links.end())
        diags.Error(r.links_location, "friction override for link '" + link + "', which " + r.urdf + " does not have");
    }
  }
  diags.ThrowIfErrors();
  return pw;
}

RunResult Run(const PreparedWorld& world, const RunOptions& options) {
  const scenario::Scenario& sc = world.scenario;
  fs::create_directories(options.out_dir);
  const fs::path dir(options.out_dir);
  RunResult result;
  for (const auto& m : world.models)
    for (const auto& w : m.warnings) result.warnings.push_back(w);

  // run.json says "running" until the run ends, so a killed run is never mistaken for a finished one.
  Json run;
  run["format_version"] = kRunFormatVersion;
  run["status"] = "running";
  run["formsim_version"] = kVersion;
  run["world_file"] = sc.file;
  run["world_hash_fnv1a64"] = Fnv1a64Hex(sc.text);
  run["seed"] = sc.seed;
  run["dt_s"] = sc.physics.dt;
  WriteFileAtomically((dir / "run.json").string(), run.dump(2) + "\n");
  WriteFileAtomically((dir / "world.yaml").string(), sc.text);
  WriteFileAtomically((dir / "scene.json").string(), SceneJson(world) + "\n");

  sim::PhysicsWorld physics(ToPhysics(sc.physics), {ToMaterial(sc.ground.surface), sc.ground.contact_stiffness, sc.ground.contact_damping});
  const std::size_t n = sc.robots.size();
  std::size_t max_wheels = 0;
  for (std::size_t i = 0; i < n; ++i) {
    physics.AddRobot(world.models[i], sc.robots[i].start, ToSurfaces(sc.robots[i]));
    max_wheels = std::max(max_wheels, world.models[i].drive.wheels.size());
  }

  const double dt = sc.physics.dt;
  const long long total_ticks = std::llround(sc.duration / dt);
  const long long record_every =
      sc.output.trace_rate > 0 ? std::max<long long>(1, std::llround(1.0 / (sc.output.trace_rate * dt))) : 1;
  if (sc.output.trace_rate > 0 && std::abs(record_every * dt * sc.output.trace_rate - 1.0) > 1e-9)
    result.warnings.push_back(sc.file + ": warning: output.trace_rate " + std::to_string(sc.output.trace_rate) +
                              " Hz is not a whole number of physics steps; recording every " +
                              std::to_string(record_every) + " steps (" + std::to_string(1.0 / (record_every * dt)) + " Hz)");

  AtomicFile trace((dir / "trace.csv").string());
  std::string line =
      "tick,t,robot,x,y,yaw,z,roll,pitch,v,omega,est_x,est_y,est_yaw,cmd_v,cmd_omega,x_e,y_e,alpha_e,s,nash_iter,"
      "saturated,tipped";
  for (std::size_t k = 0; k < max_wheels; ++k) {
    const std::string w = "w" + std::to_string(k) + "_";
    line += "," + w + "cmd," + w + "speed," + w + "torque," + w + "slip";
  }
  trace.Write(line + "\n");

  result.robots.resize(n);
  std::vector<Twist2> cmd(n);
  std::vector<sim::WheelTargets> targets(n);
  std::vector<double> slip_sq(n, 0.0);
  std::vector<long long> slip_count(n, 0);
  for (std::size_t i = 0; i < n; ++i) result.robots[i].name = sc.robots[i].name;

  auto record = [&](long long tick) {
    const double t = tick * dt;
    line.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const sim::RobotState& s = physics.State(static_cast<int>(i));
      AppendNumber(line, tick);
      for (double v : {t}) line += ',', AppendNumber(line, v);
      line += ',';
      AppendNumber(line, static_cast<long long>(i));
      for (double v : {s.pose.x, s.pose.y, s.pose.yaw, s.robot_in_world.translation().z(), s.roll, s.pitch, s.twist.v, s.twist.omega})
        line += ',', AppendNumber(line, v);
      line += ",,,";  // est_x, est_y, est_yaw: no estimator yet
      for (double v : {cmd[i].v, cmd[i].omega}) line += ',', AppendNumber(line, v);
      line += ",,,,,";  // x_e, y_e, alpha_e, s, nash_iter: no controller yet
      line += targets[i].saturated ? ",1" : ",0";
      line += s.tipped ? ",1" : ",0";
      const std::size_t nw = s.wheel_speed.size();
      for (std::size_t k = 0; k < max_wheels; ++k) {
        if (k < nw) {
          for (double v : {targets[i].speeds.empty() ? 0.0 : targets[i].speeds[k], s.wheel_speed[k], s.wheel_torque[k], s.wheel_slip[k]})
            line += ',', AppendNumber(line, v);
        } else {
          line += ",,,,";
        }
        if (k < nw && t >= kSlipSettleS) {
          RobotRunStats& st = result.robots[i];
          st.max_abs_slip = std::max(st.max_abs_slip, std::abs(s.wheel_slip[k]));
          slip_sq[i] += s.wheel_slip[k] * s.wheel_slip[k];
          ++slip_count[i];
        }
      }
      line += '\n';
    }
    trace.Write(line);
  };

  const auto wall0 = std::chrono::steady_clock::now();
  const long long progress_every = std::max<long long>(1, total_ticks / 100);
  long long tick = 0;
  bool interrupted = false;
  for (; tick < total_ticks; ++tick) {
    if (options.stop && options.stop->load(std::memory_order_relaxed)) {
      interrupted = true;
      break;
    }
    const double t = tick * dt;
    // 1. command
    for (std::size_t i = 0; i < n; ++i) {
      const scenario::Script& script = sc.robots[i].script;
      const sim::DriveModel& drive = world.models[i].drive;
      double a, b;
      ScriptAt(script, t, a, b);
      if (script.kind == scenario::Script::Kind::kWheelSpeeds) {
        targets[i] = sim::SideSpeedsToWheelTargets(drive, a, b);
        cmd[i] = sim::SideSpeedsToTwist(drive, a * targets[i].scale, b * targets[i].scale);
      } else {
        targets[i] = sim::TwistToWheelTargets(drive, {a, b});
        cmd[i] = {a, b};
      }
    }
    // 2. record
    if (tick % record_every == 0) record(tick);
    // 3. actuate
    for (std::size_t i = 0; i < n; ++i) {
      physics.SetWheelCommands(static_cast<int>(i), targets[i].speeds);
      if (targets[i].saturated) ++result.robots[i].saturated_ticks;
    }
    // 4. step
    physics.Step();
    for (std::size_t i = 0; i < n; ++i) {
      const sim::RobotState& s = physics.State(static_cast<int>(i));
      RobotRunStats& st = result.robots[i];
      st.max_tilt = std::max(st.max_tilt, s.tilt);
      if (s.tipped && !st.tipped) {
        st.tipped = true;
        st.tipped_at = (tick + 1) * dt;
        result.warnings.push_back("robot '" + st.name + "' tipped over at t = " + std::to_string(st.tipped_at) + " s");
        spdlog::warn("robot '{}' tipped over at t = {:.3f} s (tilt {:.1f} deg)", st.name, st.tipped_at, s.tilt * 57.29577951308232);
      }
    }
    if (options.progress && tick % progress_every == 0) options.progress(static_cast<double>(tick) / total_ticks);
  }
  if (!interrupted && tick % record_every == 0) record(tick);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (options.progress) options.progress(interrupted ? static_cast<double>(tick) / total_ticks : 1.0);

  for (std::size_t i = 0; i < n; ++i)
    result.robots[i].rms_slip = slip_count[i] ? std::sqrt(slip_sq[i] / slip_count[i]) : 0.0;
  result.status = interrupted ? "interrupted" : "complete";
  result.steps = tick;
  result.sim_time = tick * dt;
  result.wall_time = wall;
  result.real_time_factor = wall > 0 ? result.sim_time / wall : 0.0;
  if (interrupted) trace.Abandon();
  else trace.Commit();

  run["status"] = result.status;
  run["steps"] = result.steps;
  run["sim_time_s"] = result.sim_time;
  run["wall_time_s"] = result.wall_time;
  run["real_time_factor"] = result.real_time_factor;
  run["trace_rate_hz"] = 1.0 / (record_every * dt);
  run["files"] = interrupted ? Json{{"trace", "trace.csv.partial"}} : Json{{"trace", "trace.csv"}};
  Json robots = Json::array();
  for (std::size_t i = 0; i < n; ++i) {
    const sim::RobotModel& m = world.models[i];
    const RobotRunStats& st = result.robots[i];
    Json wheels = Json::array();
    for (const auto& w : m.drive.wheels) wheels.push_back({{"joint", w.joint_name}, {"side", SideName(w.side)}, {"radius_m", w.radius}});
    robots.push_back({{"name", st.name},
                      {"urdf", sc.robots[i].urdf},
                      {"wheels", wheels},
                      {"wheel_radius_m", m.drive.wheel_radius},
                      {"track_m", m.drive.track},
                      {"max_torque_nm", m.drive.max_torque},
                      {"max_speed_radps", m.drive.max_speed},
                      {"saturated_ticks", st.saturated_ticks},
                      {"slip_rms", st.rms_slip},
                      {"slip_max_abs", st.max_abs_slip},
                      {"max_tilt_rad", st.max_tilt},
                      {"tipped", st.tipped},
                      {"tipped_at_s", st.tipped ? Json(st.tipped_at) : Json(nullptr)}});
  }
  run["robots"] = robots;
  run["warnings"] = result.warnings;
  WriteFileAtomically((dir / "run.json").string(), run.dump(2) + "\n");
  return result;
}

}  // namespace formsim::runner
