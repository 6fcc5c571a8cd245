#include "formsim/runner/proximity.hpp"

#include "formsim/runner/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace formsim::runner {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// One robot's distances on one thread [s]: run.json stage_wall_time_s "proximity" per robot-step of
// worlds/swarm_100.yaml (no obstacles), --threads 1, 2-vCPU AMD EPYC, 2026-12-22. Fewer robots than
// kMinParallelWorkS of work (parallel.hpp) are measured inline.
constexpr double kRobotS = 1.0e-6;
// On more threads: robots per chunk (about 16 us of work each), and at most this many chunks per thread
// (robots differ in how many neighbours they measure: smaller chunks share the load).
constexpr std::size_t kChunkRobots = 16;
constexpr std::size_t kChunksPerThread = 4;
}  // namespace

const char* ToString(ContactSource s) { return s == ContactSource::kManifolds ? "bullet_manifolds" : "footprint_overlap"; }

ProximityMonitor::ProximityMonitor(std::vector<geom::Convex2> footprints, std::span<const geom::StaticBodyDef> statics,
                                   ContactSource source, const Parallel* parallel)
    : source_(source), local_(std::move(footprints)), static_count_(statics.size()), parallel_(parallel) {
  const std::size_t n = local_.size();
  world_.resize(n);
  poses_.resize(n);
  boxes_.resize(n);
  for (const geom::Convex2& f : local_) radius_.push_back(geom::BoundingRadius(f, {0.0, 0.0}));
  robots_.assign(n, RobotProximity{kInf, 0.0, -1, kInf, 0.0, -1, 0});
  std::vector<geom::Aabb2> boxes;
  for (std::size_t b = 0; b < statics.size(); ++b) {
    for (geom::Convex2& f : statics[b].Footprints()) {
      const geom::Aabb2 box = geom::Bounds(f);
      const geom::Vec2 c{0.5 * (box.min_x + box.max_x), 0.5 * (box.min_y + box.max_y)};
      boxes.push_back(box);
      static_centre_.push_back(c);
      static_radius_.push_back(geom::BoundingRadius(f, c));
      statics_.push_back(std::move(f));
      static_owner_.push_back(static_cast<int>(b));
    }
  }
  static_grid_.Build(boxes);
}

std::uint64_t ProximityMonitor::Key(sim::Contact::Kind k, int a, int b) {
  return (static_cast<std::uint64_t>(k == sim::Contact::Kind::kRobotObstacle) << 63) |
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 31) | static_cast<std::uint64_t>(static_cast<std::uint32_t>(b));
}

PairRecord& ProximityMonitor::Pair(sim::Contact::Kind k, int a, int b) {
  auto [it, added] = pairs_.try_emplace(Key(k, a, b));
  if (added) {
    it->second.kind = k;
    it->second.a = a;
    it->second.b = b;
    it->second.min_distance = kInf;
  }
  return it->second;
}

void ProximityMonitor::Touch(sim::Contact::Kind k, int a, int b, double t, double dt, double impulse) {
  PairRecord& p = Pair(k, a, b);
  const std::uint64_t key = Key(k, a, b);
  if (!std::binary_search(touching_prev_.begin(), touching_prev_.end(), key)) {
    ++p.events;
    ++robots_[static_cast<std::size_t>(a)].contact_events;
    if (k == sim::Contact::Kind::kRobotRobot) ++robots_[static_cast<std::size_t>(b)].contact_events;
    if (p.first_contact_t < 0) p.first_contact_t = t;
  }
  if (dt > 0) ++p.contact_steps;
  p.max_impulse = std::max(p.max_impulse, impulse);
  p.in_contact = true;
  touching_.push_back(key);
}

void ProximityMonitor::Update(double t, double dt, std::span<const Pose2> poses, std::span<const sim::Contact> contacts) {
  std::swap(touching_, touching_prev_);
  touching_.clear();
  for (const std::uint64_t key : touching_prev_) pairs_.at(key).in_contact = false;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    poses_[i] = poses[i];
    geom::TransformInto(local_[i], poses[i], world_[i]);
    boxes_[i] = geom::Bounds(world_[i]);
  }
  if (source_ == ContactSource::kManifolds)
    for (const sim::Contact& c : contacts) Touch(c.kind, c.a, c.b, t, dt, c.impulse);
  overlaps_.clear();
  Distances(t);
  if (source_ == ContactSource::kFootprintOverlap) {  // the overlapping pairs Distances() found, in order
    std::sort(overlaps_.begin(), overlaps_.end(), [](const sim::Contact& x, const sim::Contact& y) {
      return Key(x.kind, x.a, x.b) < Key(y.kind, y.a, y.b);
    });
    for (std::size_t k = 0; k < overlaps_.size(); ++k) {
      const sim::Contact& c = overlaps_[k];
      if (k == 0 || Key(c.kind, c.a, c.b) != Key(overlaps_[k - 1].kind, overlaps_[k - 1].a, overlaps_[k - 1].b))
        Touch(c.kind, c.a, c.b, t, dt, 0.0);
    }
  }
  std::sort(touching_.begin(), touching_.end());
}

bool ProximityMonitor::CannotMatter(double lb, double own_min, bool pair, sim::Contact::Kind k, int a, int b) const {
  if (!(lb >= own_min)) return false;
  if (!pair) return true;
  if (source_ == ContactSource::kFootprintOverlap && !(lb > 0.0)) return false;
  if (lb >= kNearPairM) return true;
  const auto it = pairs_.find(Key(k, a, b));  // read only: the merge after the parallel part writes
  return it != pairs_.end() && lb >= it->second.min_distance;
}

// Robot i's distances at t: its RobotProximity, and the near pairs into c. The grid visits the same regions
// in the same order as a plain loop over "exact distance of every candidate the circles do not rule out"
// would (the rings stop at max(smallest so far, kNearPairM), which the skipped distances could not have
// lowered), so the first nearest of several at the same distance is the same.
void ProximityMonitor::MeasureRobot(std::size_t i, double t, Chunk& c) {
  RobotProximity& r = robots_[i];
  const geom::Vec2 ci{poses_[i].x, poses_[i].y};
  auto near = [&](sim::Contact::Kind k, int a, int b, double d) {
    if (d < kNearPairM) c.near.push_back({k, a, b, d});  // overlaps (d <= 0) included
  };
  auto axis = [](geom::Vec2 from, geom::Vec2 to, geom::Vec2& u) {
    const double len = geom::Norm(to - from);
    if (!(len > 0.0)) return false;
    u = (1.0 / len) * (to - from);
    return true;
  };
  geom::Vec2 u;
  if (poses_.size() >= 2) {
    auto interest = [&] { return std::max(r.min_separation, kNearPairM); };
    robot_grid_.Nearest(ci, radius_[i], c.query, [&](std::size_t j) {
      if (j == i) return interest();
      const geom::Vec2 cj{poses_[j].x, poses_[j].y};
      const double lb = std::hypot(cj.x - ci.x, cj.y - ci.y) - radius_[i] - radius_[j];
      if (lb >= interest()) return interest();
      const int a = static_cast<int>(i), b = static_cast<int>(j);
      if (axis(ci, cj, u) && CannotMatter(geom::DistanceLowerBound(world_[i], world_[j], u), r.min_separation, i < j,
                                          sim::Contact::Kind::kRobotRobot, a, b))
        return interest();
      const double d = geom::Distance(world_[i], world_[j]);
      if (d < r.min_separation) {
        r.min_separation = d;
        r.min_separation_t = t;
        r.nearest_robot = b;
      }
      if (i < j) near(sim::Contact::Kind::kRobotRobot, a, b, d);
      return interest();
    });
  }
  if (!statics_.empty()) {
    auto interest = [&] { return std::max(r.min_clearance, kNearPairM); };
    static_grid_.Nearest(ci, radius_[i], c.query, [&](std::size_t k) {
      const double lb = std::hypot(static_centre_[k].x - ci.x, static_centre_[k].y - ci.y) - radius_[i] - static_radius_[k];
      if (lb >= interest()) return interest();
      const int a = static_cast<int>(i), b = static_owner_[k];
      if (axis(ci, static_centre_[k], u) && CannotMatter(geom::DistanceLowerBound(world_[i], statics_[k], u), r.min_clearance,
                                                         true, sim::Contact::Kind::kRobotObstacle, a, b))
        return interest();
      const double d = geom::Distance(world_[i], statics_[k]);
      if (d < r.min_clearance) {
        r.min_clearance = d;
        r.min_clearance_t = t;
        r.nearest_obstacle = b;
      }
      near(sim::Contact::Kind::kRobotObstacle, a, b, d);
      return interest();
    });
  }
}

void ProximityMonitor::Distances(double t) {
  const std::size_t n = poses_.size();
  if (n >= 2) robot_grid_.Build(boxes_);
  // Chunks of consecutive robots: one on one thread; on more, enough for the threads to share the load.
  const int threads = parallel_ ? parallel_->threads() : 1;
  const bool worth = threads > 1 && static_cast<double>(n) * kRobotS >= kMinParallelWorkS;
  const std::size_t chunks =
      worth ? std::clamp<std::size_t>(n / kChunkRobots, 1, kChunksPerThread * static_cast<std::size_t>(threads)) : 1;
  if (chunks_.size() != chunks) chunks_.resize(chunks);
  auto measure = [this, n, chunks, t](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      Chunk& c = chunks_[k];
      c.near.clear();
      for (std::size_t i = k * n / chunks; i < (k + 1) * n / chunks; ++i) MeasureRobot(i, t, c);
    }
  };
  if (chunks > 1) parallel_->For(chunks, measure, 1);
  else measure(0, 1);
  // The merge, in robot order (a pair's smallest distance is one value whatever the order; overlaps_ is sorted).
  const bool overlap = source_ == ContactSource::kFootprintOverlap;
  for (const Chunk& c : chunks_) {
    for (const Near& x : c.near) {
      if (overlap && x.d <= 0.0) overlaps_.push_back({x.kind, x.a, x.b, x.d, 0.0});
      if (x.d >= kNearPairM) continue;
      PairRecord& p = Pair(x.kind, x.a, x.b);
      if (x.d < p.min_distance) {
        p.min_distance = x.d;
        p.min_distance_t = t;
      }
    }
  }
}

std::vector<PairRecord> ProximityMonitor::Pairs() const {
  std::vector<PairRecord> out;
  for (const auto& [key, p] : pairs_) out.push_back(p);
  std::sort(out.begin(), out.end(), [](const PairRecord& x, const PairRecord& y) {
    return Key(x.kind, x.a, x.b) < Key(y.kind, y.a, y.b);
  });
  return out;
}

}  // namespace formsim::runner
