#include "formsim/runner/run_writer.hpp"

#include <sys/resource.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>

#include "formsim/core/hash.hpp"
#include "formsim/core/version.hpp"
#include "formsim/estimation/estimator.hpp"
#include "formsim/runner/csv.hpp"
#include "formsim/runner/exchange.hpp"
#include "formsim/runner/scene.hpp"
#include "formsim/sim/health.hpp"
#include "health_hook.hpp"
#include "formsim/sim/sensors.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// Set-up time, the end-to-end real-time factor (set-up + loop) beside the loop's, the threads and the peak
// resident memory of the process (getrusage; Linux reports kB), also per robot.
void AddCostFigures(Json& run, double sim_time, const RunTiming& timing, std::size_t robots) {
  run["setup_time_s"] = timing.setup_time;
  const double total = timing.setup_time + timing.wall_time;
  run["real_time_factor_end_to_end"] = total > 0 ? sim_time / total : 0.0;
  run["threads"] = timing.threads;
  rusage usage{};
  const double peak = getrusage(RUSAGE_SELF, &usage) == 0 ? static_cast<double>(usage.ru_maxrss) * 1024.0 : 0.0;
  run["peak_rss_bytes"] = peak;
  run["peak_rss_per_robot_bytes"] = robots ? peak / static_cast<double>(robots) : 0.0;
}

// Format version of the run directory (docs/run-directory.md).
constexpr int kRunFormatVersion = 1;

std::string TraceHeader(std::size_t max_wheels) {
  std::string line =
      "tick,t,robot,x,y,yaw,z,roll,pitch,v,omega,est_x,est_y,est_yaw,est_cov_xx,est_cov_xy,est_cov_yy,cmd_v,cmd_omega,"
      "x_e,y_e,alpha_e,s,ctrl_iter,msgs_sent,saturated,tipped";
  for (std::size_t k = 0; k < max_wheels; ++k) {
    const std::string w = "w" + std::to_string(k) + "_";
    line += "," + w + "cmd," + w + "speed," + w + "torque," + w + "slip";
  }
  return line + "\n";
}

void AppendCells(std::string& line, std::initializer_list<double> values) {
  for (double v : values) {
    line += ',';
    AppendNumber(line, v);
  }
}

Json StatsJson(const SeriesStats& s) {
  return {{"final", s.final_value},
          {"rms_last_10s", s.rms_window},
          {"max_last_10s", s.max_window},
          {"settle_time_s", s.settle_time ? Json(*s.settle_time) : Json(nullptr)}};
}

// The measured value of one expectation metric over the summary's edges or robots: the worst one, and
// whose it is. nullopt: the run has nothing to judge (e.g. no formation).
struct Measured {
  double value = 0.0;
  std::string whose;
};
std::optional<Measured> Measure(const Json& summary, const std::string& metric) {
  std::optional<Measured> worst;
  auto take = [&](double v, std::string whose) {
    if (!worst || v > worst->value) worst = Measured{v, std::move(whose)};
  };
  const auto edge = [](const Json& e) { return "edge " + e["i"].get<std::string>() + "-" + e["j"].get<std::string>(); };
  for (const Json& e : summary["edges"]) {
    const Json& f = e["formation_error_m"];
    if (metric == "formation_rms_max") take(f["rms_last_10s"].get<double>(), edge(e));
    if (metric == "formation_max") take(f["max_last_10s"].get<double>(), edge(e));
    if (metric == "formation_run_max") take(f["max_run"].get<double>(), edge(e));
    if (metric == "settle_time_max")
      take(f["settle_time_s"].is_null() ? std::numeric_limits<double>::infinity() : f["settle_time_s"].get<double>(), edge(e));
  }
  for (const Json& r : summary["robots"]) {
    const std::string whose = "robot " + r["name"].get<std::string>();
    if (metric == "y_e_rms_max" && r.contains("y_e_m")) take(r["y_e_m"]["rms_last_10s"].get<double>(), whose);
    if (metric == "alpha_e_rms_max" && r.contains("alpha_e_rad")) take(r["alpha_e_rad"]["rms_last_10s"].get<double>(), whose);
    if (metric == "estimation_error_rms_max" && r.contains("estimation_error_rms_m"))
      take(r["estimation_error_rms_m"].get<double>(), whose);
    if (metric == "saturated_ticks_max") take(r["saturated_ticks"].get<double>(), whose);
  }
  if (metric == "not_converged_steps_max" && summary.contains("controller"))
    take(summary["controller"]["not_converged_steps"].get<double>(), "controller");
  return worst;
}

// Checks every expectation against the summary; writes each result into `results` and returns the
// violations as one line each ("expect: formation_rms_max <= 0.01 m: edge r1-r2 measured 0.0123 m").
std::vector<std::string> CheckExpectations(const Json& summary, const std::vector<scenario::Expectation>& expect, Json& results) {
  std::vector<std::string> failures;
  results = Json::array();
  for (const auto& e : expect) {
    Json r{{"metric", e.metric}};
    std::string failure;
    if (e.metric == "verdict") {
      const std::string got = summary.contains("verdict") ? summary["verdict"]["status"].get<std::string>() : "none";
      const bool ok = got == "converged" || (e.verdict == "not_converged" && got == "not_converged");
      r["required"] = e.verdict;
      r["measured"] = got;
      r["passed"] = ok;
      if (!ok) failure = "expect: verdict " + e.verdict + ": the run's verdict is " + got;
    } else {
      const auto m = Measure(summary, e.metric);
      std::string unit;
      for (const auto& k : scenario::ExpectationMetrics())
        if (e.metric == k.name) unit = k.unit;
      r["limit"] = e.limit;
      r["measured"] = m ? Json(std::isfinite(m->value) ? Json(m->value) : Json("never")) : Json(nullptr);
      const bool ok = m && m->value <= e.limit;
      r["passed"] = ok;
      if (m) r["worst"] = m->whose;
      char buf[256];
      if (!m)
        std::snprintf(buf, sizeof buf, "expect: %s <= %g %s: this run has nothing to measure it on", e.metric.c_str(), e.limit, unit.c_str());
      else if (!std::isfinite(m->value))
        std::snprintf(buf, sizeof buf, "expect: %s <= %g %s: %s never settles", e.metric.c_str(), e.limit, unit.c_str(), m->whose.c_str());
      else
        std::snprintf(buf, sizeof buf, "expect: %s <= %g %s: %s measured %.6g %s", e.metric.c_str(), e.limit, unit.c_str(),
                      m->whose.c_str(), m->value, unit.c_str());
      if (!ok) failure = buf;
    }
    if (!failure.empty()) {
      const std::string where = e.location.line > 0 ? e.location.file + ":" + std::to_string(e.location.line) + ":" +
                                                          std::to_string(e.location.column) + ": "
                                                    : (e.location.key.empty() ? "" : e.location.key + ": ");
      failures.push_back(where + failure);
    }
    results.push_back(r);
  }
  return failures;
}

const char* SideName(sim::WheelSide s) { return s == sim::WheelSide::kLeft ? "left" : "right"; }

}  // namespace

RunWriter::RunWriter(const Simulation& sim, std::string dir) : dir_(std::move(dir)) {
  const scenario::Scenario& sc = sim.world().scenario;
  fs::create_directories(dir_);
  const fs::path d(dir_);
  // Outputs of an earlier run in this folder must not pose as this run's: remove them first.
  for (const char* f : {"run.json", "world.yaml", "scene.json", "trace.csv", "formation.csv", "summary.json"}) {
    std::error_code ec;
    fs::remove(d / f, ec);
    fs::remove(d / (std::string(f) + ".partial"), ec);
  }
  // run.json says "running" until the run ends, so a killed run is never mistaken for a finished one.
  Json run;
  run["format_version"] = kRunFormatVersion;
  run["status"] = "running";
  run["formsim_version"] = kVersion;
  run["world_file"] = sc.file;
  run["world_hash_fnv1a64"] = Fnv1a64Hex(sc.text);  // of world.yaml: the resolved document when overridden
  if (!sc.base_file.empty()) {
    run["base_world"] = sc.base_file;
    Json overrides = Json::array();
    for (const auto& o : sc.overrides) {
      const std::string at = o.where.line > 0 ? ":" + std::to_string(o.where.line) + ":" + std::to_string(o.where.column) : "";
      overrides.push_back({{"key", o.key}, {"value", o.value}, {"from", o.where.file + at}});
    }
    run["overrides"] = overrides;
  }
  run["seed"] = sc.seed;
  run["plant"] = sc.plant;
  run["dt_s"] = sc.physics.dt;
  run["controller"] = {{"type", sim.controller_type()}, {"centralized", sim.centralized()}};
  run_json_ = run.dump();
  WriteFileAtomically((d / "run.json").string(), run.dump(2) + "\n");
  WriteFileAtomically((d / "world.yaml").string(), sc.text);
  WriteFileAtomically((d / "scene.json").string(), SceneJson(sim.world()) + "\n");
  max_wheels_ = sim.plant().MaxWheels();
  trace_ = std::make_unique<AtomicFile>((d / "trace.csv").string());
  trace_->Write(TraceHeader(max_wheels_));
  if (sc.formation.enabled) {
    formation_ = std::make_unique<AtomicFile>((d / "formation.csv").string());
    formation_->Write("tick,t,edge,i,j,s_ij,desired,error\n");
  }
}

RunWriter::~RunWriter() = default;

void RunWriter::OnRecord(const Simulation& sim) {
  const SimState& st = sim.state();
  const RecordedTick& rec = sim.last_record();
  const bool formation = formation_ != nullptr;
  const bool est = sim.has_estimates();
  const ControllerMeter* meter = sim.controller_meter();
  line_.clear();
  for (std::size_t i = 0; i < st.robots.size(); ++i) {
    const RobotSimState& r = st.robots[i];
    const TruthState& tr = r.truth;
    AppendNumber(line_, st.tick);
    AppendCells(line_, {st.t});
    line_ += ',';
    AppendNumber(line_, static_cast<long long>(i));
    AppendCells(line_, {tr.pose.x, tr.pose.y, tr.pose.yaw, tr.z, tr.roll, tr.pitch, tr.twist.v, tr.twist.omega});
    if (est) AppendCells(line_, {r.belief.x, r.belief.y, r.belief.yaw, r.covariance(0, 0), r.covariance(0, 1), r.covariance(1, 1)});
    else line_ += ",,,,,,";
    AppendCells(line_, {r.drive_command.v, r.drive_command.omega});
    if (formation) {
      const control::ErrorState& e = r.truth_error;
      AppendCells(line_, {e.x(0), e.x(1), e.x(2), e.s});
    } else {
      line_ += ",,,,";
    }
    line_ += ',';
    if (rec.robots[i].ctrl_iter >= 0) AppendNumber(line_, static_cast<long long>(rec.robots[i].ctrl_iter));
    line_ += ',';
    if (meter && i < meter->sent_by_robot.size()) AppendNumber(line_, meter->sent_by_robot[i]);
    line_ += r.targets.saturated ? ",1" : ",0";
    line_ += tr.tipped ? ",1" : ",0";
    const std::size_t nw = tr.wheels ? tr.wheels->wheel_speed.size() : 0;
    for (std::size_t k = 0; k < max_wheels_; ++k) {
      if (k < nw) {
        const sim::RobotState& s = *tr.wheels;
        AppendCells(line_, {r.targets.speeds.empty() ? 0.0 : r.targets.speeds[k], s.wheel_speed[k], s.wheel_torque[k], s.wheel_slip[k]});
      } else {
        line_ += ",,,,";
      }
    }
    line_ += '\n';
  }
  trace_->Write(line_);
  if (!formation) return;
  line_.clear();
  const auto& edges = sim.world().scenario.formation.edges;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    AppendNumber(line_, st.tick);
    AppendCells(line_, {st.t});
    for (long long v : {static_cast<long long>(k), static_cast<long long>(edges[k].i), static_cast<long long>(edges[k].j)}) {
      line_ += ',';
      AppendNumber(line_, v);
    }
    AppendCells(line_, {rec.s_ij[k], rec.desired[k], rec.error[k]});
    line_ += '\n';
  }
  formation_->Write(line_);
}

void RunWriter::OnFinish(const Simulation&, bool complete) {
  for (AtomicFile* f : {trace_.get(), formation_.get()}) {
    if (!f) continue;
    if (complete) f->Commit();
    else f->Abandon();
  }
}

RunJudgement RunWriter::WriteSummary(const Simulation& sim, const std::string& status, const RunTiming& timing,
                                     const std::vector<std::string>& warnings) {
  const bool complete = status == "complete";
  const scenario::Scenario& sc = sim.world().scenario;
  const SimState& st = sim.state();
  const RunMetrics& m = sim.metrics();
  const std::size_t n = st.robots.size();
  const fs::path d(dir_);
  const double sim_time = static_cast<double>(st.tick) * sc.physics.dt;
  const double rtf = timing.wall_time > 0 ? sim_time / timing.wall_time : 0.0;
  const bool formation = sc.formation.enabled;

  Json summary;
  summary["format_version"] = kRunFormatVersion;
  summary["status"] = status;
  summary["world"] = sc.name;
  summary["plant"] = sc.plant;
  summary["sim_time_s"] = sim_time;
  summary["real_time_factor"] = rtf;
  summary["settle_tolerance_m"] = kSettleToleranceM;
  Json edges = Json::array();
  Verdict worst = Verdict::kConverged;
  std::size_t converged = 0;
  for (std::size_t k = 0; k < sc.formation.edges.size(); ++k) {
    const auto& e = sc.formation.edges[k];
    Json f = StatsJson(m.edges[k].Stats(kFinalWindowS, kSettleToleranceM));
    f["max_run"] = m.edges[k].MaxAbs();
    const Verdict v = m.edges[k].Judge(kFinalWindowS, kSettleToleranceM);
    const Trend tr = m.edges[k].TrendOver(kFinalWindowS);
    worst = std::max(worst, v);
    if (v == Verdict::kConverged) ++converged;
    edges.push_back({{"i", sc.robots[static_cast<std::size_t>(e.i)].name},
                     {"j", sc.robots[static_cast<std::size_t>(e.j)].name},
                     {"desired_m", e.separation},
                     {"formation_error_m", f},
                     {"verdict", {{"status", ToString(v)},
                                  {"mean_abs_last_10s", tr.mean_abs_last},
                                  {"mean_abs_previous_10s", tr.has_prev ? Json(tr.mean_abs_prev) : Json(nullptr)}}}});
  }
  summary["edges"] = edges;
  if (!sc.formation.edges.empty())
    summary["verdict"] = {{"status", ToString(worst)},
                          {"edges_converged", converged},
                          {"edges", sc.formation.edges.size()},
                          {"rule", "converged: max |formation error| over the last 10 s < settle_tolerance_m; diverging: its "
                                   "mean |error| over the last 10 s exceeds the tolerance and the mean of the 10 s before by more "
                                   "than the tolerance; else not_converged"}};
  Json robots_summary = Json::array();
  for (std::size_t i = 0; i < n; ++i) {
    const RobotSimState& r = st.robots[i];
    Json rj{{"name", sc.robots[i].name}};
    if (formation) {
      const char* names[3] = {"x_e_m", "y_e_m", "alpha_e_rad"};
      for (int c = 0; c < 3; ++c) {
        const SeriesStats s = m.tracking[i][static_cast<std::size_t>(c)].Stats(kFinalWindowS, kSettleToleranceM);
        rj[names[c]] = {{"rms_last_10s", s.rms_window}, {"max_last_10s", s.max_window}, {"final", s.final_value}};
      }
    }
    if (sim.has_estimates()) rj["estimation_error_rms_m"] = m.estimation[i].Rms();
    if (const sim::RobotSensors* sen = sim.sensors(i)) {
      const sim::SensorCounters& c = sen->counters();
      const estimation::EstimatorCounters& e = sim.estimator(i)->counters();
      rj["pose_fixes"] = {{"measured", c.fixes_measured}, {"delivered", c.fixes_delivered},
                          {"skipped_outage", c.fixes_skipped_outage}, {"applied", e.fixes_applied},
                          {"applied_delayed", e.fixes_delayed}, {"rejected", e.fixes_rejected}};
    }
    rj["saturated_ticks"] = r.saturated_ticks;
    rj["slip_rms"] = m.SlipRms(i);
    rj["slip_max_abs"] = m.slip_max_abs[i];
    rj["tipped"] = r.tipped;
    const long long stalled = sim.health() ? sim.health()->stalled_steps(static_cast<int>(i)) : 0;
    if (stalled > 0) rj["stalled_steps"] = stalled;  // only when a motor stalled (docs/run-directory.md)
    robots_summary.push_back(rj);
  }
  summary["robots"] = robots_summary;
  if (sim.has_controller()) {
    const ControlSimState& c = st.control;
    Json cj{{"type", sim.controller_type()},
            {"centralized", sim.centralized()},
            {"steps", c.steps},
            {"iterations_mean", c.steps ? static_cast<double>(c.rounds_sum) / static_cast<double>(c.steps) : 0.0},
            {"iterations_max", c.rounds_max},
            {"not_converged_steps", c.not_converged_steps}};
    if (const ControllerMeter* meter = sim.controller_meter()) {  // the same for every controller type
      cj["messages_sent"] = meter->messages_sent;
      cj["time_per_step_us"] = meter->MedianMicroseconds();  // machine-dependent (not in the digests)
      cj["time_per_step_mean_us"] = meter->MeanMicroseconds();
    }
    Json own = Json::object();
    for (const auto& [name, v] : sim.ControllerFigures()) own[name] = v;
    cj[sim.controller_type()] = own;
    summary["controller"] = cj;
    summary["estimator"] = sc.estimator;
    if (const Exchange* ex = sim.exchange(); ex && ex->network()) {
      Json links = Json::array();
      const comms::Network& net = *ex->network();
      for (int a = 0; a < net.size(); ++a) {
        for (RobotId b : ex->neighbours(a)) {
          const comms::LinkCounters& lc = net.Counters(a, b);
          links.push_back({{"from", sc.robots[static_cast<std::size_t>(a)].name}, {"to", sc.robots[static_cast<std::size_t>(b)].name},
                           {"sent", lc.sent}, {"delivered", lc.delivered}, {"dropped", lc.dropped_loss + lc.dropped_range},
                           {"dropped_range", lc.dropped_range}, {"late", lc.late}});
        }
      }
      summary["links"] = links;
      summary["rounds_per_period"] = ex->schedule().rounds;
    }
  }
  WriteFileAtomically((d / "summary.json").string(), summary.dump(2) + "\n");
  RunJudgement judgement;
  if (summary.contains("verdict")) judgement.verdict = summary["verdict"]["status"].get<std::string>();
  Json expectations;
  judgement.failures = CheckExpectations(summary, sc.expect, expectations);

  Json run = Json::parse(run_json_);
  run["status"] = status;
  if (sim.failed()) run["error"] = sim.failure();
  run["steps"] = st.tick;
  run["sim_time_s"] = sim_time;
  run["wall_time_s"] = timing.wall_time;
  run["real_time_factor"] = rtf;
  AddCostFigures(run, sim_time, timing, n);
  Json& stages = run["stage_wall_time_s"] = Json::object();
  for (const auto& [name, seconds] : sim.stage_times().Named()) stages[name] = seconds;
  run["trace_rate_hz"] = 1.0 / (static_cast<double>(sim.record_every()) * sc.physics.dt);
  run["files"] = {{"trace", complete ? "trace.csv" : "trace.csv.partial"},
                  {"formation", formation ? (complete ? "formation.csv" : "formation.csv.partial") : ""},
                  {"summary", "summary.json"}};
  Json robots = Json::array();
  for (std::size_t i = 0; i < n; ++i) {
    const sim::RobotModel& mdl = sim.world().models[i];
    const RobotSimState& r = st.robots[i];
    Json wheels = Json::array();
    for (const auto& w : mdl.drive.wheels) wheels.push_back({{"joint", w.joint_name}, {"side", SideName(w.side)}, {"radius_m", w.radius}});
    robots.push_back({{"name", sc.robots[i].name},
                      {"urdf", sc.robots[i].urdf},
                      {"wheels", wheels},
                      {"wheel_radius_m", mdl.drive.wheel_radius},
                      {"track_m", mdl.drive.track},
                      {"max_torque_nm", mdl.drive.max_torque},
                      {"max_speed_radps", mdl.drive.max_speed},
                      {"saturated_ticks", r.saturated_ticks},
                      {"slip_rms", m.SlipRms(i)},
                      {"slip_max_abs", m.slip_max_abs[i]},
                      {"max_tilt_rad", r.max_tilt},
                      {"tipped", r.tipped},
                      {"tipped_at_s", r.tipped ? Json(r.tipped_at) : Json(nullptr)},
                      {"stalled_steps", sim.health() ? sim.health()->stalled_steps(static_cast<int>(i)) : 0},
                      {"health", HealthJson(sim.health(), static_cast<int>(i))}});
  }
  run["robots"] = robots;
  run["warnings"] = warnings;
  run["verdict"] = judgement.verdict.empty() ? Json(nullptr) : Json(judgement.verdict);
  run["expectations"] = expectations;
  WriteFileAtomically((d / "run.json").string(), run.dump(2) + "\n");
  return judgement;
}

}  // namespace formsim::runner
