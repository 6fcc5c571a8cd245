// formsim as a library: prepare a world, step a Simulation with this program's own controller (one per
// robot, through the ControllerFactory constructor), print the formation errors between steps, and write
// the run directory (summary.json ...) with formsim's RunWriter.
//
// The controller is this program's own: each robot follows its circle, steering on its believed path
// errors, and sets its speed along the circle by consensus on the arc gaps to its neighbours (one message
// round: its polar angle theta_i): the law of examples/controllers/ without its k_x x_e term:
//   v     = R_i (|omega_r| - k_arc sum_j wrap(theta_i - theta_j - s^R_ij / R)) cos(alpha_e)
//   omega = omega_r + v_r (k_y y_e + k_theta sin(alpha_e))
//
// Usage: formsim_consumer [WORLD] [OUT_DIR]   (default: the installed paper_three_robots.yaml, consumer_run)
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "formsim/control/error_state.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/core/logging.hpp"
#include "formsim/runner/run_writer.hpp"
#include "formsim/runner/simulation.hpp"

namespace {
using namespace formsim;

class ArcConsensus final : public control::RobotController {
 public:
  explicit ArcConsensus(const control::RobotTask& task)
      : task_(task), polar_(control::PolarAngle(task.initial_belief, task.path)) {}

  bool Begin(const control::ControlInput& in, control::Message& out) override {
    const control::ErrorState e = control::PathFollowingError(in.belief, task_.path, polar_);
    polar_ = e.polar_angle;
    error_ = e.x;
    out.scalar = polar_;
    return true;
  }
  control::RoundOutput Round(int, std::span<const control::Heard> heard, control::Message&) override {
    gap_ = 0.0;
    for (std::size_t k = 0; k < heard.size(); ++k)
      if (heard[k].heard)
        gap_ += WrapAngle(polar_ - heard[k].msg->scalar - task_.edges[k].separation / task_.base_radius);
    return {.converged = true, .change = 0.0, .send = false};
  }
  control::Command Decide() override {
    constexpr double kArc = 1.0, kY = 2.0, kTheta = 2.0;  // gains [1/s], [1/m^2], [1/m]
    const control::CirclePath& p = task_.path;
    const double v_r = std::abs(p.omega_r) * p.radius;
    const double direction = p.omega_r >= 0.0 ? 1.0 : -1.0;
    control::Command c;
    c.twist.v = p.radius * (std::abs(p.omega_r) - kArc * direction * gap_) * std::cos(error_[2]);
    c.twist.omega = p.omega_r + v_r * (kY * error_[1] + kTheta * std::sin(error_[2]));
    return c;
  }

 private:
  control::RobotTask task_;
  double polar_, gap_ = 0.0;
  Eigen::Vector3d error_ = Eigen::Vector3d::Zero();
};

}  // namespace

int main(int argc, char** argv) {
  const std::string world_path = argc > 1 ? argv[1] : FORMSIM_DEFAULT_WORLD;
  const std::string out_dir = argc > 2 ? argv[2] : "consumer_run";
  try {
    formsim::SetLogger(nullptr);  // this program prints its own lines; formsim stays silent
    const runner::PreparedWorld world = runner::Prepare(world_path);
    runner::Simulation sim(world, [](const control::RobotTask& task) -> std::unique_ptr<control::RobotController> {
      return std::make_unique<ArcConsensus>(task);
    }, "arc_consensus");
    runner::RunWriter writer(sim, out_dir);
    sim.AddObserver(&writer);
    for (double t = 5.0; !sim.Done(); t += 5.0) {
      sim.StepUntil(t);
      std::printf("t = %5.1f s  formation errors [m]:", sim.time());
      for (double e : sim.state().edge_error) std::printf(" %+.4f", e);
      std::printf("\n");
    }
    sim.Finish();
    writer.WriteSummary(sim, "complete", {}, sim.state().warnings);
    std::printf("wrote %s\n", out_dir.c_str());
    return 0;
  } catch (const formsim::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
