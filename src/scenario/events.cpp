// The `events:` list of a world file (events.hpp, events_reader.hpp).
#include "events_reader.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <numeric>
#include <set>

#include "formsim/scenario/ranges.hpp"

namespace formsim::scenario {

const char* ActionKey(const EventAction& action) {
  struct Key {
    const char* operator()(const MotorOff&) const { return "motor_off"; }
    const char* operator()(const WheelStuck&) const { return "wheel_stuck"; }
    const char* operator()(const WheelLimit&) const { return "wheel_limit"; }
    const char* operator()(const SensorSwitch& s) const { return s.on ? "sensor_on" : "sensor_off"; }
    const char* operator()(const RobotStop&) const { return "robot_stop"; }
    const char* operator()(const LinkSwitch& l) const { return l.up ? "link_up" : "link_down"; }
    const char* operator()(const CommsChange&) const { return "comms"; }
    const char* operator()(const FormationChange&) const { return "formation"; }
  };
  return std::visit(Key{}, action);
}

int ActionRobot(const EventAction& action) {
  struct Robot {
    int operator()(const MotorOff& a) const { return a.robot; }
    int operator()(const WheelStuck& a) const { return a.robot; }
    int operator()(const WheelLimit& a) const { return a.robot; }
    int operator()(const SensorSwitch& a) const { return a.robot; }
    int operator()(const RobotStop& a) const { return a.robot; }
    int operator()(const LinkSwitch& a) const { return a.i; }
    int operator()(const CommsChange&) const { return -1; }
    int operator()(const FormationChange&) const { return -1; }
  };
  return std::visit(Robot{}, action);
}

bool IsFault(const EventAction& action) { return !std::holds_alternative<FormationChange>(action); }

const char* ToString(WheelSide side) { return NameOf(side, kWheelSideNames); }
const char* ToString(SensorKind sensor) { return NameOf(sensor, kSensorKindNames); }

std::string EventLabel(const Scenario& sc, std::size_t k) {
  const Event& e = sc.events[k];
  if (!e.name.empty()) return e.name;
  std::string label = ActionKey(e.action);
  const auto name = [&](int r) { return sc.robots[static_cast<std::size_t>(r)].name; };
  if (const auto* l = std::get_if<LinkSwitch>(&e.action)) {
    label += " " + name(l->i) + (l->j >= 0 ? "-" + name(l->j) : "");
  } else if (const int r = ActionRobot(e.action); r >= 0) {
    label += " " + name(r);
  }
  return label;
}

namespace detail {
namespace {

std::string Fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

constexpr const char* kActions[] = {"motor_off", "wheel_stuck", "wheel_limit", "sensor_off", "sensor_on", "robot_stop",
                                    "link_down", "link_up", "comms", "formation"};

std::string ActionList() {
  std::string s;
  for (const char* a : kActions) s += (s.empty() ? "" : ", ") + std::string(a);
  return s;
}

// What one event's reading needs from the world.
struct Context {
  Scenario& sc;
  Diagnostics& diags;
  const std::string& file;
};

int RobotNamed(YamlMap& m, const std::string& key, const Context& c) {
  const auto name = m.RequiredString(key);
  if (!name) return -1;
  for (std::size_t r = 0; r < c.sc.robots.size(); ++r)
    if (c.sc.robots[r].name == *name) return static_cast<int>(r);
  m.Error(key, "no robot named '" + *name + "'");
  return -1;
}

WheelSide ReadSide(YamlMap& a) { return a.Enum("side", WheelSide::kBoth, kWheelSideNames); }

// A list of {i, j, ...} entries under `key` of a formation change.
template <class F>
void ReadEdgeList(YamlMap& f, const std::string& key, const Context& c, F read) {
  if (!f.Has(key)) return;
  const YAML::Node list = f.Child(key);
  if (!list.IsSequence()) {
    f.Error(key, "expected '" + key + "': a list of {i, j, ...} entries");
    return;
  }
  for (std::size_t k = 0; k < list.size(); ++k) {
    YamlMap e(list[k], f.Path(key) + "[" + std::to_string(k) + "]", c.file, c.diags);
    const int i = RobotNamed(e, "i", c), j = RobotNamed(e, "j", c);
    if (i >= 0 && i == j) e.Error("j", "an edge needs two different robots");
    read(e, i, j);
    e.Finish();
  }
}

std::optional<FormationChange> ReadFormationChange(YamlMap& f, const Context& c) {
  FormationChange fc;
  bool ok = true;
  ReadEdgeList(f, "separations", c, [&](YamlMap& e, int i, int j) {
    const double s = e.RequiredNumber("separation", {}, "m");
    if (i < 0 || j < 0 || i == j || !e.Has("separation")) ok = false;
    else fc.separations.push_back({i, j, s, e.MapLocation()});
  });
  ReadEdgeList(f, "add_edges", c, [&](YamlMap& e, int i, int j) {
    const double s = e.RequiredNumber("separation", {}, "m");
    const double w = e.Number("weight", 1.0, Range::NonNegative(), "1/m^2");
    if (i < 0 || j < 0 || i == j || !e.Has("separation")) ok = false;
    else fc.add.push_back({i, j, s, w, e.MapLocation()});
  });
  ReadEdgeList(f, "remove_edges", c, [&](YamlMap& e, int i, int j) {
    if (i < 0 || j < 0 || i == j) ok = false;
    else fc.remove.push_back({i, j, 0.0, 0.0, e.MapLocation()});
  });
  if (f.Has("leave")) {
    for (const std::string& name : f.StringList("leave")) {
      int id = -1;
      for (std::size_t r = 0; r < c.sc.robots.size(); ++r)
        if (c.sc.robots[r].name == name) id = static_cast<int>(r);
      if (id < 0) {
        f.Error("leave", "no robot named '" + name + "'");
        ok = false;
      } else {
        fc.leave.push_back(id);
      }
    }
  }
  if (ok && fc.separations.empty() && fc.add.empty() && fc.remove.empty() && fc.leave.empty()) {
    c.diags.Error(f.MapLocation(), "a formation change needs at least one of 'separations', 'add_edges', 'remove_edges', 'leave'");
    ok = false;
  }
  if (!ok) return std::nullopt;
  return fc;
}

// The action under `key` of one event entry; nullopt after recording its problems.
std::optional<EventAction> ReadAction(YamlMap& m, const std::string& key, const Context& c) {
  YamlMap a(m.Child(key), m.Path(key), c.file, c.diags);
  std::optional<EventAction> out;
  if (key == "motor_off" || key == "wheel_stuck") {
    const int r = RobotNamed(a, "robot", c);
    const WheelSide side = ReadSide(a);
    if (r >= 0) out = key == "motor_off" ? EventAction(MotorOff{r, side}) : EventAction(WheelStuck{r, side});
  } else if (key == "wheel_limit") {
    const int r = RobotNamed(a, "robot", c);
    const double v = a.RequiredNumber("max_speed", Range::Positive(), "rad/s");
    if (r >= 0 && a.Has("max_speed") && v > 0) out = WheelLimit{r, v};
  } else if (key == "sensor_off" || key == "sensor_on") {
    const int r = RobotNamed(a, "robot", c);
    if (!a.Has("sensor")) {
      a.Error("sensor", "missing required key 'sensor' (encoders, gyro or fixes)");
    } else {
      std::vector<std::string> names;
      for (const auto& choice : kSensorKindNames) names.emplace_back(choice.name);
      const std::string given = a.String("sensor", "", names);  // an error listing the names if it is none of them
      for (const auto& choice : kSensorKindNames)
        if (r >= 0 && given == choice.name) out = SensorSwitch{r, choice.value, key == "sensor_on"};
    }
  } else if (key == "robot_stop") {
    const int r = RobotNamed(a, "robot", c);
    if (r >= 0) out = RobotStop{r};
  } else if (key == "link_down" || key == "link_up") {
    const bool robot = a.Has("robot"), i = a.Has("i"), j = a.Has("j");
    const bool up = key == "link_up";
    if (robot && (i || j)) {
      a.Error("robot", "give either 'robot' (its whole radio) or 'i' and 'j' (the link between two robots), not both");
    } else if (robot) {
      const int r = RobotNamed(a, "robot", c);
      if (r >= 0) out = LinkSwitch{r, -1, up};
    } else if (i && j) {
      const int ri = RobotNamed(a, "i", c), rj = RobotNamed(a, "j", c);
      if (ri >= 0 && ri == rj) a.Error("j", "a link needs two different robots");
      else if (ri >= 0 && rj >= 0) out = LinkSwitch{ri, rj, up};
    } else {
      c.diags.Error(a.MapLocation(), "'" + key + "' needs 'robot' (its whole radio) or 'i' and 'j' (the link between two robots)");
    }
  } else if (key == "comms") {
    CommsChange cc;
    cc.loss = a.OptionalNumber("loss", Range::Closed(0, 1), "");
    cc.latency = a.OptionalNumber("latency", Range::Closed(0, kMaxTimeS), "s");
    if (!a.Has("loss") && !a.Has("latency")) c.diags.Error(a.MapLocation(), "a 'comms' change needs 'loss' or 'latency' (or both)");
    else if ((!a.Has("loss") || cc.loss) && (!a.Has("latency") || cc.latency)) out = cc;
  } else if (key == "formation") {
    if (auto fc = ReadFormationChange(a, c)) out = std::move(*fc);
  }
  a.Finish();
  return out;
}

// Whether the world has what the action of event `e` acts on; an error at the action's key if not.
void CheckContext(const Event& e, const Context& c) {
  const Scenario& sc = c.sc;
  const std::string key = ActionKey(e.action);
  auto error = [&](const std::string& msg) { c.diags.Error(e.action_location, "event '" + key + "': " + msg); };
  if (std::holds_alternative<MotorOff>(e.action) || std::holds_alternative<WheelStuck>(e.action) ||
      std::holds_alternative<WheelLimit>(e.action)) {
    if (sc.plant != Plant::kBullet) error("it acts on the robot's wheel motors, which the unicycle plant does not have (plant: bullet)");
  } else if (const auto* s = std::get_if<SensorSwitch>(&e.action)) {
    if (!sc.formation.enabled || sc.estimator != EstimatorKind::kEkf)
      error("it acts on a robot's sensors, which only formation worlds with estimator: ekf simulate");
    else if (s->sensor == SensorKind::kGyro && !sc.sensors.gyro)
      error("the world's robots have no gyro (sensors.gyro.enabled: false)");
    else if (s->sensor == SensorKind::kFixes && !sc.sensors.fixes)
      error("the world's robots get no pose fixes (sensors.fix.enabled: false)");
  } else if (std::holds_alternative<LinkSwitch>(e.action) || std::holds_alternative<CommsChange>(e.action)) {
    if (!sc.comms.enabled)
      error("it acts on the simulated radio: the world needs a 'comms' section (comms: {} is the ideal radio, the same "
            "bytes as the in-process exchange)");
    else if (sc.controller.type == "centralized_mpc")
      c.diags.Warning(e.action_location, "event '" + key + "': centralized_mpc exchanges no messages: the radio change has no effect");
  } else if (std::holds_alternative<FormationChange>(e.action)) {
    if (!sc.formation.enabled || !sc.controller.enabled) error("it changes the formation: the world needs a 'formation' and a 'controller'");
  } else if (std::holds_alternative<RobotStop>(e.action)) {
    // any robot: a scripted one stops following its script too
  }
}

std::string EdgeName(const Scenario& sc, int i, int j) {
  return sc.robots[static_cast<std::size_t>(i)].name + "-" + sc.robots[static_cast<std::size_t>(j)].name;
}

// The formation graph through the formation changes in time order: every change's edges must exist (or
// not, for added ones); fills each change's `after` and `left_after`, and sc.formation_edges.
void ApplyFormationChanges(Scenario& sc, const std::vector<std::size_t>& order, Diagnostics& diags) {
  struct State {
    bool active = false;
    double separation = 0.0;  // oriented as the id's (i, j)
    double weight = 1.0;
  };
  std::vector<ActiveEdge>& ids = sc.formation_edges;
  std::vector<State> state;
  std::map<std::pair<int, int>, int> by_pair;  // (min, max) robot ids -> edge id
  for (const FormationEdge& e : sc.formation.edges) {
    const int id = static_cast<int>(ids.size());
    ids.push_back({id, e.i, e.j, e.separation, e.weight});
    state.push_back({true, e.separation, e.weight});
    by_pair[{std::min(e.i, e.j), std::max(e.i, e.j)}] = id;
  }
  std::set<int> left;
  auto find = [&](int i, int j) -> int {
    const auto it = by_pair.find({std::min(i, j), std::max(i, j)});
    return it == by_pair.end() ? -1 : it->second;
  };
  auto oriented = [&](int id, int i, double s) { return ids[static_cast<std::size_t>(id)].i == i ? s : -s; };
  auto degree = [&](int r) {
    int n = 0;
    for (std::size_t id = 0; id < ids.size(); ++id)
      if (state[id].active && (ids[id].i == r || ids[id].j == r)) ++n;
    return n;
  };
  for (std::size_t k : order) {
    Event& ev = sc.events[k];
    auto* fc = std::get_if<FormationChange>(&ev.action);
    if (!fc) continue;
    const std::string when = " at t = " + Fmt(ev.at) + " s";
    for (int r : fc->leave) {
      if (degree(r) == 0) {
        diags.Error(ev.action_location, "robot '" + sc.robots[static_cast<std::size_t>(r)].name +
                                            "' has no formation edges" + when + ": it cannot leave");
        continue;
      }
      for (std::size_t id = 0; id < ids.size(); ++id)
        if (ids[id].i == r || ids[id].j == r) state[id].active = false;
      left.insert(r);
    }
    std::set<int> touched;  // edges named by this change (each at most once)
    auto once = [&](int id, const SourceLocation& at, int i, int j) {
      if (touched.insert(id).second) return true;
      diags.Error(at, "edge " + EdgeName(sc, i, j) + " is named twice in this formation change");
      return false;
    };
    for (const auto& e : fc->remove) {
      const int id = find(e.i, e.j);
      if (id < 0 || !state[static_cast<std::size_t>(id)].active) {
        diags.Error(e.location, "no edge " + EdgeName(sc, e.i, e.j) + " in the formation" + when + " to remove");
        continue;
      }
      if (once(id, e.location, e.i, e.j)) state[static_cast<std::size_t>(id)].active = false;
    }
    for (const auto& e : fc->add) {
      int id = find(e.i, e.j);
      if (id >= 0 && state[static_cast<std::size_t>(id)].active) {
        diags.Error(e.location, "edge " + EdgeName(sc, e.i, e.j) + " is already in the formation" + when +
                                    " (change its separation under 'separations')");
        continue;
      }
      if (id < 0) {
        id = static_cast<int>(ids.size());
        ids.push_back({id, e.i, e.j, e.separation, e.weight});
        state.push_back({});
        by_pair[{std::min(e.i, e.j), std::max(e.i, e.j)}] = id;
      }
      if (!once(id, e.location, e.i, e.j)) continue;
      state[static_cast<std::size_t>(id)] = {true, oriented(id, e.i, e.separation), e.weight};
      left.erase(e.i);
      left.erase(e.j);
    }
    for (const auto& s : fc->separations) {
      const int id = find(s.i, s.j);
      if (id < 0 || !state[static_cast<std::size_t>(id)].active) {
        diags.Error(s.location, "no edge " + EdgeName(sc, s.i, s.j) + " in the formation" + when +
                                    " (add it under 'add_edges')");
        continue;
      }
      if (once(id, s.location, s.i, s.j)) state[static_cast<std::size_t>(id)].separation = oriented(id, s.i, s.separation);
    }
    fc->after.clear();
    for (std::size_t id = 0; id < ids.size(); ++id)
      if (state[id].active) fc->after.push_back({static_cast<int>(id), ids[id].i, ids[id].j, state[id].separation, state[id].weight});
    fc->left_after.assign(left.begin(), left.end());
  }
}

}  // namespace

void ReadEvents(YamlMap& top, Scenario& sc, Diagnostics& diags) {
  const std::string& file = top.file();
  if (!top.Has("events")) {
    sc.formation_edges.clear();
    ApplyFormationChanges(sc, {}, diags);  // the world's edges as ids 0 .. E-1
    return;
  }
  const YAML::Node list = top.Child("events");
  if (!list.IsSequence()) {
    diags.Error(top.Location("events"), "expected 'events': a list of {at, name, and one action: " + ActionList() + "}");
    return;
  }
  Context c{sc, diags, file};
  std::set<std::string> names;
  for (std::size_t k = 0; k < list.size(); ++k) {
    YamlMap m(list[k], "events[" + std::to_string(k) + "]", file, diags);
    Event e;
    e.location = m.MapLocation();
    const bool has_at = m.Has("at");
    e.at = m.RequiredNumber("at", Range::Closed(0.0, kMaxTimeS), "s");
    if (m.Has("name")) {
      e.name = m.String("name", "");
      if (e.name.empty() || e.name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-") !=
                                std::string::npos)
        m.Error("name", "an event's 'name' = '" + e.name + "' must be letters, digits, '_' and '-'");
      else if (!names.insert(e.name).second)
        m.Error("name", "duplicate event name '" + e.name + "'");
    }
    std::vector<std::string> present;
    for (const char* key : kActions)
      if (m.Has(key)) present.push_back(key);
    std::optional<EventAction> action;
    if (present.empty()) {
      diags.Error(e.location, "an event needs one action: " + ActionList());
    } else if (present.size() > 1) {
      m.Error(present[1], "an event holds one action; this one has '" + present[0] + "' and '" + present[1] +
                              "' (give each its own entry, with the same 'at')");
    } else {
      e.action_location = m.Location(present[0]);
      action = ReadAction(m, present[0], c);
    }
    m.Finish();
    if (!action || !has_at) continue;
    e.action = std::move(*action);
    CheckContext(e, c);
    if (e.at > sc.duration && sc.duration > 0)
      diags.Warning(m.Location("at"), "event '" + std::string(ActionKey(e.action)) + "' at " + Fmt(e.at) +
                                          " s is after the end of the run (duration " + Fmt(sc.duration) + " s): it never happens");
    sc.events.push_back(std::move(e));
  }
  // Time order, file order for equal times: the order the runner applies them in.
  std::vector<std::size_t> order(sc.events.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return sc.events[a].at < sc.events[b].at; });
  sc.formation_edges.clear();
  ApplyFormationChanges(sc, order, diags);
}

}  // namespace detail
}  // namespace formsim::scenario
