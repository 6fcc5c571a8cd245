#include "formsim/runner/proximity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace formsim::runner {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

const char* ToString(ContactSource s) { return s == ContactSource::kManifolds ? "bullet_manifolds" : "footprint_overlap"; }

ProximityMonitor::ProximityMonitor(std::vector<geom::Convex2> footprints, std::span<const geom::StaticBodyDef> statics,
                                   ContactSource source)
    : source_(source), local_(std::move(footprints)), static_count_(statics.size()) {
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

void ProximityMonitor::Distances(double t) {
  const std::size_t n = poses_.size();
  const bool overlap = source_ == ContactSource::kFootprintOverlap;
  auto near = [&](sim::Contact::Kind k, int a, int b, double d) {
    if (overlap && d <= 0.0) overlaps_.push_back({k, a, b, d, 0.0});
    if (d >= kNearPairM) return;
    PairRecord& p = Pair(k, a, b);
    if (d < p.min_distance) {
      p.min_distance = d;
      p.min_distance_t = t;
    }
  };
  if (n >= 2) robot_grid_.Build(boxes_);
  for (std::size_t i = 0; i < n; ++i) {
    RobotProximity& r = robots_[i];
    const geom::Vec2 ci{poses_[i].x, poses_[i].y};
    // Exact distances only for what may be a new smallest distance (below the run's and this step's best so
    // far) or a near pair; the rings stop beyond that.
    if (n >= 2) {
      double best = kInf;
      auto interest = [&] { return std::max(std::min(r.min_separation, best), kNearPairM); };
      robot_grid_.Nearest(ci, radius_[i], query_, [&](std::size_t j) {
        if (j == i) return interest();
        const double lb = std::hypot(poses_[j].x - ci.x, poses_[j].y - ci.y) - radius_[i] - radius_[j];
        if (lb >= interest()) return interest();
        const double d = geom::Distance(world_[i], world_[j]);
        best = std::min(best, d);
        if (d < r.min_separation) {
          r.min_separation = d;
          r.min_separation_t = t;
          r.nearest_robot = static_cast<int>(j);
        }
        if (i < j) near(sim::Contact::Kind::kRobotRobot, static_cast<int>(i), static_cast<int>(j), d);
        return interest();
      });
    }
    if (!statics_.empty()) {
      double best = kInf;
      auto interest = [&] { return std::max(std::min(r.min_clearance, best), kNearPairM); };
      static_grid_.Nearest(ci, radius_[i], query_, [&](std::size_t k) {
        const double lb = std::hypot(static_centre_[k].x - ci.x, static_centre_[k].y - ci.y) - radius_[i] - static_radius_[k];
        if (lb >= interest()) return interest();
        const double d = geom::Distance(world_[i], statics_[k]);
        best = std::min(best, d);
        if (d < r.min_clearance) {
          r.min_clearance = d;
          r.min_clearance_t = t;
          r.nearest_obstacle = static_owner_[k];
        }
        near(sim::Contact::Kind::kRobotObstacle, static_cast<int>(i), static_owner_[k], d);
        return interest();
      });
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
