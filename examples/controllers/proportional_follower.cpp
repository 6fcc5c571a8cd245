// A minimal formsim controller plug-in: a proportional path follower with progress coupling. Each robot
// steers onto its own path with a Kanayama-style law on its believed path errors (x_e, y_e, alpha_e) and sets
// its speed along the path from its neighbours' progress on the base path (heard in one exchange round):
//   e     = sum_j (sigma_i - sigma_j - s^R_ij)                         [m of base path]
//   v     = (v_r - k_arc e / g) cos(alpha_e) + k_x x_e
//   omega = omega_r + v_r (k_y y_e + k_theta sin(alpha_e))
// (v_r, omega_r) is the reference of the robot's virtual vehicle over the control period and g its progress
// gain (base-path metres per metre of its own path): on the paper's circles |omega_r| R_i, omega_r and R / R_i.
// It works on every path kind the same way. A formation change during the run (world events) hands it its new
// task: it takes the new edges over and keeps its path state (OnTaskChange).
// Parameters (world file, controller.params): k_x [1/s], k_y [1/m^2], k_theta [1/m], k_arc [1/s].
#include <cmath>
#include <stdexcept>

#include "formsim/control/error_state.hpp"
#include "formsim/control/plugin_api.hpp"
#include "formsim/control/reference.hpp"

namespace {
using namespace formsim::control;

class ProportionalFollower final : public RobotController {
 public:
  ProportionalFollower(const RobotTask& task, const PluginParams& params) : task_(task) {
    for (const auto& [key, value] : params) {
      if (key == "k_x") k_x_ = value;
      else if (key == "k_y") k_y_ = value;
      else if (key == "k_theta") k_theta_ = value;
      else if (key == "k_arc") k_arc_ = value;
      else throw std::invalid_argument("unknown parameter '" + key + "' (k_x, k_y, k_theta, k_arc)");
    }
  }

  bool Begin(const ControlInput& in, Message& out) override {
    const ErrorState e = PathFollowingError(in.belief, task_.path, hint_);
    hint_ = e.hint;
    sigma_ = e.sigma;
    error_ = e.x;
    StepReference ref;
    ReferenceSchedule(task_.path, task_.reference, sigma_, in.t, task_.period, std::span<StepReference>(&ref, 1));
    ref_ = ref;
    gain_ = Gains(task_.path, task_.reference, sigma_, in.t, task_.period).speed;
    out.scalar = sigma_;  // what the neighbours need: this robot's progress on the base path
    return true;
  }

  RoundOutput Round(int /*r*/, std::span<const Heard> heard, Message& /*out*/) override {
    coupling_ = 0.0;
    for (std::size_t k = 0; k < heard.size(); ++k) {
      if (!heard[k].heard) continue;  // nothing from this neighbour yet: no coupling on this edge
      coupling_ += sigma_ - heard[k].msg->scalar - task_.edges[k].separation;
    }
    return {.converged = true, .change = 0.0, .send = false};
  }

  // New separations or neighbours (a formation change): the next Round reads them from task_.edges.
  bool OnTaskChange(const RobotTask& task, const TaskChange& /*change*/) override {
    task_ = task;
    return true;
  }

  Command Decide() override {
    Command c;
    c.twist.v = (ref_.v - k_arc_ * coupling_ / gain_) * std::cos(error_[2]) + k_x_ * error_[0];
    c.twist.omega = ref_.omega + ref_.v * (k_y_ * error_[1] + k_theta_ * std::sin(error_[2]));
    return c;
  }

 private:
  RobotTask task_;
  double k_x_ = 1.0, k_y_ = 2.0, k_theta_ = 2.0, k_arc_ = 1.0;
  double hint_ = std::nan(""), sigma_ = 0.0, coupling_ = 0.0, gain_ = 1.0;
  StepReference ref_;
  Eigen::Vector3d error_ = Eigen::Vector3d::Zero();
};

}  // namespace

FORMSIM_REGISTER_CONTROLLER(ProportionalFollower)
