// A minimal formsim controller plug-in: a proportional path follower with arc-speed coupling. Each robot
// steers onto its circle with a Kanayama-style law on its believed path errors (x_e, y_e, alpha_e) and
// sets its speed along the circle from its neighbours' polar angles (heard in one exchange round):
//   v     = R_i (|omega_r| - k_arc sum_j wrap(theta_i - theta_j - s^R_ij / R)) cos(alpha_e) + k_x x_e
//   omega = omega_r + v_r (k_y y_e + k_theta sin(alpha_e))
// theta_i is robot i's polar angle about the centre, R the base radius, v_r = |omega_r| R_i.
// Parameters (world file, controller.params): k_x [1/s], k_y [1/m^2], k_theta [1/m], k_arc [1/s].
#include <cmath>
#include <stdexcept>

#include "formsim/control/error_state.hpp"
#include "formsim/control/plugin_api.hpp"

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
    polar_ = PolarAngle(task.initial_belief, task.path);
  }

  bool Begin(const ControlInput& in, Message& out) override {
    const ErrorState e = PathFollowingError(in.belief, task_.path, polar_);
    polar_ = e.polar_angle;
    error_ = e.x;
    out.scalar = polar_;  // what the neighbours need: where this robot is on its circle
    return true;
  }

  RoundOutput Round(int /*r*/, std::span<const Heard> heard, Message& /*out*/) override {
    coupling_ = 0.0;
    for (std::size_t k = 0; k < heard.size(); ++k) {
      if (!heard[k].heard) continue;  // nothing from this neighbour yet: no coupling on this edge
      const double desired = task_.edges[k].separation / task_.base_radius;  // theta_i - theta_j [rad]
      coupling_ += formsim::WrapAngle(polar_ - heard[k].msg->scalar - desired);
    }
    return {.converged = true, .change = 0.0, .send = false};
  }

  Command Decide() override {
    const CirclePath& p = task_.path;
    const double v_r = std::abs(p.omega_r) * p.radius;
    const double direction = p.omega_r >= 0.0 ? 1.0 : -1.0;  // arc positions grow along the travel
    const double arc_rate = std::abs(p.omega_r) - k_arc_ * direction * coupling_;  // [rad/s]
    Command c;
    c.twist.v = p.radius * arc_rate * std::cos(error_[2]) + k_x_ * error_[0];
    c.twist.omega = p.omega_r + v_r * (k_y_ * error_[1] + k_theta_ * std::sin(error_[2]));
    return c;
  }

 private:
  RobotTask task_;
  double k_x_ = 1.0, k_y_ = 2.0, k_theta_ = 2.0, k_arc_ = 1.0;
  double polar_ = 0.0, coupling_ = 0.0;
  Eigen::Vector3d error_ = Eigen::Vector3d::Zero();
};

}  // namespace

FORMSIM_REGISTER_CONTROLLER(ProportionalFollower)
