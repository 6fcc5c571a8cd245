// A prepared world: the validated scenario and every robot's model, loaded exactly as a run uses them.
// Immutable once built (the model half of model/state, as MuJoCo's mjModel).
#pragma once
#include <string>
#include <vector>

#include "formsim/runner/world_checks.hpp"
#include "formsim/scenario/scenario.hpp"
#include "formsim/sim/robot_model.hpp"

namespace formsim::runner {

struct PreparedWorld {
  scenario::Scenario scenario;
  std::vector<sim::RobotModel> models;  // one per scenario robot
  std::vector<CheckWarning> warnings;   // the pre-run checks' warnings (world_checks.hpp)
};

// Parses and validates the world file (with `overrides` applied, as by --set) and loads its URDFs.
// Throws InputError with every problem.
PreparedWorld Prepare(const std::string& world_path, const std::vector<scenario::Override>& overrides = {});

}  // namespace formsim::runner
