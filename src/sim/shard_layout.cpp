// Shard layout: overlap components through a uniform grid, the initial packing, and the merge moves.
#include "shard_layout.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace formsim::sim::detail {
namespace {

// Grid coordinates are clamped here so that a robot thrown far away (or a NaN pose) still gets a key.
constexpr double kMaxCell = 1 << 30;

std::int64_t CellCoord(double v, double cell) {
  const double c = std::floor(v / cell);
  return static_cast<std::int64_t>(c > kMaxCell ? kMaxCell : c < -kMaxCell ? -kMaxCell : (c == c ? c : 0.0));
}

std::uint64_t Key(std::int64_t cx, std::int64_t cy) {
  return (static_cast<std::uint64_t>(cx + (1LL << 31)) << 32) | static_cast<std::uint64_t>(cy + (1LL << 31));
}

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

void Unite(std::vector<int>& parent, int a, int b) {
  a = Find(parent, a);
  b = Find(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root is the smallest index
}

bool Touch(const Box2& a, const Box2& b) {
  return a.min_x <= b.max_x && b.min_x <= a.max_x && a.min_y <= b.max_y && b.min_y <= a.max_y;
}

// Interleaves the bits of two 32-bit numbers (Morton order).
std::uint64_t Morton(std::uint32_t x, std::uint32_t y) {
  auto spread = [](std::uint64_t v) {
    v = (v | (v << 16)) & 0x0000FFFF0000FFFFULL;
    v = (v | (v << 8)) & 0x00FF00FF00FF00FFULL;
    v = (v | (v << 4)) & 0x0F0F0F0F0F0F0F0FULL;
    v = (v | (v << 2)) & 0x3333333333333333ULL;
    v = (v | (v << 1)) & 0x5555555555555555ULL;
    return v;
  };
  return spread(x) | (spread(y) << 1);
}

}  // namespace

void OverlapComponents(const std::vector<Box2>& boxes, LayoutScratch& s, std::vector<int>& comp) {
  const int n = static_cast<int>(boxes.size());
  double cell = 1e-3;  // at least one box fits a cell, so a box spans at most 2 x 2 cells
  for (const Box2& b : boxes) cell = std::max({cell, b.max_x - b.min_x, b.max_y - b.min_y});
  s.cells.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) s.cells[i] = {Key(CellCoord(boxes[i].min_x, cell), CellCoord(boxes[i].min_y, cell)), i};
  std::sort(s.cells.begin(), s.cells.end());
  s.parent.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) s.parent[i] = i;
  for (int i = 0; i < n; ++i) {
    const std::int64_t cx = CellCoord(boxes[i].min_x, cell), cy = CellCoord(boxes[i].min_y, cell);
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const std::uint64_t key = Key(cx + dx, cy + dy);
        auto it = std::lower_bound(s.cells.begin(), s.cells.end(), std::pair<std::uint64_t, int>{key, -1});
        for (; it != s.cells.end() && it->first == key; ++it)
          if (it->second > i && Touch(boxes[i], boxes[it->second])) Unite(s.parent, i, it->second);
      }
    }
  }
  comp.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) comp[i] = Find(s.parent, i);
}

std::vector<int> PackComponents(const std::vector<Box2>& boxes, const std::vector<int>& comp, int capacity) {
  const int n = static_cast<int>(boxes.size());
  std::vector<int> shard(static_cast<std::size_t>(n), 0);
  if (n <= capacity) return shard;
  double min_x = boxes[0].min_x, min_y = boxes[0].min_y, cell = 1e-3;
  for (const Box2& b : boxes) {
    min_x = std::min(min_x, b.min_x);
    min_y = std::min(min_y, b.min_y);
    cell = std::max({cell, b.max_x - b.min_x, b.max_y - b.min_y});
  }
  // Components (by root = first robot) in Morton order of their first robot's cell; ties by index.
  std::map<int, int> size;  // root -> robots
  for (int i = 0; i < n; ++i) ++size[comp[i]];
  std::vector<std::pair<std::uint64_t, int>> roots;
  for (const auto& [root, count] : size) {
    const auto cx = static_cast<std::uint32_t>(std::min(kMaxCell, std::floor((boxes[root].min_x - min_x) / cell)));
    const auto cy = static_cast<std::uint32_t>(std::min(kMaxCell, std::floor((boxes[root].min_y - min_y) / cell)));
    roots.push_back({Morton(cx, cy), root});
  }
  std::sort(roots.begin(), roots.end());
  const int shards = (n + capacity - 1) / capacity;
  const int target = (n + shards - 1) / shards;  // equal shares, at most capacity
  std::map<int, int> shard_of_root;
  int current = 0, filled = 0;
  for (const auto& [key, root] : roots) {
    const int count = size[root];
    if (filled > 0 && filled + count > target) {
      ++current;
      filled = 0;
    }
    shard_of_root[root] = current;
    filled += count;
  }
  // Renumber so that shard 0 holds robot 0 and numbers rise with the first robot of each shard.
  std::map<int, int> renumber;
  for (int i = 0; i < n; ++i) {
    const int s = shard_of_root[comp[i]];
    if (!renumber.count(s)) renumber.emplace(s, static_cast<int>(renumber.size()));
    shard[i] = renumber[s];
  }
  return shard;
}

std::vector<std::pair<int, int>> MergeMoves(const std::vector<int>& comp, const std::vector<int>& shard_of,
                                            LayoutScratch& s) {
  const int n = static_cast<int>(comp.size());
  std::vector<std::pair<int, int>> moves;
  bool spread = false;
  for (int i = 0; i < n && !spread; ++i) spread = shard_of[i] != shard_of[comp[i]];
  if (!spread) return moves;
  s.order.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) s.order[i] = i;
  std::stable_sort(s.order.begin(), s.order.end(), [&](int a, int b) { return comp[a] < comp[b]; });
  for (int begin = 0; begin < n;) {
    int end = begin;
    while (end < n && comp[s.order[end]] == comp[s.order[begin]]) ++end;
    std::map<int, int> count;  // shard -> robots of this component
    for (int k = begin; k < end; ++k) ++count[shard_of[s.order[k]]];
    if (count.size() > 1) {
      int target = count.begin()->first;
      for (const auto& [shard, c] : count)
        if (c > count[target]) target = shard;
      for (int k = begin; k < end; ++k)
        if (shard_of[s.order[k]] != target) moves.push_back({s.order[k], target});
    }
    begin = end;
  }
  std::sort(moves.begin(), moves.end());
  return moves;
}

}  // namespace formsim::sim::detail
