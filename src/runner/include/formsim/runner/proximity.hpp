// Contacts and clearances of a run (issue 21), for every run and every controller, measured after every
// physics step:
//   - contacts: every robot-robot and robot-obstacle pair the plant reports touching (Bullet's contact
//     manifolds, sim::Contact); a contact event is a pair that touches after a step in which it did not. On a
//     plant without contacts (the kinematic unicycle, where robots pass through each other) the pairs whose
//     footprints overlap count instead (source "footprint_overlap");
//   - distances: between robot footprints (each robot's collision shapes projected on the ground,
//     sim::RobotFootprint, not their centres) and from each robot's footprint to the nearest obstacle's.
// Both use a broadphase (geom::GridIndex): a robot looks only at what may be nearer than its smallest
// distance so far (or kNearPairM), never at every robot and obstacle. Of those, the exact distance
// (geom::Distance) is computed only where a lower bound (bounding circles, then the footprints'
// projections on the line between them) says it may change a figure: the robot's smallest distance, the
// pair's (below kNearPairM), or an overlap. The robots are measured in parallel (each writes only its own
// RobotProximity and its chunk's list of near pairs); the lists are merged in robot order afterwards, so the
// figures do not depend on the thread count.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "formsim/core/types.hpp"
#include "formsim/geom/nearest.hpp"
#include "formsim/geom/obstacle.hpp"
#include "formsim/sim/physics_world.hpp"

namespace formsim::runner {

class Parallel;

// Pairs closer than this at some step are listed with their own smallest distance [m] (about a robot's size).
inline constexpr double kNearPairM = 0.5;

enum class ContactSource { kManifolds, kFootprintOverlap };
const char* ToString(ContactSource s);

// One pair of bodies over the run: robot a and robot b (a < b), or robot a and obstacle b.
struct PairRecord {
  sim::Contact::Kind kind = sim::Contact::Kind::kRobotRobot;
  int a = 0, b = 0;
  double min_distance = 0.0;  // smallest footprint distance [m] (at the steps it was measured: below kNearPairM)
  double min_distance_t = 0.0;  // when [s]
  long long events = 0;       // contact events
  double first_contact_t = -1.0;  // [s], -1: never touched
  long long contact_steps = 0;    // physics steps in contact
  double max_impulse = 0.0;       // largest normal impulse in one step [N s] (manifolds)
  bool in_contact = false;        // after the latest step
};

// One robot's smallest distances over the run.
struct RobotProximity {
  double min_separation = 0.0, min_separation_t = 0.0;  // to the nearest robot's footprint [m], when [s] (+inf: alone)
  int nearest_robot = -1;
  double min_clearance = 0.0, min_clearance_t = 0.0;    // to the nearest obstacle's footprint [m] (+inf: none)
  int nearest_obstacle = -1;
  long long contact_events = 0;  // events of the pairs it is in
};

class ProximityMonitor {
 public:
  // `footprints`: each robot's, in its robot frame; `statics`: the world's static bodies. `source`: where
  // contacts come from.
  // `parallel` (may be null: one thread): where the robots' distances run; it must outlive the monitor.
  ProximityMonitor(std::vector<geom::Convex2> footprints, std::span<const geom::StaticBodyDef> statics, ContactSource source,
                   const Parallel* parallel = nullptr);
  // The state at time t [s] after a physics step of dt [s]: every robot's pose, the step's contacts (sorted,
  // one per pair; ignored with kFootprintOverlap). The first call (t = 0, no step) measures distances only.
  void Update(double t, double dt, std::span<const Pose2> poses, std::span<const sim::Contact> contacts);

  ContactSource source() const { return source_; }
  const std::vector<RobotProximity>& robots() const { return robots_; }
  // The pairs that came nearer than kNearPairM or touched, sorted by (kind, a, b).
  std::vector<PairRecord> Pairs() const;
  std::size_t obstacle_count() const { return static_count_; }

 private:
  static std::uint64_t Key(sim::Contact::Kind k, int a, int b);
  PairRecord& Pair(sim::Contact::Kind k, int a, int b);
  void Touch(sim::Contact::Kind k, int a, int b, double t, double dt, double impulse);
  void Distances(double t);
  // A found distance below kNearPairM (or an overlap), kept by a chunk of robots until the merge.
  struct Near {
    sim::Contact::Kind kind;
    int a, b;
    double d;
  };
  // One chunk of robots' scratch: its own grid query and what it found (storage reused from step to step).
  struct Chunk {
    geom::GridQuery query;
    std::vector<Near> near;
  };
  void MeasureRobot(std::size_t i, double t, Chunk& c);
  // Whether an exact distance d >= lb (lb a lower bound of it as computed) can change nothing: not below
  // `own_min` (the robot's smallest so far); for a pair this robot records (`pair`), not an overlap and not
  // below min(kNearPairM, the pair's smallest so far).
  bool CannotMatter(double lb, double own_min, bool pair, sim::Contact::Kind k, int a, int b) const;

  ContactSource source_;
  std::vector<geom::Convex2> local_, world_;
  std::vector<double> radius_;            // each footprint's bounding radius about the robot frame's origin [m]
  std::vector<Pose2> poses_;
  std::vector<geom::Convex2> statics_;    // every static shape's footprint (world frame)
  std::vector<int> static_owner_;         // its body's index
  std::vector<geom::Vec2> static_centre_;
  std::vector<double> static_radius_;
  std::size_t static_count_ = 0;
  geom::GridIndex robot_grid_, static_grid_;
  const Parallel* parallel_ = nullptr;
  std::vector<Chunk> chunks_;
  std::vector<geom::Aabb2> boxes_;
  std::vector<RobotProximity> robots_;
  std::unordered_map<std::uint64_t, PairRecord> pairs_;
  std::vector<std::uint64_t> touching_, touching_prev_;  // sorted keys of the pairs in contact
  std::vector<sim::Contact> overlaps_;                   // kFootprintOverlap: the step's overlapping pairs
};

}  // namespace formsim::runner
