// The table of controller types (controller_registry.hpp) and the factories it names.
#include "formsim/runner/controller_registry.hpp"

#include <array>

#include "formsim/control/centralized.hpp"
#include "formsim/control/nash_robot.hpp"
#include "formsim/runner/baselines.hpp"
#include "formsim/runner/plugin.hpp"

namespace formsim::runner {
namespace {

void MakeNash(const PreparedWorld& world, ControllerSet& set) {
  auto problem = std::make_shared<control::DmpcProblem>(ControllerParams(world.scenario, world.models));
  set.problem = problem;
  set.team = control::MakeNashTeam(problem, set.tasks);
  set.nash_gap = std::make_unique<control::NashGapMonitor>(set.problem, set.team);
}

void MakeCentralized(const PreparedWorld& world, ControllerSet& set) {
  const scenario::Scenario& sc = world.scenario;
  auto problem = std::make_shared<control::DmpcProblem>(ControllerParams(sc, world.models));
  set.problem = problem;
  if (problem->constrained() && problem->size() > control::kMaxJointQpInputs)
    throw InputError(sc.controller.constraints.location,
                     "centralized_mpc with constraints solves one dense QP over N * 2M = " + std::to_string(problem->size()) +
                         " inputs; at most " + std::to_string(control::kMaxJointQpInputs) + " are supported");
  set.team_controller = std::make_unique<control::CentralizedMpcController>(problem, set.tasks);
}

void MakeBaseline(const PreparedWorld& world, ControllerSet& set) { MakeBaselineControllers(world.scenario, set); }
void MakePlugin(const PreparedWorld& world, ControllerSet& set) { LoadPluginControllers(world.scenario, set); }
void MakePython(const PreparedWorld& world, ControllerSet&) {
  throw InputError(world.scenario.controller.type_location, PythonControllerError(world.scenario));
}

constexpr std::array kTypes{
    ControllerTypeDef{.name = "nash_dmpc",
                      .summary = "the paper's Nash DMPC, Algorithm 1",
                      .dmpc = true,
                      .make = MakeNash},
    ControllerTypeDef{.name = "centralized_mpc",
                      .summary = "the same cost minimized jointly each step",
                      .centralized = true,
                      .dmpc = true,
                      .make = MakeCentralized},
    ControllerTypeDef{.name = "consensus",
                      .summary = "path following + consensus on progress",
                      .takes_params = true,
                      .check = CheckBaselineController,
                      .make = MakeBaseline},
    ControllerTypeDef{.name = "leader_follower",
                      .summary = "a path-following leader, followers at progress offsets",
                      .takes_params = true,
                      .check = CheckBaselineController,
                      .make = MakeBaseline},
    ControllerTypeDef{.name = "plugin",
                      .summary = "your own class in a shared library (controller.library)",
                      .door = ControllerDoor::kPlugin,
                      .takes_params = true,
                      .build_to_check = true,
                      .make = MakePlugin},
    ControllerTypeDef{.name = "python",
                      .summary = "your own Python class (controller.class), from formsim's Python package",
                      .door = ControllerDoor::kPython,
                      .takes_params = true,
                      .make = MakePython},
};

std::string TypeNames() {
  std::string names;
  for (const ControllerTypeDef& t : kTypes) names += std::string(names.empty() ? "" : ", ") + t.name;
  return names;
}

}  // namespace

std::span<const ControllerTypeDef> ControllerTypes() { return kTypes; }

const ControllerTypeDef* FindControllerType(std::string_view name) {
  for (const ControllerTypeDef& t : kTypes)
    if (name == t.name) return &t;
  return nullptr;
}

const ControllerTypeDef& ControllerTypeOf(const scenario::Scenario& sc) {
  const ControllerTypeDef* t = FindControllerType(sc.controller.type);
  FORMSIM_ASSERT(t != nullptr, "controller type '" + sc.controller.type + "' was not checked (CheckControllerSection)");
  return *t;
}

void CheckControllerSection(const scenario::Scenario& sc, Diagnostics& diags) {
  if (!sc.controller.enabled) return;
  const scenario::ControllerSpec& c = sc.controller;
  const ControllerTypeDef* t = FindControllerType(c.type);
  if (!t) {
    diags.Error(c.type_location, "'type' = '" + c.type + "' is not one of: " + TypeNames());
    return;
  }
  const bool library = !c.library.empty(), cls = !c.python_class.empty(), params = !c.params.empty();
  if (t->door == ControllerDoor::kPlugin && !library)
    diags.Error(c.type_location, "controller type 'plugin' needs 'library': the path of the shared library");
  if (t->door != ControllerDoor::kPlugin && library)
    diags.Error(c.library_location, "'library' belongs to controller type 'plugin'");
  if (t->door == ControllerDoor::kPython && !cls)
    diags.Error(c.type_location, "controller type 'python' needs 'class': the Python class as 'module:Class'");
  if (t->door != ControllerDoor::kPython && cls) diags.Error(c.class_location, "'class' belongs to controller type 'python'");
  if (!t->takes_params && params)
    diags.Error(c.params_location, "controller type '" + c.type + "' takes no 'params' (its keys are the controller section's own: worlds/README.md)");
  if (t->check) t->check(sc, diags);
}

}  // namespace formsim::runner
