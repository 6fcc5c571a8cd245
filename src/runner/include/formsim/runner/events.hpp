// The world's events as a schedule on the integer tick (docs/events.md): when each is applied, and the
// formation graph in force. The Simulation applies the events due at a tick in its first stage for that tick
// (before the tick is sensed, controlled, actuated and stepped), in file order for equal ticks.
#pragma once
#include <cstddef>
#include <vector>

#include "formsim/scenario/scenario.hpp"

namespace formsim::runner {

// The first physics tick at or after `at` [s]: the smallest k >= 0 with k * dt >= at (the product the
// simulation's clock forms, so an event at a time the clock shows lands exactly on that tick).
long long EventTick(double at, double dt);

// One event of sc.events on its tick.
struct ScheduledEvent {
  long long tick = 0;
  std::size_t index = 0;  // into sc.events
};

// sc.events in the order they are applied: by tick, file order for equal ticks; those after the run's last
// tick (total_ticks) are left out (the scenario warned of them).
std::vector<ScheduledEvent> ScheduleEvents(const scenario::Scenario& sc, long long total_ticks);

// The formation graph at the start: the world's edges as ids 0 .. E-1 (events.hpp, ActiveEdge).
std::vector<scenario::ActiveEdge> InitialEdges(const scenario::Scenario& sc);

}  // namespace formsim::runner
