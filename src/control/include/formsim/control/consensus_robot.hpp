// Consensus-based coordinated path following (controller.type `consensus`), one RobotController per
// robot: each robot follows its path with the Micaelli-Samson path-following law (path_following.hpp) and
// sets its forward speed about its reference v_r,i (|omega_r| R_i on the paper's circles, v_r (1 - k d_i) on a
// path of curvature k at offset d_i) by consensus on the progress errors with its neighbours (Ghabcheloo et
// al., SIAM J. Control Optim. 2009), in base-path arc units:
//   e_i = sum_j (xi_i - xi_j - s^R_ij),  v_i = v_r,i (1 + clamp(-k_c e_i, -c_max, c_max)).
// Inputs per step: its belief (never the ground truth) and the newest arc heard from each neighbour.
// Round 0 sends (xi_i, t); round 1 decides (one round per step). A neighbour whose message of this step
// was lost is used with its last heard arc, dead-reckoned at the reference rate (or held, `extrapolate: 0`);
// a neighbour never heard from exerts no pull. Both are counted (Report): a neighbour is stale in a step when
// nothing newer than what was used in the previous step has arrived from it (by the sender's step, so the
// count means the same in process and over links with latency). docs/controllers.md.
#pragma once
#include <cstdint>
#include <vector>

#include "formsim/control/path_following.hpp"
#include "formsim/control/reference.hpp"
#include "formsim/control/robot_controller.hpp"

namespace formsim::control {

struct ConsensusParams {
  double k_c = 1.0;              // consensus gain on the arc error [1/m of base-path arc]
  double max_correction = 0.3;   // c_max: |v / v_r - 1| at most this [-]
  double bandwidth = 1.5;        // omega_n of the path-following loop at v_r [rad/s]
  double damping = 1.0;          // zeta of the path-following loop [-]
  bool extrapolate = true;       // dead-reckon a stale neighbour's arc at omega_r R
};

class ConsensusRobotController final : public RobotController {
 public:
  ConsensusRobotController(const ConsensusParams& params, const RobotTask& task);

  bool Begin(const ControlInput& in, Message& out) override;
  RoundOutput Round(int r, std::span<const Heard> heard, Message& out) override;
  Command Decide() override { return command_; }
  Figures Report() const override;
  // New neighbours or separations from the next step on; what was heard from kept neighbours still counts.
  bool OnTaskChange(const RobotTask& task, const TaskChange& change) override;

  // Of the current step (after Round): the arc error sum e_i [m] and the speed correction c.
  double arc_error() const { return arc_error_; }
  double correction() const { return correction_; }
  const PathCoordinates& coordinates() const { return pc_; }

 private:
  ConsensusParams params_;
  RobotTask task_;
  StepReference ReferenceNow(double sigma, double t) const;  // the reference over the next control period
  PathFollowingGains gains_;
  double v_ref_ = 0.0;
  double t_ = 0.0;
  PathCoordinates pc_;
  double arc_error_ = 0.0, correction_ = 0.0;
  Command command_;
  std::vector<std::int64_t> last_step_;  // per edge: the sender's step of the message used last
  long long stale_steps_ = 0, missing_steps_ = 0, stale_messages_ = 0, saturated_steps_ = 0;
};

}  // namespace formsim::control
