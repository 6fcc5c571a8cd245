#include "formsim/runner/run_writer.hpp"

#include <filesystem>

#include "formsim/runner/csv.hpp"
#include "formsim/runner/scene.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
std::string TraceHeader(std::size_t max_wheels) {
  std::string line =
      "tick,t,robot,x,y,yaw,z,roll,pitch,v,omega,est_x,est_y,est_yaw,est_cov_xx,est_cov_xy,est_cov_yy,cmd_v,cmd_omega,"
      "x_e,y_e,alpha_e,s,progress,ctrl_iter,msgs_sent,saturated,tipped,faults";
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

}  // namespace

RunWriter::RunWriter(const Simulation& sim, std::string dir) : dir_(std::move(dir)) {
  const scenario::Scenario& sc = sim.world().scenario;
  fs::create_directories(dir_);
  lock_ = std::make_unique<FolderLock>(dir_);  // a second run into this folder is refused before it removes anything
  const fs::path d(dir_);
  // Outputs of an earlier run in this folder must not pose as this run's: remove them first.
  for (const char* f : {"run.json", "world.yaml", "scene.json", "trace.csv", "formation.csv", "summary.json"}) {
    std::error_code ec;
    fs::remove(d / f, ec);
    fs::remove(d / (std::string(f) + ".partial"), ec);
  }
  // run.json says "running" until the run ends, so a killed run is never mistaken for a finished one.
  WriteFileAtomically((d / "run.json").string(), ToRunJson(DescribeRun(sim)));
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
      AppendCells(line_, {e.x(0), e.x(1), e.x(2), e.arc, e.sigma});
    } else {
      line_ += ",,,,,";
    }
    line_ += ',';
    if (rec.robots[i].ctrl_iter >= 0) AppendNumber(line_, static_cast<long long>(rec.robots[i].ctrl_iter));
    line_ += ',';
    if (meter && i < meter->sent_by_robot.size()) AppendNumber(line_, meter->sent_by_robot[i]);
    line_ += r.targets.saturated ? ",1" : ",0";
    line_ += tr.tipped ? ",1" : ",0";
    line_ += ',';
    AppendNumber(line_, static_cast<long long>(r.faults));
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
  const auto& edges = sim.formation_edges();  // the graph in force, by id (formation_edges: without events the world's)
  for (std::size_t k = 0; k < rec.edge_ids.size(); ++k) {
    const scenario::ActiveEdge& e = edges[k];
    AppendNumber(line_, st.tick);
    AppendCells(line_, {st.t});
    for (long long v : {static_cast<long long>(rec.edge_ids[k]), static_cast<long long>(e.i), static_cast<long long>(e.j)}) {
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

void RunWriter::Write(const RunSummary& summary, const RunJudgement& judgement) {
  const fs::path d(dir_);
  WriteFileAtomically((d / "summary.json").string(), ToSummaryJson(summary));
  WriteFileAtomically((d / "run.json").string(), ToRunJson(summary, judgement));
}

RunJudgement RunWriter::WriteSummary(const Simulation& sim, const std::string& status, const RunTiming& timing,
                                     const std::vector<std::string>& warnings) {
  const RunSummary summary = Summarize(sim, status, timing, warnings);
  RunJudgement judgement = Judge(summary, sim.world().scenario.expect);
  Write(summary, judgement);
  return judgement;
}

}  // namespace formsim::runner
