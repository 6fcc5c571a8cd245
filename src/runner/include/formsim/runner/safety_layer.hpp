// The safety layer (`safety:` in the world file; docs/obstacles.md): every robot's command - shipped,
// plug-in, Python controller or script alike - passes through its own CBF-QP filter
// (control::SafetyFilter) before the drive, every physics tick. Each robot filters with what it knows:
//   - its own belief (its estimator's pose, never the truth);
//   - the other robots' positions as they broadcast them (their beliefs, sent once per control period:
//     between broadcasts a robot uses the last one it heard);
//   - the map (the static obstacles' footprints, known exactly).
// A command the filter leaves unchanged is passed on bit for bit; a changed one becomes a body twist. An
// infeasible QP stops the robot for that tick (v = omega = 0) and is counted (SafetyFigures).
#pragma once
#include <cstddef>
#include <span>
#include <vector>

#include "formsim/control/robot_controller.hpp"
#include "formsim/control/safety_filter.hpp"
#include "formsim/geom/convex.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::runner {

struct RobotSafety {
  long long ticks = 0;             // physics ticks filtered
  long long active_ticks = 0;      // ticks the filter changed the command
  long long infeasible_ticks = 0;  // ticks the QP was infeasible (the robot stopped)
  double change_sum = 0.0;         // of ||u - u_nom|| over the active ticks [m/s]
  double change_max = 0.0;         // [m/s]
};

class SafetyLayer {
 public:
  // radii: each robot's footprint's radius about its axle centre [m]; drives: their limits; obstacles: the
  // map's footprints (world frame).
  SafetyLayer(const scenario::SafetySpec& spec, std::vector<double> radii, const std::vector<control::DriveLimits>& drives,
              std::vector<geom::Convex2> obstacles);

  // The broadcast of every robot's position (at a control tick): `beliefs[i]` is robot i's.
  void Broadcast(std::span<const Pose2> beliefs);
  // Filters `nominal` (robot i's command in force) at its belief `pose`; returns the command to drive.
  control::Command Filter(std::size_t i, const Pose2& pose, const control::Command& nominal);

  const std::vector<RobotSafety>& robots() const { return robots_; }
  const scenario::SafetySpec& spec() const { return spec_; }

 private:
  scenario::SafetySpec spec_;
  std::vector<double> radii_;
  std::vector<control::DriveLimits> drives_;
  std::vector<geom::Convex2> obstacles_;
  std::vector<control::SafetyFilter> filters_;
  std::vector<Pose2> heard_;  // the last broadcast positions
  bool heard_any_ = false;
  std::vector<std::vector<control::SafetyNeighbour>> scratch_;  // per robot (threads filter robots apart)
  std::vector<RobotSafety> robots_;
};

}  // namespace formsim::runner
