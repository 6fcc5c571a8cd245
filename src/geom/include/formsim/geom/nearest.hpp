// A broadphase for nearest-region queries: regions on a uniform grid (each in every cell its box covers),
// searched ring by ring around the query until no unseen region can be nearer than the best found. Build is
// O(regions + cells) and reuses its storage (no allocation once warm); a query looks at the few cells
// around it, not at every region.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "formsim/geom/convex.hpp"

namespace formsim::geom {

// Per-query scratch (a thread's own): which regions a query has visited.
struct GridQuery {
  std::vector<std::uint32_t> seen;
  std::uint32_t stamp = 0;
};

class GridIndex {
 public:
  // Indexes regions 0..n-1 by their boxes. The cell size follows the regions' spread (about one region per
  // cell, never below `min_cell` [m]); at most about 4 n + 64 cells.
  void Build(std::span<const Aabb2> boxes, double min_cell = 0.25);
  std::size_t size() const { return n_; }

  // Visits candidate regions around `centre` for a query whose every point lies within `radius` [m] of it:
  // visit(region) returns the best distance known after looking at it (+inf: none yet). Rings stop when the
  // next cannot hold a region nearer than that. Each region is visited at most once.
  template <class Visit>
  void Nearest(Vec2 centre, double radius, GridQuery& q, Visit&& visit) const;

 private:
  long long CellX(double x) const;
  long long CellY(double y) const;
  std::size_t n_ = 0;
  double x0_ = 0.0, y0_ = 0.0, h_ = 1.0;
  long long nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> start_;  // CSR: cell c holds ids_[start_[c] .. start_[c + 1])
  std::vector<std::uint32_t> ids_;
  std::vector<std::uint32_t> fill_;
  std::vector<Aabb2> boxes_;
};

template <class Visit>
void GridIndex::Nearest(Vec2 centre, double radius, GridQuery& q, Visit&& visit) const {
  if (n_ == 0) return;
  if (q.seen.size() < n_) q.seen.assign(n_, 0);
  if (++q.stamp == 0) {  // wrapped: start over
    std::fill(q.seen.begin(), q.seen.end(), 0u);
    q.stamp = 1;
  }
  const long long cx = CellX(centre.x), cy = CellY(centre.y);
  // The first ring that reaches the grid, and the last that holds any of it.
  const long long dx = cx < 0 ? -cx : (cx >= nx_ ? cx - nx_ + 1 : 0);
  const long long dy = cy < 0 ? -cy : (cy >= ny_ ? cy - ny_ + 1 : 0);
  const long long k0 = std::max(dx, dy);
  const long long k1 = std::max({cx, nx_ - 1 - cx, cy, ny_ - 1 - cy});
  double best = std::numeric_limits<double>::infinity();
  auto cell = [&](long long ix, long long iy) {
    if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return;
    const std::size_t c = static_cast<std::size_t>(iy * nx_ + ix);
    for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k) {
      const std::uint32_t id = ids_[k];
      if (q.seen[id] == q.stamp) continue;
      q.seen[id] = q.stamp;
      best = std::min(best, visit(static_cast<std::size_t>(id)));
    }
  };
  for (long long k = k0; k <= k1; ++k) {
    // Every point of a region not seen yet lies in ring k or beyond: at least (k - 1) h from the centre.
    if (static_cast<double>(k - 1) * h_ - radius > best) break;
    if (k == 0) {
      cell(cx, cy);
      continue;
    }
    const long long xa = std::max(cx - k, 0LL), xb = std::min(cx + k, nx_ - 1);
    const long long ya = std::max(cy - k + 1, 0LL), yb = std::min(cy + k - 1, ny_ - 1);
    for (long long ix = xa; ix <= xb; ++ix) {
      cell(ix, cy - k);
      cell(ix, cy + k);
    }
    for (long long iy = ya; iy <= yb; ++iy) {
      cell(cx - k, iy);
      cell(cx + k, iy);
    }
  }
}

}  // namespace formsim::geom
