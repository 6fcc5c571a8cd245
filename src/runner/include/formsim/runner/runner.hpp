// The runner: wires the modules from a Scenario and runs the fixed-step loop on an integer tick.
//
// Phases of one tick k (t = k * dt), in this order:
//   1. command   - each robot's command for tick k (scripted segment at t; later: the controller output,
//                  refreshed on control ticks and held in between)
//   2. record    - on record ticks, the state at t and the command in force go to the trace
//   3. actuate   - the command becomes wheel joint speed targets (inverse kinematics, saturation)
//   4. step      - physics advances from t to t + dt
// After the last tick the final state is recorded (if it falls on a record tick).
#pragma once
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "formsim/control/params.hpp"
#include "formsim/scenario/scenario.hpp"
#include "formsim/sim/robot_model.hpp"

namespace formsim::runner {

// A validated world: the scenario and every robot's model, loaded exactly as a run uses them.
struct PreparedWorld {
  scenario::Scenario scenario;
  std::vector<sim::RobotModel> models;  // one per scenario robot
};

// The controller parameters of a formation world (paper eq. 8-19): undirected world edges become two
// directed couplings with s^R_ji = -s^R_ij.
control::DmpcParams ControllerParams(const scenario::Scenario& sc);

// Parses and validates the world file and loads its URDFs. Throws InputError with every problem.
PreparedWorld Prepare(const std::string& world_path);

struct RunOptions {
  std::string out_dir;                              // created if missing
  const std::atomic<bool>* stop = nullptr;          // set (e.g. by SIGINT) to end the run early
  std::function<void(double fraction)> progress;    // called about every 1 % of the run
};

struct RobotRunStats {
  std::string name;
  long long saturated_ticks = 0;    // ticks whose wheel command was scaled down at the speed limit
  double max_abs_slip = 0.0;        // largest |slip ratio| of any drive wheel after the first second
  double rms_slip = 0.0;            // RMS slip ratio over drive wheels and recorded ticks after 1 s
  bool tipped = false;
  double tipped_at = -1.0;          // [s]
  double max_tilt = 0.0;            // [rad]
};

struct RunResult {
  std::string status;      // "complete" | "interrupted"
  long long steps = 0;
  double sim_time = 0.0;   // [s]
  double wall_time = 0.0;  // [s]
  double real_time_factor = 0.0;
  std::vector<RobotRunStats> robots;
  std::vector<std::string> warnings;
};

// Runs the world and writes the run directory (docs/run-directory.md). Files appear atomically.
RunResult Run(const PreparedWorld& world, const RunOptions& options);

}  // namespace formsim::runner
