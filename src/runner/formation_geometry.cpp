// A formation world's geometry for a run (formation_geometry.hpp).
#include "formsim/runner/formation_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "formsim/core/diagnostics.hpp"

namespace formsim::runner {
namespace {

// Potentials of the separations by breadth-first search from the lowest id of each connected part, o_j = o_i -
// s^R_ij, then shifted so that the largest of each part is 0 (its front). Separations around cycles add up
// (the pre-run check refuses a world where they do not), so the search order does not matter.
std::vector<double> Places(const scenario::Scenario& sc) {
  const std::size_t n = sc.robots.size();
  std::vector<std::vector<std::pair<std::size_t, double>>> adj(n);
  for (const auto& e : sc.formation.edges) {
    adj[static_cast<std::size_t>(e.i)].push_back({static_cast<std::size_t>(e.j), -e.separation});
    adj[static_cast<std::size_t>(e.j)].push_back({static_cast<std::size_t>(e.i), e.separation});
  }
  std::vector<double> o(n, 0.0);
  std::vector<int> part(n, -1);
  int parts = 0;
  for (std::size_t r = 0; r < n; ++r) {
    if (part[r] >= 0) continue;
    std::deque<std::size_t> queue{r};
    part[r] = parts;
    while (!queue.empty()) {
      const std::size_t i = queue.front();
      queue.pop_front();
      for (const auto& [j, d] : adj[i]) {
        if (part[j] >= 0) continue;
        part[j] = parts;
        o[j] = o[i] + d;
        queue.push_back(j);
      }
    }
    ++parts;
  }
  std::vector<double> front(static_cast<std::size_t>(parts), -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i) front[static_cast<std::size_t>(part[i])] = std::max(front[static_cast<std::size_t>(part[i])], o[i]);
  for (std::size_t i = 0; i < n; ++i) o[i] -= front[static_cast<std::size_t>(part[i])];
  return o;
}

}  // namespace

FormationGeometry MakeFormationGeometry(const scenario::Scenario& sc) {
  const scenario::FormationSpec& f = sc.formation;
  FORMSIM_ASSERT(f.enabled && f.base != nullptr, "MakeFormationGeometry: a formation with a built base path");
  FormationGeometry g;
  const path::Path& base = *f.base;
  const std::size_t n = sc.robots.size();
  for (const auto& r : sc.robots) {
    g.paths.push_back(r.path_radius > 0.0 && base.kind() == path::Kind::kCircle
                          ? path::ParallelPath::Concentric(f.base, r.path_radius)
                          : path::ParallelPath(f.base, r.offset));
    g.start_sigma.push_back(g.paths.back().Project({r.start.x, r.start.y}, std::nan("")).sigma);
  }
  g.place = Places(sc);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += g.start_sigma[i] - g.place[i];
  g.front_sigma0 = n ? sum / static_cast<double>(n) : 0.0;
  g.reference.speed = f.speed;
  g.reference.deceleration = f.deceleration;
  if (f.paper_circle) g.reference.yaw_rate = f.omega_r;
  if (!base.closed()) g.reference.stop_distance = std::max(0.0, base.length() - g.front_sigma0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = sc.robots[i];
    double s0 = g.front_sigma0 + g.place[i];
    if (r.reference_along) s0 = *r.reference_along;
    else if (f.paper_circle) s0 = (f.omega_r >= 0.0 ? 1.0 : -1.0) * f.base_radius * r.phase;
    g.reference_sigma0.push_back(s0);
  }
  return g;
}

}  // namespace formsim::runner
