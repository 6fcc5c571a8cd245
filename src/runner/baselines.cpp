// Building the non-MPC baselines from a world (baselines.hpp): parameter tables and the factory.
#include "formsim/runner/baselines.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace formsim::runner {
namespace {

// What a parameter may be.
enum class Kind { kPositive, kNonNegative, kBelowOne, kFlag, kRobotIndex };

struct ParamSpec {
  const char* name;
  Kind kind;
  double* value;
};

std::string Expected(Kind k, int team_size) {
  switch (k) {
    case Kind::kPositive: return "a number > 0";
    case Kind::kNonNegative: return "a number >= 0";
    case Kind::kBelowOne: return "a number in [0, 1)";
    case Kind::kFlag: return "0 or 1";
    case Kind::kRobotIndex: return "a robot index, an integer in [0, " + std::to_string(team_size - 1) + "]";
  }
  return "";
}

bool Valid(Kind k, double v, int team_size) {
  if (!std::isfinite(v)) return false;
  switch (k) {
    case Kind::kPositive: return v > 0.0;
    case Kind::kNonNegative: return v >= 0.0;
    case Kind::kBelowOne: return v >= 0.0 && v < 1.0;
    case Kind::kFlag: return v == 0.0 || v == 1.0;
    case Kind::kRobotIndex: return v == std::floor(v) && v >= 0.0 && v < team_size;
  }
  return false;
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

SourceLocation Where(const scenario::ControllerSpec& c, const std::string& key) {
  const auto it = c.params_locations.find(key);
  return it != c.params_locations.end() ? it->second : c.params_location;
}

// Reads sc.controller.params into the specs' targets (which hold the defaults); every unknown key and bad
// value is reported at once.
void ReadParams(const scenario::Scenario& sc, const std::vector<ParamSpec>& specs) {
  const scenario::ControllerSpec& c = sc.controller;
  const int n = static_cast<int>(sc.robots.size());
  Diagnostics d;
  std::string known;
  for (const ParamSpec& s : specs) known += (known.empty() ? "" : ", ") + std::string(s.name);
  for (const auto& [key, v] : c.params) {
    const ParamSpec* spec = nullptr;
    for (const ParamSpec& s : specs)
      if (key == s.name) spec = &s;
    if (!spec) {
      d.Error(Where(c, key), "unknown parameter '" + key + "' of controller type '" + c.type + "' (known: " + known + ")");
    } else if (!Valid(spec->kind, v, n)) {
      d.Error(Where(c, key), "parameter '" + key + "' of controller type '" + c.type + "' must be " +
                                 Expected(spec->kind, n) + ", not " + Number(v));
    } else {
      *spec->value = v;
    }
  }
  d.ThrowIfErrors();
}

// The baselines follow paths: each robot's virtual vehicle is its own projection.
void RequirePathFollowing(const scenario::Scenario& sc) {
  if (sc.formation.virtual_vehicle != scenario::VirtualVehicle::kPathFollowing)
    throw InputError(sc.controller.type_location, "controller type '" + sc.controller.type +
                                                      "' follows paths: it needs formation.virtual_vehicle: path_following");
}

}  // namespace

control::ConsensusParams ReadConsensusParams(const scenario::Scenario& sc) {
  control::ConsensusParams p;
  double extrapolate = p.extrapolate ? 1.0 : 0.0;
  ReadParams(sc, {{"k_c", Kind::kNonNegative, &p.k_c},
                  {"max_correction", Kind::kBelowOne, &p.max_correction},
                  {"bandwidth", Kind::kPositive, &p.bandwidth},
                  {"damping", Kind::kPositive, &p.damping},
                  {"extrapolate", Kind::kFlag, &extrapolate}});
  p.extrapolate = extrapolate == 1.0;
  return p;
}

control::LeaderFollowerParams ReadLeaderFollowerParams(const scenario::Scenario& sc) {
  control::LeaderFollowerParams p;
  double leader = p.leader, extrapolate = p.extrapolate ? 1.0 : 0.0;
  ReadParams(sc, {{"leader", Kind::kRobotIndex, &leader},
                  {"k_f", Kind::kNonNegative, &p.k_f},
                  {"max_correction", Kind::kBelowOne, &p.max_correction},
                  {"bandwidth", Kind::kPositive, &p.bandwidth},
                  {"damping", Kind::kPositive, &p.damping},
                  {"extrapolate", Kind::kFlag, &extrapolate}});
  p.leader = static_cast<RobotId>(leader);
  p.extrapolate = extrapolate == 1.0;
  return p;
}

namespace {
// The leader-follower star graph from the world's formation graph, or an InputError.
std::vector<control::RobotTask> StarTasks(const scenario::Scenario& sc, const std::vector<control::RobotTask>& formation,
                                          RobotId leader) {
  std::vector<control::RobotTask> star;
  std::vector<std::string> names;
  for (const auto& r : sc.robots) names.push_back(r.name);
  if (const std::string err = control::LeaderStarTasks(formation, leader, star, names); !err.empty()) {
    const auto it = sc.controller.params_locations.find("leader");
    throw InputError(it != sc.controller.params_locations.end() ? it->second : sc.controller.type_location,
                     "controller type 'leader_follower' (leader " + sc.robots[static_cast<std::size_t>(leader)].name +
                         "): " + err);
  }
  return star;
}
}  // namespace

void CheckBaselineController(const scenario::Scenario& sc, Diagnostics& diags) {
  const std::string& type = sc.controller.type;
  if (!sc.controller.enabled || (type != "consensus" && type != "leader_follower")) return;
  try {
    RequirePathFollowing(sc);
    if (type == "consensus") {
      ReadConsensusParams(sc);
    } else {
      const control::LeaderFollowerParams p = ReadLeaderFollowerParams(sc);
      std::vector<control::RobotTask> formation(sc.robots.size());  // only the graph matters here
      for (std::size_t i = 0; i < formation.size(); ++i) formation[i].id = static_cast<RobotId>(i);
      AddFormationEdges(sc, formation);
      StarTasks(sc, formation, p.leader);
    }
  } catch (const InputError& e) {
    for (const auto& d : e.diagnostics()) diags.Error(d.where, d.message);
  }
}

void MakeBaselineControllers(const scenario::Scenario& sc, ControllerSet& set) {
  RequirePathFollowing(sc);
  if (sc.controller.type == "consensus") {
    const control::ConsensusParams p = ReadConsensusParams(sc);
    for (const control::RobotTask& t : set.tasks) set.team.push_back(std::make_unique<control::ConsensusRobotController>(p, t));
    return;
  }
  FORMSIM_ASSERT(sc.controller.type == "leader_follower", "MakeBaselineControllers: not a baseline type");
  const control::LeaderFollowerParams p = ReadLeaderFollowerParams(sc);
  set.tasks = StarTasks(sc, set.tasks, p.leader);
  for (const control::RobotTask& t : set.tasks)
    set.team.push_back(std::make_unique<control::LeaderFollowerRobotController>(p, t));
  // After a formation change: the star of the new graph (robots that left follow alone; the world's checks
  // made sure every other robot stays connected to the leader).
  const RobotId leader = p.leader;
  set.retask = [leader](const std::vector<control::RobotTask>& formation) {
    std::vector<control::RobotTask> star;
    const std::string err = control::LeaderStarTasks(formation, leader, star, {}, true);
    FORMSIM_ASSERT(err.empty(), "leader_follower after a formation change: " + err);
    return star;
  };
}

}  // namespace formsim::runner
