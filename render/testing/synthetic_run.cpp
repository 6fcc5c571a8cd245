#include "synthetic_run.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>

#include "formsim/core/atomic_file.hpp"

namespace formsim::render::testing {
namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kOmega = 0.5;         // angular rate on every circle [rad/s]
constexpr double kSettleS = 4.0;       // convergence time constant [s]
constexpr double kBaseRadiusM = 1.0;   // base path radius R [m]
constexpr double kPhaseStepRad = kPi / 6.0;

SceneRobot Robot(int id, std::array<double, 3> color) {
  SceneRobot r;
  r.id = id;
  char name[16];
  std::snprintf(name, sizeof name, "r%d", id + 1);
  r.name = name;
  r.color = color;
  SceneVisual chassis;
  chassis.role = "chassis";
  chassis.type = SceneVisual::Type::kBox;
  chassis.size = {0.30, 0.25, 0.10};
  chassis.pose = {-0.03, 0.0, 0.08, 0, 0, 0};
  r.visuals.push_back(chassis);
  for (int side = -1; side <= 1; side += 2) {
    SceneVisual w;
    w.role = "wheel";
    w.type = SceneVisual::Type::kCylinder;
    w.radius = 0.05;
    w.length = 0.03;
    w.pose = {0.0, 0.15 * side, 0.05, -kPi / 2, 0, 0};
    r.visuals.push_back(w);
  }
  SceneVisual caster;
  caster.role = "caster";
  caster.type = SceneVisual::Type::kSphere;
  caster.radius = 0.025;
  caster.pose = {-0.14, 0.0, 0.025, 0, 0, 0};
  r.visuals.push_back(caster);
  return r;
}

std::array<double, 3> Palette(int k) {
  static constexpr std::array<std::array<double, 3>, 8> kColors = {{{0.89, 0.29, 0.20},
                                                                     {0.13, 0.47, 0.80},
                                                                     {0.16, 0.63, 0.35},
                                                                     {0.58, 0.36, 0.75},
                                                                     {0.95, 0.60, 0.10},
                                                                     {0.10, 0.65, 0.70},
                                                                     {0.85, 0.35, 0.60},
                                                                     {0.50, 0.50, 0.20}}};
  return kColors[static_cast<std::size_t>(k) % kColors.size()];
}

std::string G(double v) {
  if (std::isnan(v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

RunData MakeSyntheticRun(const SyntheticRunOptions& o) {
  RunData run;
  run.dir = "<synthetic>";
  run.info = {kRunFormatVersion, "complete", o.dt_s, "synthetic"};
  const int n = o.robots;
  std::vector<double> radius(static_cast<std::size_t>(n)), phase(static_cast<std::size_t>(n)),
      offset(static_cast<std::size_t>(n)), radial(static_cast<std::size_t>(n));
  double max_r = 0.0;
  for (int k = 0; k < n; ++k) {
    const auto K = static_cast<std::size_t>(k);
    run.scene.robots.push_back(Robot(k, Palette(k)));
    if (n <= 3) {
      radius[K] = 1.0 + 0.5 * k;
      phase[K] = -kPhaseStepRad * k;
    } else {  // rings of 10 robots
      radius[K] = 1.0 + 0.5 * (k / 10);
      phase[K] = -2.0 * kPi / 10.0 * (k % 10) - 0.1 * (k / 10);
    }
    offset[K] = 0.35 * std::sin(1.7 * k + 0.4);   // initial phase error [rad]
    radial[K] = 0.25 * std::cos(2.3 * k + 0.2);   // initial radial error [m]
    max_r = std::max(max_r, radius[K] + std::abs(radial[K]));
    run.scene.paths.push_back({k, {0.0, 0.0}, radius[K]});
  }
  for (int k = 0; k + 1 < n; ++k) {
    const double dphi = phase[static_cast<std::size_t>(k)] - phase[static_cast<std::size_t>(k + 1)];
    run.scene.edges.push_back({k, k + 1, kBaseRadiusM * dphi});
  }
  run.scene.bounds_min = {-max_r, -max_r};
  run.scene.bounds_max = {max_r, max_r};

  const auto steps = static_cast<std::int64_t>(std::llround(o.duration_s / o.dt_s));
  for (std::int64_t tick = 0; tick <= steps; tick += o.record_every) {
    TickSample s;
    s.tick = tick;
    s.t = static_cast<double>(tick) * o.dt_s;
    const double decay = std::exp(-s.t / kSettleS);
    std::vector<double> theta(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const auto K = static_cast<std::size_t>(k);
      theta[K] = kOmega * s.t + phase[K] + offset[K] * decay;
      const double r = radius[K] + radial[K] * decay * std::cos(0.8 * s.t);
      RobotSample rs;
      rs.x = r * std::cos(theta[K]);
      rs.y = r * std::sin(theta[K]);
      const double alpha = 0.3 * decay * std::sin(1.1 * s.t + k);
      rs.yaw = theta[K] + kPi / 2 + alpha;
      if (o.estimates) {
        rs.est_x = rs.x + 0.03 * std::sin(1.3 * s.t + k) + 0.06 * decay;
        rs.est_y = rs.y + 0.03 * std::cos(0.9 * s.t + 2 * k);
        rs.est_yaw = rs.yaw + 0.05 * std::sin(0.7 * s.t + k);
      }
      rs.x_e = -radius[K] * offset[K] * decay;
      rs.y_e = -(r - radius[K]);
      rs.alpha_e = -alpha;
      if (o.nash) rs.ctrl_iter = 2 + static_cast<int>(6.0 * decay) + static_cast<int>((tick / 24 + k) % 2);
      s.robots.push_back(rs);
    }
    for (const SceneEdge& e : run.scene.edges) {
      EdgeSample es;
      es.s_ij = kBaseRadiusM * (theta[static_cast<std::size_t>(e.i)] - theta[static_cast<std::size_t>(e.j)]);
      es.desired = e.desired_m;
      es.error = es.s_ij - es.desired;
      s.edges.push_back(es);
    }
    run.samples.push_back(std::move(s));
  }
  return run;
}

void WriteRunDirectory(const RunData& run, const std::string& dir, int format_version, const std::string& status) {
  using nlohmann::json;
  std::filesystem::create_directories(dir);
  const auto path = [&](const char* name) { return (std::filesystem::path(dir) / name).string(); };
  const double dt = run.info.dt_s;
  const double t_end = run.samples.empty() ? 0.0 : run.samples.back().t;

  json rj = {{"format_version", format_version},
             {"status", status},
             {"formsim_version", "synthetic"},
             {"world_file", "synthetic"},
             {"world_hash_fnv1a64", "0000000000000000"},
             {"seed", 1},
             {"dt_s", dt},
             {"steps", run.samples.empty() ? 0 : run.samples.back().tick},
             {"sim_time_s", t_end},
             {"wall_time_s", 0.0},
             {"real_time_factor", 0.0},
             {"warnings", json::array()}};
  WriteFileAtomically(path("run.json"), rj.dump(2) + "\n");

  json sj;
  sj["format_version"] = format_version;
  sj["robots"] = json::array();
  for (const SceneRobot& r : run.scene.robots) {
    json rob = {{"id", r.id}, {"name", r.name}, {"color", r.color}, {"visuals", json::array()}};
    for (const SceneVisual& v : r.visuals) {
      json vj = {{"role", v.role}, {"pose", v.pose}};
      switch (v.type) {
        case SceneVisual::Type::kBox: vj["type"] = "box", vj["size"] = v.size; break;
        case SceneVisual::Type::kCylinder: vj["type"] = "cylinder", vj["radius"] = v.radius, vj["length"] = v.length; break;
        case SceneVisual::Type::kSphere: vj["type"] = "sphere", vj["radius"] = v.radius; break;
        case SceneVisual::Type::kPolygon:
          vj["type"] = "polygon", vj["points"] = v.points, vj["z_min"] = v.z_min, vj["z_max"] = v.z_max;
          break;
      }
      rob["visuals"].push_back(vj);
    }
    sj["robots"].push_back(rob);
  }
  sj["paths"] = json::array();
  for (const ScenePath& p : run.scene.paths)
    sj["paths"].push_back({{"robot", p.robot}, {"type", "circle"}, {"center", p.center}, {"radius", p.radius}});
  sj["edges"] = json::array();
  for (const SceneEdge& e : run.scene.edges) sj["edges"].push_back({{"i", e.i}, {"j", e.j}, {"desired_m", e.desired_m}});
  sj["bounds"] = {{"min", run.scene.bounds_min}, {"max", run.scene.bounds_max}};
  WriteFileAtomically(path("scene.json"), sj.dump(2) + "\n");

  AtomicFile trace(path("trace.csv"));
  trace.Write(
      "tick,t,robot,x,y,yaw,z,roll,pitch,v,omega,est_x,est_y,est_yaw,cmd_v,cmd_omega,x_e,y_e,alpha_e,s,"
      "ctrl_iter,saturated,tipped,w0_cmd,w0_speed,w0_torque,w0_slip,w1_cmd,w1_speed,w1_torque,w1_slip\n");
  std::string line;
  for (const TickSample& s : run.samples)
    for (std::size_t k = 0; k < s.robots.size(); ++k) {
      const RobotSample& r = s.robots[k];
      line = std::to_string(s.tick) + "," + G(s.t) + "," + std::to_string(k) + "," + G(r.x) + "," + G(r.y) + "," +
             G(r.yaw) + ",0.05,0,0,,," + G(r.est_x) + "," + G(r.est_y) + "," + G(r.est_yaw) + ",,," + G(r.x_e) +
             "," + G(r.y_e) + "," + G(r.alpha_e) + ",," + (r.ctrl_iter >= 0 ? std::to_string(r.ctrl_iter) : "") +
             ",0,0,,,,,,,,\n";
      trace.Write(line);
    }
  trace.Commit();

  if (!run.scene.edges.empty()) {
    AtomicFile f(path("formation.csv"));
    f.Write("tick,t,edge,i,j,s_ij,desired,error\n");
    for (const TickSample& s : run.samples)
      for (std::size_t k = 0; k < s.edges.size(); ++k) {
        const SceneEdge& e = run.scene.edges[k];
        f.Write(std::to_string(s.tick) + "," + G(s.t) + "," + std::to_string(k) + "," + std::to_string(e.i) + "," +
                std::to_string(e.j) + "," + G(s.edges[k].s_ij) + "," + G(s.edges[k].desired) + "," +
                G(s.edges[k].error) + "\n");
      }
    f.Commit();
  }
}

}  // namespace formsim::render::testing
