// The controller types a world can name (`controller.type`), one row each: what the type is, which of the
// controller section's keys it takes, how it is checked when the world is prepared and how its team is
// built. The world file's parser, Prepare's checks, the factory (MakeControllers), the CLI and the Python
// door all read this table; adding a controller type is adding a row (docs/controllers.md lists them,
// and tests/unit/runner/test_controller_registry.cpp fails when that list and this table differ).
#pragma once
#include <span>
#include <string>
#include <string_view>

#include "formsim/core/diagnostics.hpp"
#include "formsim/runner/controllers.hpp"

namespace formsim::runner {

// How a type's controllers come in.
enum class ControllerDoor {
  kBuiltIn,  // shipped with formsim
  kPlugin,   // a shared library (controller.library)
  kPython,   // a Python class (controller.class): only from formsim's Python package
};

struct ControllerTypeDef {
  const char* name;          // controller.type
  const char* summary;       // one line, for messages and --help
  ControllerDoor door = ControllerDoor::kBuiltIn;
  bool centralized = false;  // one TeamController for the team (no messages)
  bool dmpc = false;         // the paper's DMPC keys (horizons, Q, S, tail, arc_progress, constraints) and model checks apply
  bool takes_params = false; // controller.params (a map of numbers, checked by `check` or by the controller)
  // Every problem of the world's controller section for this type into `diags`, with its place, without
  // building anything heavy (nullptr: none beyond the common ones). Called by Prepare and by the sweep's
  // validation of each expanded world.
  void (*check)(const scenario::Scenario& sc, Diagnostics& diags) = nullptr;
  // Whether Prepare builds the team once to check it (a plug-in: open the library, call the constructors).
  bool build_to_check = false;
  // Fills set.team or set.team_controller (set.tasks, type and period are set). Throws InputError naming
  // the world's key for what it cannot build.
  void (*make)(const PreparedWorld& world, ControllerSet& set) = nullptr;
};

// Every type, in the order docs/controllers.md lists them.
std::span<const ControllerTypeDef> ControllerTypes();
// The row of `name`, or nullptr.
const ControllerTypeDef* FindControllerType(std::string_view name);
// The world's row: FORMSIM_ASSERT that the world was checked (CheckControllerSection), so it exists.
const ControllerTypeDef& ControllerTypeOf(const scenario::Scenario& sc);

// The controller section against the table: the type is one of ControllerTypes() (else an error listing
// them at controller.type), `library` / `class` / `params` only where the type takes them and present where
// it needs them, then the type's own check. Nothing without a controller section.
void CheckControllerSection(const scenario::Scenario& sc, Diagnostics& diags);

}  // namespace formsim::runner
