// The safety layer (`safety:` in the world file; docs/obstacles.md): every robot's command - shipped,
// plug-in, Python controller or script alike - passes through its own CBF-QP filter
// (control::SafetyFilter) before the drive, every physics tick. Each robot filters with what it knows:
//   - its own belief (its estimator's pose, never the truth);
//   - the other robots' positions from their beacons: each robot sends its belief every beacon period
//     (`safety.beacon_period`, by default the control period). Without `comms` every beacon is heard by
//     every robot on the tick it is sent (the perfect broadcast). With `comms` the beacons travel a radio
//     of their own, a comms::Network with the world's link model (loss, latency, range; link_down events)
//     whose loss streams are RngStream(world seed, "beacon/i->j") - independent of the controllers'
//     "link/i->j", so adding the beacons changes no draw of the controllers' radio;
//   - the map (the static obstacles' footprints, known exactly).
// Per other robot it keeps the last position heard and when it was sent; at each tick the age of a
// position is now - send time. A position older than `safety.max_age` (default 3 beacon periods) is stale:
// `safety.stale: inflate` (the default) keeps it with the robot's disc grown by the distance it could have
// driven since it was sent, its top speed (wheel radius x max wheel speed) x age; `keep` uses it as it is,
// `drop` leaves the robot out (both for studies, not safe). Before a robot's first beacon arrives its start
// position (the world file's, known to every robot) stands for it, as if sent at tick 0, and ages as one.
// A command the filter leaves unchanged is passed on bit for bit; a changed one becomes a body twist. An
// infeasible QP stops the robot for that tick (v = omega = 0) and is counted (RobotSafety).
#pragma once
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "formsim/comms/network.hpp"
#include "formsim/control/robot_controller.hpp"
#include "formsim/control/safety_filter.hpp"
#include "formsim/core/clock.hpp"
#include "formsim/geom/convex.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::runner {

struct RobotSafety {
  long long ticks = 0;             // physics ticks filtered
  long long active_ticks = 0;      // ticks the filter changed the command
  long long infeasible_ticks = 0;  // ticks the QP was infeasible (the robot stopped)
  double change_sum = 0.0;         // of ||u - u_nom|| over the active ticks [m/s]
  double change_max = 0.0;         // [m/s]
  // The other robots' positions this robot used (one per other robot heard, per tick; dropped stale ones
  // are not used): how many, the sum and the largest of their ages [s].
  long long positions_used = 0;
  double age_sum = 0.0, age_max = 0.0;
  long long stale_ticks = 0;    // ticks with at least one position older than max_age (inflated, kept or dropped)
  long long unheard_ticks = 0;  // ticks with at least one other robot not heard yet (its start position used)
};

// The beacons' radio (the world's `comms`): its link model, the world seed and the physics step.
struct BeaconRadio {
  comms::LinkDef link;
  std::uint64_t seed = 0;
  double dt = 0.0;  // [s]
};

class SafetyLayer {
 public:
  // radii: each robot's footprint's radius about its axle centre [m]; drives: their limits (the top speed of
  // a stale position's inflation); obstacles: the map's footprints (world frame). `dt`: the physics step [s];
  // `control_ticks`: the control period in ticks (the default beacon period). `starts`: the robots' start
  // poses (the first position known of each). `radio`: none = the perfect broadcast. Throws InputError for a
  // bad link.
  SafetyLayer(const scenario::SafetySpec& spec, std::vector<double> radii, const std::vector<control::DriveLimits>& drives,
              std::vector<geom::Convex2> obstacles, double dt, Tick control_ticks, std::span<const Pose2> starts,
              std::optional<BeaconRadio> radio = std::nullopt);

  // The beacons of tick `tick` (call every tick, before Filter): on a beacon tick every robot i sends
  // `beliefs[i]`; then what is due is heard. `truth`: the true poses (the radio's range, as comms::Network).
  void Beacons(Tick tick, std::span<const Pose2> beliefs, std::span<const Pose2> truth);
  // Filters `nominal` (robot i's command in force) at its belief `pose` at tick `tick`; returns the command
  // to drive. Robots may be filtered in parallel (each touches only its own state).
  control::Command Filter(std::size_t i, Tick tick, const Pose2& pose, const control::Command& nominal);

  // What robot i last heard from robot j: whether a beacon at all (false: j's start position, tick 0), the
  // position, and the tick it was sent.
  struct Heard {
    bool heard = false;
    double x = 0.0, y = 0.0;  // [m]
    Tick sent = 0;
  };
  const Heard& heard(std::size_t i, std::size_t j) const { return heard_[i * n_ + j]; }

  const std::vector<RobotSafety>& robots() const { return robots_; }
  const scenario::SafetySpec& spec() const { return spec_; }
  Tick beacon_ticks() const { return beacon_ticks_; }
  double max_age() const { return max_age_; }  // [s]
  // The beacons' radio (its per-link counters; world events switch its links), or nullptr: perfect broadcast.
  const comms::Network* radio() const { return net_ ? &*net_ : nullptr; }
  comms::Network* radio() { return net_ ? &*net_ : nullptr; }
  // World events on the beacons' radio (as on the controllers'; no-ops for the perfect broadcast): the links
  // between robots a and b, or every link of a when b < 0, go down (every beacon over them is lost) or up;
  // every link's loss or latency changes from now on.
  void SetLinks(RobotId a, RobotId b, bool up);
  void ChangeLinks(std::optional<double> loss, std::optional<double> latency);
  // The beacons over every directed link: the radio's totals, or the perfect broadcast's (all delivered).
  comms::LinkCounters BeaconTotals() const;

 private:
  scenario::SafetySpec spec_;
  std::size_t n_;
  double dt_;
  std::vector<double> radii_;
  std::vector<control::DriveLimits> drives_;
  std::vector<double> top_speed_;  // per robot [m/s]
  std::vector<geom::Convex2> obstacles_;
  Tick beacon_ticks_;
  double max_age_;  // [s]
  std::optional<comms::Network> net_;
  std::vector<Pose2> from_;  // the senders' poses of the beacon being sent (scratch)
  std::vector<RobotId> others_;  // scratch: every robot but the sender
  std::vector<control::SafetyFilter> filters_;
  std::vector<Heard> heard_;  // n x n, [i * n + j]: what i heard from j
  std::vector<std::vector<control::SafetyNeighbour>> scratch_;  // per robot (threads filter robots apart)
  std::vector<RobotSafety> robots_;
  long long perfect_sent_ = 0;  // beacons of the perfect broadcast (one per directed pair and beacon tick)
};

}  // namespace formsim::runner
