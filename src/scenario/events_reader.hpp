// Reading the `events:` list of a world file (events.hpp; worlds/README.md "events").
#pragma once
#include "formsim/scenario/scenario.hpp"
#include "formsim/scenario/yaml_reader.hpp"

namespace formsim::scenario::detail {

// The events of `top` (after robots, the formation's edges and the sections they need have been read): each
// entry's time, name and one action, the robots and edges it names, whether the world has what it acts on
// (a drive, sensors, a radio, a formation), and the formation graph after every change in time order (edges
// that must exist, cycles are checked by the runner). Fills sc.events and sc.formation_edges. An event after
// the end of the run is a warning.
void ReadEvents(YamlMap& top, Scenario& sc, Diagnostics& diags);

}  // namespace formsim::scenario::detail
