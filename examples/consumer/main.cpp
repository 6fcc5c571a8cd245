// formsim as a library: prepare a world, step a Simulation with this program's own controller (one per
// robot, through the ControllerFactory constructor), print the formation errors between steps, and write
// the run directory (summary.json ...) with formsim's RunWriter.
//
// The controller is this program's own: each robot follows its path, steering on its believed path errors,
// and sets its speed along the path by consensus on the progress gaps to its neighbours (one message round:
// its progress sigma_i on the base path): the law of examples/controllers/ without its k_x x_e term:
//   v     = (v_r - k_arc sum_j (sigma_i - sigma_j - s^R_ij) / g) cos(alpha_e)
//   omega = omega_r + v_r (k_y y_e + k_theta sin(alpha_e))
// with (v_r, omega_r) its virtual vehicle's reference and g its progress gain (control/reference.hpp).
//
// Usage: formsim_consumer [WORLD] [OUT_DIR]   (default: the installed paper_three_robots.yaml, consumer_run)
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "formsim/control/error_state.hpp"
#include "formsim/control/reference.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/core/logging.hpp"
#include "formsim/runner/run_writer.hpp"
#include "formsim/runner/simulation.hpp"

namespace {
using namespace formsim;

class ArcConsensus final : public control::RobotController {
 public:
  explicit ArcConsensus(const control::RobotTask& task) : task_(task) {}

  bool Begin(const control::ControlInput& in, control::Message& out) override {
    const control::ErrorState e = control::PathFollowingError(in.belief, task_.path, hint_);
    hint_ = e.hint;
    sigma_ = e.sigma;
    error_ = e.x;
    control::ReferenceSchedule(task_.path, task_.reference, sigma_, in.t, task_.period, std::span<control::StepReference>(&ref_, 1));
    gain_ = control::Gains(task_.path, task_.reference, sigma_, in.t, task_.period).speed;
    out.scalar = sigma_;
    return true;
  }
  control::RoundOutput Round(int, std::span<const control::Heard> heard, control::Message&) override {
    gap_ = 0.0;
    for (std::size_t k = 0; k < heard.size(); ++k)
      if (heard[k].heard) gap_ += sigma_ - heard[k].msg->scalar - task_.edges[k].separation;
    return {.converged = true, .change = 0.0, .send = false};
  }
  control::Command Decide() override {
    constexpr double kArc = 1.0, kY = 2.0, kTheta = 2.0;  // gains [1/s], [1/m^2], [1/m]
    control::Command c;
    c.twist.v = (ref_.v - kArc * gap_ / gain_) * std::cos(error_[2]);
    c.twist.omega = ref_.omega + ref_.v * (kY * error_[1] + kTheta * std::sin(error_[2]));
    return c;
  }

 private:
  control::RobotTask task_;
  double hint_ = std::nan(""), sigma_ = 0.0, gap_ = 0.0, gain_ = 1.0;
  control::StepReference ref_;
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
