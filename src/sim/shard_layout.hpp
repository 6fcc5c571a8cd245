// Which robots share a Bullet world ("shard"). Robots whose reach boxes overlap may touch within the next
// step, so they must be in one world; robots that cannot touch may sit in different worlds, which are
// stepped independently (and in parallel). Plain data only; physics_world.cpp owns the Bullet side.
// Every function here is a pure function of its inputs (never of the thread count).
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

namespace formsim::sim::detail {

// A robot's reach in the ground plane [m]: its colliders' AABB grown by a margin.
struct Box2 {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
};

// Reused buffers (no allocation per step once warm).
struct LayoutScratch {
  std::vector<std::pair<std::uint64_t, int>> cells;  // (grid cell key, robot), sorted
  std::vector<int> parent;                           // union-find over robots
  std::vector<int> order;
};

// comp[i] = the smallest robot index of i's component in the overlap graph of `boxes` (boxes that touch
// or overlap are joined). O(N log N) through a uniform grid.
void OverlapComponents(const std::vector<Box2>& boxes, LayoutScratch& scratch, std::vector<int>& comp);

// The initial layout: components in the order of a space-filling curve over their first robot, packed
// into ceil(N / capacity) shards of about equal size, N / ceil(N / capacity) robots each at most (so
// that threads get equal shares: 100 robots at capacity 32 are 4 x 25, not 32 + 32 + 32 + 4; a larger
// component gets a shard of its own). Returns the shard of every robot; shard 0 holds robot 0. With
// N <= capacity every robot is in shard 0.
std::vector<int> PackComponents(const std::vector<Box2>& boxes, const std::vector<int>& comp, int capacity);

// Robots to move so that every component lies in one shard: a component spread over several shards goes
// to the shard that holds most of its robots (ties: the lowest shard index). Returns (robot, new shard),
// robots ascending; empty when nothing spans shards (the usual step).
std::vector<std::pair<int, int>> MergeMoves(const std::vector<int>& comp, const std::vector<int>& shard_of,
                                            LayoutScratch& scratch);

}  // namespace formsim::sim::detail
