// The ranges in which a world gives an accurate single-precision Bullet simulation (worlds/README.md,
// 'Ranges'), checked after parsing: outside them an input error or a warning that names the key and
// the figure. Also the bounds that keep every time and rate convertible to whole physics ticks.
#include "formsim/scenario/ranges.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "formsim/scenario/yaml_reader.hpp"

namespace formsim::scenario {
namespace {

std::string Fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A step [s] as 1/n when it is the reciprocal of a whole number of Hz (1/60), else as a number.
std::string FmtStep(double dt) {
  const double hz = 1.0 / dt, n = std::round(hz);
  if (n >= 1 && std::abs(hz - n) <= 1e-6 * n) return "1/" + Fmt(n);
  return Fmt(dt);
}

// The node at a key path such as "robots[1].start.x" (undefined if any part is missing). Read-only: a
// YAML::Node's operator= and non-const operator[] would write into the tree, so reset() and const access.
YAML::Node NodeAt(const YAML::Node& root, const std::string& path) {
  YAML::Node node;
  node.reset(root);
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') {
      ++i;
      continue;
    }
    const YAML::Node& cur = node;
    YAML::Node next;
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      const std::size_t index = std::stoul(path.substr(i + 1, close - i - 1));
      if (!cur.IsSequence() || index >= cur.size()) return YAML::Node(YAML::NodeType::Undefined);
      next.reset(cur[index]);
      i = close + 1;
    } else {
      const std::size_t end = path.find_first_of(".[", i);
      const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
      if (!cur.IsMap() || !cur[key]) return YAML::Node(YAML::NodeType::Undefined);
      next.reset(cur[key]);
      i = end == std::string::npos ? path.size() : end;
    }
    node.reset(next);
  }
  return node;
}

class RangeChecker {
 public:
  RangeChecker(const YAML::Node& root, const Scenario& sc, Diagnostics& diags) : root_(root), sc_(sc), diags_(diags) {}

  // The location of `path`, or of the deepest part of it that the file has (e.g. a robot's entry).
  SourceLocation Where(std::string path) const {
    const std::string key = path;
    while (!path.empty()) {
      const YAML::Node n = NodeAt(root_, path);
      if (n.IsDefined()) return NodeLocation(n, sc_.file, key);
      const std::size_t cut = path.find_last_of(".[");
      path = cut == std::string::npos ? "" : path.substr(0, cut);
    }
    return SourceLocation{sc_.file, 0, 0, key};
  }
  void Error(const std::string& key, const std::string& msg) { diags_.Error(Where(key), msg); }
  void Warn(const std::string& key, const std::string& msg) { diags_.Warning(Where(key), msg); }

  // A position [m] against the accuracy limits of single-precision Bullet.
  void Position(const std::string& key, double value, const char* what) {
    const double a = std::abs(value);
    if (a > kMaxCoordinateM)
      Error(key, std::string(what) + " " + Fmt(value) + " m is farther than " + Fmt(kMaxCoordinateM) +
                     " m from the origin: single-precision Bullet is not accurate there (worlds/README.md, 'Ranges'); "
                     "move the world closer to the origin");
    else if (a > kAccurateCoordinateM)
      Warn(key, std::string(what) + " " + Fmt(value) + " m is farther than " + Fmt(kAccurateCoordinateM) +
                    " m from the origin: single-precision Bullet loses accuracy (circle radius error 0.16 % at 3 km, "
                    "0.6 % at 5 km; worlds/README.md, 'Ranges')");
  }
  // A time [s] that becomes a count of physics ticks.
  void Time(const std::string& key, double value) {
    if (value > kMaxTimeS)
      Error(key, "'" + key + "' = " + Fmt(value) + " s is longer than " + Fmt(kMaxTimeS) + " s (a day), the longest time a world may use");
  }
  // A rate [Hz] whose period becomes a count of physics ticks (0 = every tick where allowed).
  void Rate(const std::string& key, double value) {
    if (value > 0 && value < kMinRateHz)
      Error(key, "'" + key + "' = " + Fmt(value) + " Hz is slower than once a day (" + Fmt(kMinRateHz) + " Hz), the slowest rate a world may use");
  }

  void Run() {
    Physics();
    PhysicsRate();
    Robots();
    Times();
  }

 private:
  void Physics() {
    const auto& g = sc_.physics.gravity;
    const double norm = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (norm > kMaxGravityMps2)
      Error("physics.gravity", "gravity of " + Fmt(norm) + " m/s^2 is above " + Fmt(kMaxGravityMps2) +
                                   " m/s^2: contacts and motors are not accurate there (worlds/README.md, 'Ranges')");
    else if (norm > kAccurateGravityMps2)
      Warn("physics.gravity", "gravity of " + Fmt(norm) + " m/s^2 is above " + Fmt(kAccurateGravityMps2) +
                                  " m/s^2, outside the range formsim is tested in (worlds/README.md, 'Ranges')");
    if (sc_.plant == Plant::kBullet && !(g[2] < 0))
      Error("physics.gravity", "gravity must pull down (its z component " + Fmt(g[2]) +
                                   " m/s^2 must be negative): robots drive by pressing their wheels onto the ground");
  }

  // A physics step coarser than the study supports (docs/physics-rate.md): a warning with the figure.
  void PhysicsRate() {
    const double dt = sc_.physics.dt;
    if (sc_.plant != Plant::kBullet || !(dt > kCoarsestAccurateDtS * (1.0 + 1e-9))) return;
    Warn("physics.dt", "physics.dt " + FmtStep(dt) + " s is coarser than " + FmtStep(kCoarsestAccurateDtS) +
                           " s, the coarsest step the physics-rate study supports: at " + FmtStep(kFirstDegradedDtS) +
                           " s the paper world's formation error RMS is " + Fmt(kFormationRmsBeyondDtLimitMm) + " mm against " +
                           Fmt(kFormationRmsAtDefaultDtMm) + " mm at 1/240 s, and 2 of 3 seeds no longer settle (docs/physics-rate.md)");
  }

  void Robots() {
    const auto& f = sc_.formation;
    if (f.enabled && f.paper_circle && f.base_radius > 0 && f.base_radius < kMinLengthM)
      Error("formation.base_radius", "'base_radius' = " + Fmt(f.base_radius) + " m is below " + Fmt(kMinLengthM) + " m");
    if (f.enabled && f.paper_circle) {
      Position("formation.center[0]", f.center[0], "formation centre x");
      Position("formation.center[1]", f.center[1], "formation centre y");
    }
    if (f.enabled && !f.paper_circle && f.base) {
      const auto [lo, hi] = f.base->Bounds(0.0);
      Position("formation.path", std::max({std::abs(lo.x), std::abs(lo.y), std::abs(hi.x), std::abs(hi.y)}), "the base path reaches");
      if (f.path.kind == path::Kind::kCircle && f.path.radius < kMinLengthM)
        Error("formation.path.radius", "'radius' = " + Fmt(f.path.radius) + " m is below " + Fmt(kMinLengthM) + " m");
    }
    for (std::size_t i = 0; i < sc_.robots.size(); ++i) {
      const RobotSpec& r = sc_.robots[i];
      const std::string k = "robots[" + std::to_string(i) + "]";
      if (f.enabled && r.path_radius > 0 && r.path_radius < kMinLengthM)
        Error(k + ".path_radius", "'path_radius' = " + Fmt(r.path_radius) + " m is below " + Fmt(kMinLengthM) +
                                      " m: the controller divides by it (a denormal radius gave NaN from the fourth tick)");
      Position(k + ".start.x", r.start.x, "start x");
      Position(k + ".start.y", r.start.y, "start y");
      if (f.enabled && r.path_radius > 0 && std::abs(f.path.center[0]) <= kMaxCoordinateM && std::abs(f.path.center[1]) <= kMaxCoordinateM)
        Position(k + ".path_radius", std::hypot(f.path.center[0], f.path.center[1]) + r.path_radius, "its path reaches");
      for (const auto& [key, v] : {std::pair{"wheel_radius", r.wheel_radius}, std::pair{"track", r.track}})
        if (v && (*v < kMinLengthM || *v > kMaxLengthM))
          Error(k + "." + key, std::string("'") + key + "' = " + Fmt(*v) + " m is outside [" + Fmt(kMinLengthM) + ", " +
                                   Fmt(kMaxLengthM) + "] m, the sizes single-precision Bullet simulates accurately");
      if (r.max_torque && *r.max_torque > kMaxTorqueNm)
        Error(k + ".motor.max_torque", "'max_torque' = " + Fmt(*r.max_torque) + " N*m is above " + Fmt(kMaxTorqueNm) + " N*m");
      Time(k + ".motor.lag", r.motor_lag);
    }
  }

  void Times() {
    if (sc_.controller.enabled) Time("controller.period", sc_.controller.period);
    Rate("output.trace_rate", sc_.output.trace_rate);
    Rate("sensors.odometry_rate", sc_.sensors.odometry_rate);
    Rate("sensors.fix.rate", sc_.sensors.fix_rate);
    Time("sensors.fix.latency", sc_.sensors.fix_latency);
    for (std::size_t k = 0; k < sc_.sensors.fix_outages.size(); ++k)
      for (int e = 0; e < 2; ++e) Time("sensors.fix.outages[" + std::to_string(k) + "]", std::abs(sc_.sensors.fix_outages[k][e]));
    if (sc_.comms.enabled) {
      Time("comms.latency", sc_.comms.latency);
      Time("comms.command_deadline", sc_.comms.command_deadline);
    }
    if (sc_.safety.enabled) {
      if (sc_.safety.beacon_period) Time("safety.beacon_period", *sc_.safety.beacon_period);
      if (sc_.safety.max_age) Time("safety.max_age", *sc_.safety.max_age);
    }
  }

  const YAML::Node& root_;
  const Scenario& sc_;
  Diagnostics& diags_;
};

}  // namespace

void CheckRanges(const YAML::Node& root, const Scenario& sc, Diagnostics& diags) { RangeChecker(root, sc, diags).Run(); }

}  // namespace formsim::scenario
