// The world's events on the tick (events.hpp).
#include "formsim/runner/events.hpp"

#include <algorithm>
#include <cmath>

namespace formsim::runner {

long long EventTick(double at, double dt) {
  long long k = std::max(0LL, static_cast<long long>(std::ceil(at / dt)));
  while (k > 0 && static_cast<double>(k - 1) * dt >= at) --k;
  while (static_cast<double>(k) * dt < at) ++k;
  return k;
}

std::vector<ScheduledEvent> ScheduleEvents(const scenario::Scenario& sc, long long total_ticks) {
  std::vector<ScheduledEvent> out;
  for (std::size_t k = 0; k < sc.events.size(); ++k) {
    if (sc.events[k].at > sc.duration) continue;
    const long long tick = EventTick(sc.events[k].at, sc.physics.dt);
    if (tick <= total_ticks) out.push_back({tick, k});
  }
  std::stable_sort(out.begin(), out.end(), [](const ScheduledEvent& a, const ScheduledEvent& b) { return a.tick < b.tick; });
  return out;
}

std::vector<scenario::ActiveEdge> InitialEdges(const scenario::Scenario& sc) {
  std::vector<scenario::ActiveEdge> out;
  for (std::size_t k = 0; k < sc.formation.edges.size(); ++k) {
    const auto& e = sc.formation.edges[k];
    out.push_back({static_cast<int>(k), e.i, e.j, e.separation, e.weight});
  }
  return out;
}

}  // namespace formsim::runner
