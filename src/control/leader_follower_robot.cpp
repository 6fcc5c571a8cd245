// Leader-follower formation in path coordinates, one robot, and its star graph (leader_follower_robot.hpp).
#include "formsim/control/leader_follower_robot.hpp"

#include <cmath>
#include <deque>
#include <optional>

#include "formsim/control/model.hpp"
#include "formsim/control/reference.hpp"

namespace formsim::control {
namespace {
// Two offsets to the leader along different paths of the graph agree within this [m].
constexpr double kOffsetAgreementM = 1e-9;

// Desired xi_i - xi_L per robot by breadth-first search from the leader, or the error message.
std::string OffsetsToLeader(const std::vector<RobotTask>& tasks, RobotId leader, std::span<const std::string> names,
                            std::vector<double>& offset, bool allow_alone) {
  auto name = [&](RobotId i) {
    return static_cast<std::size_t>(i) < names.size() ? names[static_cast<std::size_t>(i)] : std::to_string(i);
  };
  std::vector<std::optional<double>> off(tasks.size());
  off[static_cast<std::size_t>(leader)] = 0.0;
  std::deque<RobotId> queue{leader};
  while (!queue.empty()) {
    const RobotId i = queue.front();
    queue.pop_front();
    for (const EdgeTask& e : tasks[static_cast<std::size_t>(i)].edges) {
      auto& oj = off[static_cast<std::size_t>(e.j)];
      const double want = *off[static_cast<std::size_t>(i)] - e.separation;  // s^R_ij = xi_i - xi_j
      if (!oj) {
        oj = want;
        queue.push_back(e.j);
      } else if (std::abs(*oj - want) > kOffsetAgreementM) {
        return "the formation's separations around a cycle through robot " + name(e.j) +
               " do not add up, so its offset to the leader is ambiguous (" + std::to_string(*oj) + " m or " +
               std::to_string(want) + " m)";
      }
    }
  }
  offset.assign(tasks.size(), std::nan(""));
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (!off[i] && allow_alone && tasks[i].edges.empty()) continue;  // a robot without edges: alone (NaN)
    if (!off[i]) return "robot " + name(static_cast<RobotId>(i)) + " is not connected to the leader by formation edges";
    offset[i] = *off[i];
  }
  return "";
}
}  // namespace

std::string LeaderStarTasks(const std::vector<RobotTask>& formation, RobotId leader, std::vector<RobotTask>& star,
                            std::span<const std::string> names, bool allow_alone) {
  std::vector<double> offset;
  if (allow_alone && formation[static_cast<std::size_t>(leader)].edges.empty())
    return "the leader has no formation edges (it cannot leave the formation)";
  if (std::string err = OffsetsToLeader(formation, leader, names, offset, allow_alone); !err.empty()) return err;
  star = formation;
  const auto l = static_cast<std::size_t>(leader);
  for (RobotTask& t : star) t.edges.clear();
  for (std::size_t i = 0; i < star.size(); ++i) {
    if (i == l || std::isnan(offset[i])) continue;
    star[l].edges.push_back({static_cast<RobotId>(i), -offset[i], 1.0, formation[i].path});
    star[i].edges.push_back({leader, offset[i], 1.0, formation[l].path});
  }
  return "";
}

LeaderFollowerRobotController::LeaderFollowerRobotController(const LeaderFollowerParams& params, const RobotTask& task)
    : params_(params), task_(task) {
  FORMSIM_ASSERT(is_leader() || task_.edges.empty() || (task_.edges.size() == 1 && task_.edges[0].j == params_.leader),
                 "LeaderFollowerRobotController: a follower's task must have the leader as its one edge (or none)");
  pc_ = ToPathCoordinates(task_.initial_belief, task_.path, std::nan(""));
  const StepReference start = ReferenceNow(pc_.sigma, 0.0);
  v_ref_ = start.v;
  gains_ = GainsFromBandwidth(params_.bandwidth, params_.damping, v_ref_);
  command_.twist = {start.v, start.omega};
}

StepReference LeaderFollowerRobotController::ReferenceNow(double sigma, double t) const {
  StepReference r;
  ReferenceSchedule(task_.path, task_.reference, sigma, t, task_.period, std::span<StepReference>(&r, 1));
  return r;
}

bool LeaderFollowerRobotController::Begin(const ControlInput& in, Message& out) {
  t_ = in.t;
  pc_ = ToPathCoordinates(in.belief, task_.path, pc_.hint);
  v_ref_ = ReferenceNow(pc_.sigma, t_).v;  // on the paper's circles always |omega_r| R_i
  if (!is_leader()) return false;  // followers send nothing
  PackArc(pc_.sigma, t_, out);
  return true;
}

void LeaderFollowerRobotController::FollowerSpeed(std::span<const Heard> heard) {
  if (task_.edges.empty()) {  // out of the formation: its own path at the reference speed
    arc_error_ = correction_ = 0.0;
    return;
  }
  const Heard& h = heard[0];
  if (!h.heard || h.step <= last_leader_step_) ++no_fresh_leader_steps_;  // nothing new since the last step
  if (h.heard) last_leader_step_ = h.step;
  if (!h.heard) {  // never heard: no offset to keep yet; drive at the reference speed
    ++leader_unheard_steps_;
    arc_error_ = correction_ = 0.0;
    return;
  }
  const double xi = pc_.sigma;
  const double xl = HeardArc(h, t_, task_.reference, params_.extrapolate);
  arc_error_ = xi - xl - task_.edges[0].separation;
  bool saturated = false;
  correction_ = SpeedCorrection(arc_error_, params_.k_f, params_.max_correction, &saturated);
  saturated_steps_ += saturated ? 1 : 0;
}

RoundOutput LeaderFollowerRobotController::Round(int, std::span<const Heard> heard, Message&) {
  if (is_leader()) arc_error_ = correction_ = 0.0;
  else FollowerSpeed(heard);
  command_ = CoordinatedPathCommand(pc_, v_ref_, correction_, gains_);
  return {true, 0.0, false};  // one round; nothing more to send this step
}

bool LeaderFollowerRobotController::OnTaskChange(const RobotTask& task, const TaskChange&) {
  FORMSIM_ASSERT(task.id == task_.id, "LeaderFollowerRobotController::OnTaskChange: another robot's task");
  FORMSIM_ASSERT(is_leader() || task.edges.empty() || (task.edges.size() == 1 && task.edges[0].j == params_.leader),
                 "LeaderFollowerRobotController: a follower's task must have the leader as its one edge (or none)");
  const Pose2 initial = task_.initial_belief;
  task_ = task;  // a follower's offset to the leader (and so its speed law) from the next step on
  task_.initial_belief = initial;
  return true;
}

Figures LeaderFollowerRobotController::Report() const {
  return {{"steps_without_fresh_leader_message", static_cast<double>(no_fresh_leader_steps_)},
          {"steps_leader_never_heard", static_cast<double>(leader_unheard_steps_)},
          {"speed_correction_saturated_steps", static_cast<double>(saturated_steps_)}};
}

}  // namespace formsim::control
