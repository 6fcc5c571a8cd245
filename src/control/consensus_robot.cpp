// Consensus-based coordinated path following, one robot (consensus_robot.hpp).
#include "formsim/control/consensus_robot.hpp"

#include <cmath>

#include "formsim/control/model.hpp"
#include "formsim/control/reference.hpp"

namespace formsim::control {

ConsensusRobotController::ConsensusRobotController(const ConsensusParams& params, const RobotTask& task)
    : params_(params), task_(task) {
  pc_ = ToPathCoordinates(task_.initial_belief, task_.path, std::nan(""));
  const StepReference start = ReferenceNow(pc_.sigma, 0.0);
  v_ref_ = start.v;
  gains_ = GainsFromBandwidth(params_.bandwidth, params_.damping, v_ref_);
  command_.twist = {start.v, start.omega};
  last_step_.assign(task_.edges.size(), -1);
}

StepReference ConsensusRobotController::ReferenceNow(double sigma, double t) const {
  StepReference r;
  ReferenceSchedule(task_.path, task_.reference, sigma, t, task_.period, std::span<StepReference>(&r, 1));
  return r;
}

bool ConsensusRobotController::Begin(const ControlInput& in, Message& out) {
  t_ = in.t;
  pc_ = ToPathCoordinates(in.belief, task_.path, pc_.hint);
  v_ref_ = ReferenceNow(pc_.sigma, t_).v;  // on the paper's circles always |omega_r| R_i
  PackArc(pc_.sigma, t_, out);
  return true;
}

bool ConsensusRobotController::OnTaskChange(const RobotTask& task, const TaskChange&) {
  FORMSIM_ASSERT(task.id == task_.id, "ConsensusRobotController::OnTaskChange: another robot's task");
  std::vector<std::int64_t> last(task.edges.size(), -1);
  for (std::size_t k = 0; k < task.edges.size(); ++k)
    for (std::size_t o = 0; o < task_.edges.size(); ++o)
      if (task_.edges[o].j == task.edges[k].j) last[k] = last_step_[o];
  last_step_ = std::move(last);
  const Pose2 initial = task_.initial_belief;
  task_ = task;
  task_.initial_belief = initial;
  return true;
}

RoundOutput ConsensusRobotController::Round(int, std::span<const Heard> heard, Message&) {
  const double xi = pc_.sigma;
  double e = 0.0;
  bool stale = false, missing = false;
  for (std::size_t k = 0; k < task_.edges.size(); ++k) {
    const Heard& h = heard[k];
    if (!h.heard || h.step <= last_step_[k]) {  // nothing new from j since the last step
      stale = true;
      ++stale_messages_;
    }
    if (!h.heard) {
      missing = true;
      continue;
    }
    last_step_[k] = h.step;
    const double xj = HeardArc(h, t_, task_.reference, params_.extrapolate);
    e += xi - xj - task_.edges[k].separation;
  }
  stale_steps_ += stale ? 1 : 0;
  missing_steps_ += missing ? 1 : 0;
  bool saturated = false;
  arc_error_ = e;
  correction_ = SpeedCorrection(e, params_.k_c, params_.max_correction, &saturated);
  saturated_steps_ += saturated ? 1 : 0;
  command_ = CoordinatedPathCommand(pc_, v_ref_, correction_, gains_);
  return {true, 0.0, false};  // one round; nothing more to send this step
}

Figures ConsensusRobotController::Report() const {
  return {{"steps_with_stale_neighbour", static_cast<double>(stale_steps_)},
          {"stale_neighbour_messages", static_cast<double>(stale_messages_)},
          {"steps_with_unheard_neighbour", static_cast<double>(missing_steps_)},
          {"speed_correction_saturated_steps", static_cast<double>(saturated_steps_)}};
}

}  // namespace formsim::control
