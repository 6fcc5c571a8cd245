// Leader-follower formation in path coordinates (controller.type `leader_follower`), one RobotController
// per robot. The leader (robot `leader`) follows its path with the Micaelli-Samson law at its reference
// speed v_r,L and broadcasts its progress xi_L; it listens to nobody. Each follower follows its own path with
// the same law and keeps its progress offset to the leader, xi_i - xi_L -> s^R_iL (the formation graph's
// separations summed along a path to the leader):
//   v_i = v_r,i (1 + clamp(-k_f (xi_i - xi_L - s^R_iL), -c_max, c_max)).
// Communication is a star around the leader (LeaderStarTasks): messages from the leader only. When the
// leader's message of a step is lost the follower dead-reckons xi_L from the last one heard at the
// reference rate (`extrapolate: 0` holds it), and counts the step (Report: steps without a fresh leader
// message: nothing newer than in the previous step arrived, by the leader's step number, so the count
// means the same in process and over links with latency) - the scheme's failure mode: nothing corrects a follower for what the leader did meanwhile,
// and the leader never waits for a follower (Desai, Ostrowski & Kumar 2001). docs/controllers.md.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "formsim/control/path_following.hpp"
#include "formsim/control/reference.hpp"
#include "formsim/control/robot_controller.hpp"

namespace formsim::control {

struct LeaderFollowerParams {
  RobotId leader = 0;            // the leader's index in the team (0-based)
  double k_f = 1.0;              // follower gain on the arc offset error [1/m of base-path arc]
  double max_correction = 0.3;   // c_max: |v / v_r - 1| at most this [-]
  double bandwidth = 1.5;        // omega_n of the path-following loop at v_r [rad/s]
  double damping = 1.0;          // zeta of the path-following loop [-]
  bool extrapolate = true;       // dead-reckon the leader's progress at the reference's rate while its messages are lost
};

// The star communication graph of a leader-follower team from the formation's tasks (each task's edges
// as RobotTasks gives them, both directions): the leader's edges are every follower, each follower's one
// edge is the leader, with s^R_iL = the sum of the separations along a path from i to the leader in the
// formation graph. Returns an empty string and fills `star`, or a message when a robot is not connected
// to the leader or a cycle of the graph asks two different offsets (robots named by `names`, else by id).
// `allow_alone` (after a formation change): a robot without formation edges (it left) gets none and follows its
// path at the reference speed; the leader must keep its edges.
std::string LeaderStarTasks(const std::vector<RobotTask>& formation, RobotId leader, std::vector<RobotTask>& star,
                            std::span<const std::string> names = {}, bool allow_alone = false);

class LeaderFollowerRobotController final : public RobotController {
 public:
  // `task` is the robot's task in the star graph (LeaderStarTasks).
  LeaderFollowerRobotController(const LeaderFollowerParams& params, const RobotTask& task);

  bool Begin(const ControlInput& in, Message& out) override;
  RoundOutput Round(int r, std::span<const Heard> heard, Message& out) override;
  Command Decide() override { return command_; }
  Figures Report() const override;
  // Its star task again (the offsets to the leader from the new formation graph); kept state: path, counters.
  bool OnTaskChange(const RobotTask& task, const TaskChange& change) override;

  bool is_leader() const { return task_.id == params_.leader; }
  double arc_error() const { return arc_error_; }   // follower: xi_i - xi_L - s^R_iL [m] of this step
  double correction() const { return correction_; }

 private:
  void FollowerSpeed(std::span<const Heard> heard);
  StepReference ReferenceNow(double sigma, double t) const;  // the reference over the next control period

  LeaderFollowerParams params_;
  RobotTask task_;
  PathFollowingGains gains_;
  double v_ref_ = 0.0;
  double t_ = 0.0;
  PathCoordinates pc_;
  double arc_error_ = 0.0, correction_ = 0.0;
  Command command_;
  std::int64_t last_leader_step_ = -1;  // the leader's step of the message used last
  long long no_fresh_leader_steps_ = 0, leader_unheard_steps_ = 0, saturated_steps_ = 0;
};

}  // namespace formsim::control
