#include "formsim/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <set>

#include <yaml-cpp/depthguard.h>

#include "formsim/core/atomic_file.hpp"
#include "formsim/scenario/ranges.hpp"
#include "formsim/scenario/yaml_reader.hpp"
#include "events_reader.hpp"
#include "formation.hpp"
#include "obstacles.hpp"
#include "overrides.hpp"
#include "team.hpp"

namespace formsim::scenario {
namespace {

namespace fs = std::filesystem;

// Longest run a world may ask for [s] (a day): a guard against typos such as 45000 for 45.
constexpr double kMaxDurationS = 86400.0;
// Physics steps outside this range are almost certainly unit mistakes [s].
constexpr double kMinDtS = 1e-5, kMaxDtS = 0.05;

SurfaceSpec ReadSurface(YamlMap& parent, const std::string& key, SurfaceSpec def) {
  if (!parent.Has(key)) return def;
  YamlMap m(parent.Child(key), parent.Path(key), parent.file(), parent.diags());
  SurfaceSpec s;
  s.lateral = m.Number("lateral", def.lateral, Range::NonNegative(), "");
  s.rolling = m.Number("rolling", def.rolling, Range::NonNegative(), "m");
  s.spinning = m.Number("spinning", def.spinning, Range::NonNegative(), "m");
  s.restitution = m.Number("restitution", def.restitution, Range::Closed(0, 1), "");
  m.Finish();
  return s;
}

// controller.constraints (issue 11): the input limits of every robot's local problem.
ConstraintsSpec ReadConstraints(const YAML::Node& node, const std::string& path, Diagnostics& diags) {
  YamlMap m(node, "controller.constraints", path, diags);
  ConstraintsSpec cs;
  cs.enabled = true;
  cs.location = m.MapLocation();
  auto pair = [&](const char* key, const char* unit) -> std::optional<std::array<double, 2>> {
    const auto l = m.NumberList(key, 2, Range{}, unit);
    if (!l) return std::nullopt;
    if (!((*l)[0] <= (*l)[1])) m.Error(key, std::string("'") + key + "' must be [min, max] with min <= max");
    return std::array<double, 2>{(*l)[0], (*l)[1]};
  };
  cs.v = pair("v", "m/s");
  cs.omega = pair("omega", "rad/s");
  cs.min_forward_speed = m.OptionalNumber("min_forward_speed", Range::NonNegative(), "m/s");
  cs.wheels = m.Bool("wheels", false);
  cs.wheel_speed_max = m.OptionalNumber("wheel_speed_max", Range::Positive(), "rad/s");
  if (cs.wheel_speed_max && !cs.wheels) m.Error("wheel_speed_max", "'wheel_speed_max' needs 'wheels: true'");
  if (m.Has("acceleration")) {
    YamlMap a(m.Child("acceleration"), "controller.constraints.acceleration", path, diags);
    cs.accel_v = a.OptionalNumber("v", Range::Positive(), "m/s^2");
    cs.accel_omega = a.OptionalNumber("omega", Range::Positive(), "rad/s^2");
    a.Finish();
  }
  m.Finish();
  return cs;
}

// controller.keep_out: a bool (every default) or a map.
KeepOutSpec ReadKeepOut(YamlMap& c, Diagnostics& diags) {
  KeepOutSpec k;
  const YAML::Node node = c.Child("keep_out");
  k.present = true;
  k.location = c.Location("keep_out");
  if (node.IsScalar()) {
    k.enabled = c.Bool("keep_out", false);
    return k;
  }
  YamlMap m(node, "controller.keep_out", c.file(), diags);
  k.enabled = m.Bool("enabled", true);
  k.margin = m.Number("margin", k.margin, Range::NonNegative(), "m");
  k.range = m.Number("range", k.range, Range::Positive(), "m");
  k.max_per_step = static_cast<int>(m.Integer("max_per_step", k.max_per_step, 1, kKeepOutMaxPerStep));
  k.slack_weight = m.Number("slack_weight", k.slack_weight, Range::Positive(), "");
  m.Finish();
  return k;
}

// A weight matrix: a number (times identity), a list of n (diagonal) or n lists of n.
std::optional<MatrixSpec> ReadMatrix(YamlMap& m, const std::string& key, int n) {
  if (!m.Has(key)) return std::nullopt;
  const YAML::Node node = m.Child(key);
  MatrixSpec out{n, std::vector<double>(static_cast<std::size_t>(n * n), 0.0)};
  double v;
  const std::string expect = "expected a number, a list of " + std::to_string(n) + " numbers (the diagonal) or " +
                             std::to_string(n) + " lists of " + std::to_string(n) + " numbers for '" + key + "'";
  if (ParseNumber(node, v)) {
    for (int i = 0; i < n; ++i) out.values[static_cast<std::size_t>(i * n + i)] = v;
    return out;
  }
  if (!node.IsSequence() || static_cast<int>(node.size()) != n) {
    m.Error(key, expect);
    return std::nullopt;
  }
  for (int r = 0; r < n; ++r) {
    if (ParseNumber(node[r], v)) {
      out.values[static_cast<std::size_t>(r * n + r)] = v;
      continue;
    }
    if (!node[r].IsSequence() || static_cast<int>(node[r].size()) != n) {
      m.Error(key, expect);
      return std::nullopt;
    }
    for (int c = 0; c < n; ++c) {
      if (!ParseNumber(node[r][c], v)) {
        m.Error(key, expect);
        return std::nullopt;
      }
      out.values[static_cast<std::size_t>(r * n + c)] = v;
    }
  }
  return out;
}

std::string ResolvePath(const std::string& p, const fs::path& base) {
  fs::path path(p);
  if (path.is_relative()) path = base / path;
  return path.lexically_normal().string();
}

// One `expect:` entry (or --expect value): a known metric and a finite non-negative limit.
// The metrics bounded per event (a limit for every event, or one per named event).
bool IsEventMetric(const std::string& metric) { return metric == "recovery_time_max" || metric == "recovery_peak_max"; }

std::optional<Expectation> MakeExpectation(const std::string& metric_text, const std::string& value, const SourceLocation& where,
                                           Diagnostics& diags) {
  const auto& known = ExpectationMetrics();
  // METRIC.EVENT (the --expect form of a per-event limit)
  std::string metric = metric_text, event;
  if (const auto dot = metric_text.find('.'); dot != std::string::npos && IsEventMetric(metric_text.substr(0, dot))) {
    metric = metric_text.substr(0, dot);
    event = metric_text.substr(dot + 1);
  }
  const bool ok = std::any_of(known.begin(), known.end(), [&](const ExpectationMetric& m) { return metric == m.name; });
  if (!ok) {
    std::string names;
    for (const auto& m : known) names += std::string(names.empty() ? "" : ", ") + m.name;
    diags.Error(where, "unknown expectation '" + metric + "' (known: " + names + ")");
    return std::nullopt;
  }
  Expectation e;
  e.metric = metric;
  e.event = event;
  e.location = where;
  if (metric == "verdict") {
    if (value != "converged" && value != "not_converged") {
      diags.Error(where, "expectation 'verdict' must be 'converged' or 'not_converged', not '" + value + "'");
      return std::nullopt;
    }
    e.verdict = value;
    return e;
  }
  char* end = nullptr;
  e.limit = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(e.limit) || e.limit < 0) {
    diags.Error(where, "expectation '" + metric + "' needs a finite number >= 0, not '" + value + "'");
    return std::nullopt;
  }
  return e;
}

// `expect:` - a map of metric: limit (see ExpectationMetrics).
void ReadExpectations(YamlMap& top, Scenario& sc, const std::string& path, Diagnostics& diags) {
  const YAML::Node node = top.Child("expect");
  if (!node.IsMap()) {
    diags.Error(top.Location("expect"), "expected 'expect': a map of metric: limit");
    return;
  }
  for (const auto& kv : node) {
    const SourceLocation where = NodeLocation(kv.first, path, "expect." + (kv.first.IsScalar() ? kv.first.Scalar() : std::string("?")));
    if (kv.first.IsScalar() && IsEventMetric(kv.first.Scalar()) && kv.second.IsMap()) {  // {event name: limit, ...}
      for (const auto& ev : kv.second) {
        const std::string name = ev.first.IsScalar() ? ev.first.Scalar() : "?";
        const SourceLocation at = NodeLocation(ev.first, path, where.key + "." + name);
        if (!ev.second.IsScalar()) {
          diags.Error(at, "expected 'event name: limit' with a number");
          continue;
        }
        const bool named = std::any_of(sc.events.begin(), sc.events.end(), [&](const Event& x) { return x.name == name; });
        if (!named) {
          diags.Error(at, "expectation '" + kv.first.Scalar() + "': no event named '" + name + "' (give the event a 'name')");
          continue;
        }
        if (auto e = MakeExpectation(kv.first.Scalar() + "." + name, ev.second.Scalar(), at, diags)) sc.expect.push_back(*e);
      }
      continue;
    }
    if (!kv.first.IsScalar() || !kv.second.IsScalar()) {
      diags.Error(where, "expected 'metric: limit' with a name and a number");
      continue;
    }
    if (auto e = MakeExpectation(kv.first.Scalar(), kv.second.Scalar(), where, diags)) sc.expect.push_back(*e);
  }
}

// controller.class of `type: python`: "module:Class", imported by formsim's Python package (python/).
void ReadPythonClass(YamlMap& c, ControllerSpec& cs) {
  cs.class_location = c.Location("class");
  if (!c.Has("class")) return;  // whether the type needs or takes it: runner::CheckControllerSection
  const auto cls = c.RequiredString("class");
  if (!cls) return;
  cs.python_class = *cls;
  const auto colon = cls->find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == cls->size() || cls->find(':', colon + 1) != std::string::npos)
    c.Error("class", "expected 'module:Class' (e.g. mycontrollers:ArcFollower), got '" + *cls + "'");
}

// controller.type, and the keys of controller types other than the paper's: `library` (plugin), `class`
// (python) and `params` (a map of numbers, checked by the controller itself). The type is a name in the
// runner's table of controller types (runner/controller_registry.hpp), which checks it and which of
// these keys it takes when the world is prepared.
void ReadControllerType(YamlMap& c, ControllerSpec& cs, const fs::path& base) {
  cs.type_location = c.Location("type");
  cs.type = c.String("type", cs.type);
  cs.library_location = c.Location("library");
  if (c.Has("library"))
    if (auto lib = c.RequiredString("library")) cs.library = ResolvePath(*lib, base);
  ReadPythonClass(c, cs);
  cs.params_location = c.Location("params");
  if (c.Has("params")) {
    YamlMap p(c.Child("params"), c.Path("params"), c.file(), c.diags());
    const YAML::Node node = c.Child("params");
    if (node.IsMap())
      for (const auto& kv : node) {
        if (!kv.first.IsScalar()) continue;  // YamlMap::Finish reports it
        const std::string key = kv.first.Scalar();
        cs.params_locations[key] = p.Location(key);
        cs.params[key] = p.RequiredNumber(key, Range{}, "");
      }
    p.Finish();
  }
}

void ReadScript(YamlMap& robot, RobotSpec& spec) {
  if (!robot.Has("command")) return;
  YamlMap cmd(robot.Child("command"), robot.Path("command"), robot.file(), robot.diags());
  const std::string type = cmd.String("type", "twist", {"twist", "wheel_speeds"});
  spec.script.kind = type == "twist" ? Script::Kind::kTwist : Script::Kind::kWheelSpeeds;
  const YAML::Node segs = cmd.Child("segments");
  if (!segs.IsDefined() || !segs.IsSequence() || segs.size() == 0) {
    cmd.Error("segments", "expected 'segments': a non-empty list of {until, " +
                              std::string(type == "twist" ? "v, omega" : "left, right") + "}");
  } else {
    double last = 0.0;
    for (std::size_t i = 0; i < segs.size(); ++i) {
      YamlMap s(segs[i], cmd.Path("segments") + "[" + std::to_string(i) + "]", robot.file(), robot.diags());
      ScriptSegment seg;
      seg.until = s.RequiredNumber("until", Range::Positive(), "s");
      if (seg.until <= last && s.Has("until"))
        s.Error("until", "segment ends at " + std::to_string(seg.until) + " s, not after the previous one (" +
                             std::to_string(last) + " s)");
      last = std::max(last, seg.until);
      if (type == "twist") {
        seg.a = s.Number("v", 0.0, {}, "m/s");
        seg.b = s.Number("omega", 0.0, {}, "rad/s");
      } else {
        seg.a = s.Number("left", 0.0, {}, "rad/s");
        seg.b = s.Number("right", 0.0, {}, "rad/s");
      }
      s.Finish();
      spec.script.segments.push_back(seg);
    }
  }
  cmd.Finish();
}

RobotSpec ReadRobot(const YAML::Node& node, std::size_t index, const std::string& file, const fs::path& base,
                    const FormationSpec& formation, Diagnostics& diags) {
  YamlMap m(node, "robots[" + std::to_string(index) + "]", file, diags);
  RobotSpec r;
  r.location = m.MapLocation();
  r.name = m.String("name", "robot" + std::to_string(index + 1));
  r.urdf_location = m.Location("urdf");
  if (auto urdf = m.RequiredString("urdf")) {
    r.urdf = ResolvePath(*urdf, base);
    std::error_code ec;
    if (!fs::is_regular_file(r.urdf, ec)) m.Error("urdf", "URDF file '" + r.urdf + "' does not exist");
  }
  if (formation.enabled) detail::ReadRobotPlace(m, r, formation);
  detail::ReadStart(m, r, formation, diags);
  if (formation.enabled) {
    r.q = ReadMatrix(m, "Q", 3);
    r.s = ReadMatrix(m, "S", 2);
    if (m.Has("estimate_bias")) {
      YamlMap eb(m.Child("estimate_bias"), m.Path("estimate_bias"), file, diags);
      r.estimate_bias = {eb.Number("x", 0.0, {}, "m"), eb.Number("y", 0.0, {}, "m"), eb.Number("yaw", 0.0, {}, "rad")};
      eb.Finish();
    }
    if (m.Has("command")) m.Error("command", "robot '" + r.name + "' is under formation control: a scripted 'command' is not allowed");
  }
  if (auto c = m.NumberList("color", 3, Range::Closed(0, 1), "")) r.color = std::array<double, 3>{(*c)[0], (*c)[1], (*c)[2]};
  r.wheels_location = m.Has("wheels") ? m.Location("wheels") : r.location;
  if (m.Has("wheels")) {
    YamlMap w(m.Child("wheels"), m.Path("wheels"), file, diags);
    r.left_wheels = w.StringList("left");
    r.right_wheels = w.StringList("right");
    if (r.left_wheels.empty() || r.right_wheels.empty())
      diags.Error(r.wheels_location, "'wheels' needs both 'left' and 'right' joint names (or leave it out to detect them)");
    w.Finish();
  }
  r.wheel_radius = m.OptionalNumber("wheel_radius", Range::Positive(), "m");
  r.track = m.OptionalNumber("track", Range::Positive(), "m");
  if (m.Has("motor")) {
    YamlMap mo(m.Child("motor"), m.Path("motor"), file, diags);
    r.max_torque = mo.OptionalNumber("max_torque", Range::Positive(), "N*m");
    r.max_speed = mo.OptionalNumber("max_speed", Range::Positive(), "rad/s");
    r.motor_lag = mo.Number("lag", 0.0, Range::NonNegative(), "s");
    r.motor_max_acceleration = mo.Number("max_acceleration", 0.0, Range::NonNegative(), "rad/s^2");
    mo.Finish();
  }
  r.links_location = r.location;
  if (m.Has("friction")) {
    YamlMap f(m.Child("friction"), m.Path("friction"), file, diags);
    r.wheel_surface = ReadSurface(f, "wheel", r.wheel_surface);
    r.caster_surface = ReadSurface(f, "caster", r.caster_surface);
    r.body_surface = ReadSurface(f, "body", r.body_surface);
    if (f.Has("links")) {
      r.links_location = f.Location("links");
      const YAML::Node links = f.Child("links");
      YamlMap lm(links, f.Path("links"), file, diags);
      if (links.IsMap()) {
        for (auto it = links.begin(); it != links.end(); ++it) {
          // lm.Finish() reports a key that is not a name. Child() of its Scalar() (the empty string) would not
          // find it and insert a key into the map being iterated (found by fuzz_world: heap-buffer-overflow).
          if (!it->first.IsScalar()) continue;
          const std::string link = it->first.Scalar();
          YamlMap one(lm.Child(link), lm.Path(link), file, diags);
          SurfaceOverrideSpec& o = r.link_surfaces[link];
          o.lateral = one.OptionalNumber("lateral", Range::NonNegative(), "");
          o.rolling = one.OptionalNumber("rolling", Range::NonNegative(), "m");
          o.spinning = one.OptionalNumber("spinning", Range::NonNegative(), "m");
          o.restitution = one.OptionalNumber("restitution", Range::Closed(0, 1), "");
          one.Finish();
        }
      }
      lm.Finish();
    }
    f.Finish();
  }
  ReadScript(m, r);
  m.Finish();
  return r;
}

// The schema over one world's tree; `path` is the file its nodes came from (messages, relative paths).
Scenario ParseTree(const YAML::Node& root, const std::string& path, const std::string& default_name, Diagnostics& diags) {
  Scenario sc;
  sc.file = path;
  const fs::path base = fs::path(path).parent_path();
  YamlMap top(root, "", path, diags);
  sc.name = top.String("name", default_name);
  // The name becomes the default output folder runs/<name>: a plain file name only.
  if (sc.name.empty() || sc.name[0] == '.' ||
      sc.name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") != std::string::npos)
    top.Error("name", "'name' = '" + sc.name + "' must be a plain file name (letters, digits, '_', '-', '.'; not starting with '.')");
  sc.seed = static_cast<std::uint64_t>(top.Integer("seed", 0, 0, std::numeric_limits<long long>::max()));
  sc.duration = top.RequiredNumber("duration", Range{0.0, kMaxDurationS, true}, "s");
  for (const auto& p : top.StringList("model_paths")) sc.model_paths.push_back(ResolvePath(p, base));

  {
    YamlMap ph(top.Child("physics"), "physics", path, diags);
    PhysicsSpec& p = sc.physics;
    p.dt = ph.Number("dt", p.dt, Range::Closed(kMinDtS, kMaxDtS), "s");
    if (auto g = ph.NumberList("gravity", 3, {}, "m/s^2")) p.gravity = {(*g)[0], (*g)[1], (*g)[2]};
    p.solver = ph.Enum("solver", p.solver, kSolverNames);
    p.solver_iterations = static_cast<int>(ph.Integer("solver_iterations", p.solver_iterations, 1, 10000));
    p.global_cfm = ph.Number("global_cfm", p.global_cfm, Range::Closed(0, 1), "");
    p.erp = ph.Number("erp", p.erp, Range::Closed(0, 1), "");
    p.contact_breaking_threshold = ph.Number("contact_breaking_threshold", p.contact_breaking_threshold, Range::Positive(), "m");
    p.warm_starting = ph.Bool("warm_starting", p.warm_starting);
    p.max_joint_speed = ph.Number("max_joint_speed", p.max_joint_speed, Range::Positive(), "rad/s");
    p.sphere_wheels = ph.Bool("sphere_wheels", p.sphere_wheels);
    p.tip_angle = ph.Number("tip_angle", p.tip_angle, Range{0.0, 3.14159265358979, true}, "rad");
    ph.Finish();
  }
  if (sc.duration > 0 && sc.duration < sc.physics.dt)
    top.Error("duration", "'duration' = " + std::to_string(sc.duration) + " s is shorter than one physics step (dt = " +
                              std::to_string(sc.physics.dt) + " s)");
  {
    YamlMap gr(top.Child("ground"), "ground", path, diags);
    GroundSpec& g = sc.ground;
    g.surface.lateral = gr.Number("friction", g.surface.lateral, Range::NonNegative(), "");
    g.surface.rolling = gr.Number("rolling_friction", g.surface.rolling, Range::NonNegative(), "m");
    g.surface.spinning = gr.Number("spinning_friction", g.surface.spinning, Range::NonNegative(), "m");
    g.surface.restitution = gr.Number("restitution", g.surface.restitution, Range::Closed(0, 1), "");
    g.contact_stiffness = gr.Number("contact_stiffness", g.contact_stiffness, Range::NonNegative(), "N/m");
    g.contact_damping = gr.Number("contact_damping", g.contact_damping, Range::NonNegative(), "N*s/m");
    if (g.contact_damping > 0 && g.contact_stiffness == 0)
      gr.Error("contact_damping", "'contact_damping' needs 'contact_stiffness' (compliant contact)");
    gr.Finish();
  }
  sc.plant = top.Enum("plant", sc.plant, kPlantNames);
  YAML::Node edges_node;
  if (top.Has("formation")) {
    YamlMap f(top.Child("formation"), "formation", path, diags);
    FormationSpec& fs = sc.formation;
    fs.enabled = true;
    fs.location = f.MapLocation();
    detail::ReadFormationPath(f, fs);  // formation.cpp: the base path and the reference speed
    fs.virtual_vehicle = f.Enum("virtual_vehicle", fs.virtual_vehicle, kVirtualVehicleNames);
    edges_node = f.Child("edges");
    if (top.Has("team") && edges_node.IsDefined())  // team.cpp generates the edges
      f.Error("edges", "a generated 'team' makes its own edges ('team.graph'): leave out 'formation.edges'");
    else if (!top.Has("team") && (!edges_node.IsDefined() || !edges_node.IsSequence()))
      f.Error("edges", "expected 'edges': a list of {i, j, separation, weight}");
    f.Finish();
  }
  if (top.Has("controller")) {
    YamlMap c(top.Child("controller"), "controller", path, diags);
    ControllerSpec& cs = sc.controller;
    cs.enabled = true;
    sc.controller_location = c.MapLocation();
    sc.controller_q_location = c.Has("Q") ? c.Location("Q") : c.MapLocation();
    sc.controller_s_location = c.Has("S") ? c.Location("S") : c.MapLocation();
    if (!sc.formation.enabled) diags.Error(c.MapLocation(), "a 'controller' needs a 'formation' to control");
    ReadControllerType(c, cs, base);
    cs.period = c.Number("period", cs.period, Range::Positive(), "s");
    const double steps = cs.period / sc.physics.dt;
    if (std::abs(steps - std::round(steps)) > 1e-6 || steps < 1.0)
      c.Error("period", "'period' = " + std::to_string(cs.period) + " s must be a whole number of physics steps (dt = " +
                            std::to_string(sc.physics.dt) + " s)");
    cs.prediction_horizon = static_cast<int>(c.Integer("prediction_horizon", cs.prediction_horizon, 1, 1000));
    cs.control_horizon = static_cast<int>(c.Integer("control_horizon", cs.control_horizon, 1, 1000));
    if (cs.control_horizon > cs.prediction_horizon)
      c.Error("control_horizon", "'control_horizon' (M = " + std::to_string(cs.control_horizon) +
                                     ") must not exceed 'prediction_horizon' (P = " + std::to_string(cs.prediction_horizon) + ")");
    if (auto q = ReadMatrix(c, "Q", 3)) cs.q = *q;
    if (auto sm = ReadMatrix(c, "S", 2)) cs.s = *sm;
    cs.tail = c.Enum("tail", cs.tail, kTailNames);
    cs.arc_progress = c.Enum("arc_progress", cs.arc_progress, kArcProgressNames);
    cs.eps = c.Number("eps", cs.eps, Range::Positive(), "");
    cs.max_iter = static_cast<int>(c.Integer("max_iter", cs.max_iter, 1, 1000000));
    if (c.Has("constraints")) cs.constraints = ReadConstraints(c.Child("constraints"), path, diags);
    if (c.Has("keep_out")) {
      cs.keep_out = ReadKeepOut(c, diags);
      if (cs.keep_out.enabled && cs.type != "nash_dmpc")
        diags.Error(cs.keep_out.location, "'keep_out' is a key of the nash_dmpc controller (controller.type is '" + cs.type + "')");
    }
    c.Finish();
  }
  if (top.Has("sensors")) {
    YamlMap se(top.Child("sensors"), "sensors", path, diags);
    SensorSpec& ss = sc.sensors;
    sc.sensors_location = se.MapLocation();
    ss.odometry_rate = se.Number("odometry_rate", ss.odometry_rate, Range::NonNegative(), "Hz");
    if (se.Has("encoder")) {
      YamlMap e(se.Child("encoder"), "sensors.encoder", path, diags);
      ss.encoder_ticks_per_rev = static_cast<int>(e.Integer("ticks_per_rev", ss.encoder_ticks_per_rev, 1, 1 << 30));
      ss.encoder_noise_ticks = e.Number("noise", ss.encoder_noise_ticks, Range::NonNegative(), "counts");
      e.Finish();
    }
    if (se.Has("gyro")) {
      YamlMap g(se.Child("gyro"), "sensors.gyro", path, diags);
      ss.gyro = g.Bool("enabled", ss.gyro);
      ss.gyro_noise_density = g.Number("noise_density", ss.gyro_noise_density, Range::NonNegative(), "rad/s/sqrt(Hz)");
      ss.gyro_bias_walk = g.Number("bias_walk", ss.gyro_bias_walk, Range::NonNegative(), "rad/s/sqrt(s)");
      ss.gyro_initial_bias = g.Number("initial_bias", ss.gyro_initial_bias, {}, "rad/s");
      ss.gyro_initial_bias_std = g.Number("initial_bias_std", ss.gyro_initial_bias_std, Range::NonNegative(), "rad/s");
      g.Finish();
    }
    if (se.Has("fix")) {
      YamlMap f(se.Child("fix"), "sensors.fix", path, diags);
      ss.fixes = f.Bool("enabled", ss.fixes);
      ss.fix_rate = f.Number("rate", ss.fix_rate, Range::Positive(), "Hz");
      ss.fix_position_noise = f.Number("position_noise", ss.fix_position_noise, Range::Positive(), "m");
      ss.fix_heading = f.Bool("heading", ss.fix_heading);
      ss.fix_heading_noise = f.Number("heading_noise", ss.fix_heading_noise, Range::Positive(), "rad");
      ss.fix_latency = f.Number("latency", ss.fix_latency, Range::NonNegative(), "s");
      const YAML::Node outages = f.Child("outages");
      if (outages.IsDefined() && !outages.IsNull()) {
        bool ok = outages.IsSequence();
        for (std::size_t i = 0; ok && i < outages.size(); ++i) {
          double a, b;
          ok = outages[i].IsSequence() && outages[i].size() == 2 && ParseNumber(outages[i][0], a) && ParseNumber(outages[i][1], b) && a < b;
          if (ok) ss.fix_outages.push_back({a, b});
        }
        if (!ok) f.Error("outages", "expected 'outages': a list of [start, end] pairs with start < end [s]");
      }
      f.Finish();
    }
    ss.wheel_slip_var_per_m = se.Number("odometry_slip_variance", ss.wheel_slip_var_per_m, Range::NonNegative(), "m^2/m");
    se.Finish();
  }
  sc.estimator = top.Enum("estimator", sc.estimator, kEstimatorNames);
  if (top.Has("comms")) {
    YamlMap co(top.Child("comms"), "comms", path, diags);
    sc.comms.enabled = true;
    sc.comms_location = co.MapLocation();
    sc.comms.latency = co.Number("latency", sc.comms.latency, Range::NonNegative(), "s");
    sc.comms.command_deadline = co.Number("command_deadline", sc.comms.command_deadline, Range::NonNegative(), "s");
    if (sc.controller.enabled && sc.comms.command_deadline >= sc.controller.period)
      co.Error("command_deadline", "'command_deadline' must be shorter than the control period (" +
                                       std::to_string(sc.controller.period) + " s)");
    sc.comms.loss = co.Number("loss", sc.comms.loss, Range::Closed(0, 1), "");
    sc.comms.range = co.Number("range", sc.comms.range, Range::NonNegative(), "m");
    co.Finish();
  }
  if (top.Has("team")) {
    if (top.Has("robots")) top.Error("robots", "give the robots either as 'robots' or as a generated 'team', not both");
    ReadTeam(top, sc, base, diags);  // team.cpp: robots on rings, and the formation's edges
  } else {
    const YAML::Node robots = top.Child("robots");
    if (!robots.IsDefined() || robots.IsNull()) {
      diags.Error(top.Location("robots"), "missing required key 'robots' (a list of robots)");
    } else if (!robots.IsSequence() || robots.size() == 0) {
      diags.Error(top.Location("robots"), "'robots' must be a non-empty list");
    } else {
      std::set<std::string> names;
      for (std::size_t i = 0; i < robots.size(); ++i) {
        RobotSpec r = ReadRobot(robots[i], i, path, base, sc.formation, diags);
        if (!names.insert(r.name).second) diags.Error(r.location, "duplicate robot name '" + r.name + "'");
        sc.robots.push_back(std::move(r));
      }
    }
  }
  if (sc.formation.enabled && edges_node.IsSequence()) {
    for (std::size_t k = 0; k < edges_node.size(); ++k) {
      YamlMap e(edges_node[k], "formation.edges[" + std::to_string(k) + "]", path, diags);
      FormationEdge edge;
      edge.location = e.MapLocation();
      auto robot_id = [&](const std::string& key) {
        const auto name = e.RequiredString(key);
        if (!name) return -1;
        for (std::size_t r = 0; r < sc.robots.size(); ++r)
          if (sc.robots[r].name == *name) return static_cast<int>(r);
        e.Error(key, "no robot named '" + *name + "'");
        return -1;
      };
      edge.i = robot_id("i");
      edge.j = robot_id("j");
      edge.separation = e.RequiredNumber("separation", {}, "m");
      edge.weight = e.Number("weight", edge.weight, Range::NonNegative(), "");
      if (edge.i >= 0 && edge.i == edge.j) e.Error("j", "an edge needs two different robots");
      for (const auto& other : sc.formation.edges)
        if ((other.i == edge.i && other.j == edge.j) || (other.i == edge.j && other.j == edge.i))
          diags.Error(e.MapLocation(), "duplicate edge between the same two robots");
      e.Finish();
      if (edge.i >= 0 && edge.j >= 0) sc.formation.edges.push_back(edge);
    }
  }
  detail::CheckFormation(sc, diags);  // formation.cpp: cusps, starts far from their paths
  detail::ReadObstacles(top, sc, diags);   // obstacles.cpp: static bodies
  detail::CheckObstacles(sc, diags);
  detail::ReadSafety(top, sc, diags);
  if (sc.plant == Plant::kUnicycle && sc.estimator == EstimatorKind::kEkf && top.Has("estimator"))
    top.Error("estimator", "estimator 'ekf' needs wheel encoders: use plant 'bullet', or estimator 'ground_truth' on the unicycle");
  if (sc.plant == Plant::kUnicycle) sc.estimator = EstimatorKind::kGroundTruth;
  detail::ReadEvents(top, sc, diags);  // events.cpp: what happens during the run (after the plant and estimator)
  if (sc.comms.enabled && !sc.controller.enabled && !sc.safety.enabled)
    diags.Error(top.Location("comms"), "'comms' carries the controller's messages and the safety layer's beacons: it needs a 'controller' or 'safety'");
  if (sc.formation.enabled && !sc.controller.enabled)
    diags.Error(top.Location("formation"), "a 'formation' needs a 'controller' to drive its robots (they take no scripted commands)");
  if (sc.plant == Plant::kUnicycle && !sc.controller.enabled) {
    for (const auto& r : sc.robots)
      if (r.script.kind == Script::Kind::kNone && !sc.formation.enabled)
        diags.Error(r.location, "robot '" + r.name + "' has nothing to drive it (no command, no controller)");
  }
  {
    YamlMap out(top.Child("output"), "output", path, diags);
    sc.output.trace_rate = out.Number("trace_rate", sc.output.trace_rate, Range::NonNegative(), "Hz");
    if (sc.output.trace_rate > 0 && sc.output.trace_rate * sc.physics.dt > 1.0)
      out.Error("trace_rate", "'trace_rate' is faster than the physics step (1/dt = " + std::to_string(1.0 / sc.physics.dt) + " Hz)");
    out.Finish();
  }
  if (top.Has("render")) {
    YamlMap r(top.Child("render"), "render", path, diags);
    RenderSpec& rs = sc.render;
    if (r.Has("width")) rs.width = static_cast<int>(r.Integer("width", 1280, 2, 16384));
    if (r.Has("height")) rs.height = static_cast<int>(r.Integer("height", 720, 2, 16384));
    if ((rs.width && *rs.width % 2) || (rs.height && *rs.height % 2))
      diags.Error(r.MapLocation(), "render width and height must be even (H.264 yuv420p)");
    rs.fps = r.OptionalNumber("fps", Range::Positive(), "frames/s");
    rs.trail = r.OptionalNumber("trail", Range::NonNegative(), "s");
    rs.camera_width = r.OptionalNumber("camera_width", Range::Positive(), "m");
    if (auto c = r.NumberList("camera_center", 2, {}, "m")) rs.camera_center = std::array<double, 2>{(*c)[0], (*c)[1]};
    if (rs.camera_center && !rs.camera_width) r.Error("camera_center", "'camera_center' needs 'camera_width'");
    if (r.Has("camera")) rs.camera = r.Enum("camera", CameraChoice::kAuto, kCameraNames);
    if (rs.camera == CameraChoice::kFollow && rs.camera_center)
      r.Error("camera_center", "'camera: follow' moves the camera with the team: leave out 'camera_center'");
    r.Finish();
  }
  if (top.Has("expect")) ReadExpectations(top, sc, path, diags);
  top.Finish();
  CheckRanges(root, sc, diags);  // ranges.cpp: where the physics stays meaningful
  return sc;
}

}  // namespace

Scenario ParseScenario(const std::string& text, const std::string& path, const std::vector<Override>& overrides) {
  detail::ResolvedWorld world = detail::ResolveWorld(text, path, overrides);
  Diagnostics raw;
  Scenario sc = ParseTree(world.root, world.base_file, fs::path(path).stem().string(), raw);
  const Diagnostics diags = detail::RelocateToOverrides(raw, world.base_file, world.overrides);
  // Places kept for the checks after parsing (the plug-in, the URDFs): an overridden key's is its override's.
  for (SourceLocation* at : {&sc.controller.library_location, &sc.controller.params_location, &sc.controller.type_location,
                             &sc.controller.class_location})
    *at = detail::RelocateToOverride(*at, world.base_file, world.overrides);
  for (RobotSpec& r : sc.robots) r.urdf_location = detail::RelocateToOverride(r.urdf_location, world.base_file, world.overrides);
  diags.ThrowIfErrors();
  sc.warnings = diags.Warnings();
  sc.file = path;
  if (world.changed) {
    sc.base_file = world.base_file;
    sc.text = detail::ResolvedText(world);
    sc.overrides = std::move(world.overrides);
  } else {
    sc.text = text;
  }
  return sc;
}

const std::vector<ExpectationMetric>& ExpectationMetrics() {
  static const std::vector<ExpectationMetric> kMetrics = {
      {"formation_rms_max", "m", "every edge's formation error RMS over the last 10 s"},
      {"formation_max", "m", "every edge's largest |formation error| over the last 10 s"},
      {"formation_run_max", "m", "every edge's largest |formation error| over the whole run"},
      {"settle_time_max", "s", "every edge settles (stays below 1 cm for good) before this time"},
      {"y_e_rms_max", "m", "every robot's cross-track error y_e RMS over the last 10 s"},
      {"alpha_e_rms_max", "rad", "every robot's heading error RMS over the last 10 s"},
      {"estimation_error_rms_max", "m", "every robot's estimated-position error RMS over the run"},
      {"saturated_ticks_max", "ticks", "every robot's ticks with its wheel command limited"},
      {"not_converged_steps_max", "steps", "control steps that ended on the iteration limit"},
      {"collisions_max", "events", "contact events of the run, robot-robot and robot-obstacle (Bullet's contact manifolds)"},
      {"min_separation_m", "m", "every robot's smallest footprint distance to another robot over the run (a lower bound)", true},
      {"min_clearance_m", "m", "every robot's smallest footprint distance to an obstacle over the run (a lower bound)", true},
      {"recovery_time_max", "s",
       "every event's (or the named event's) recovery time: from the event until the formation error stays below 1 cm for the rest of its phase"},
      {"recovery_peak_max", "m", "every event's (or the named event's) largest formation error in its phase"},
      {"verdict", "", "the run's verdict is this or better: converged | not_converged"},
  };
  return kMetrics;
}

Expectation ParseExpectation(const std::string& text, const SourceLocation& where) {
  Diagnostics diags;
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    diags.Error(where, "expected METRIC=VALUE, got '" + text + "'");
  } else if (auto e = MakeExpectation(text.substr(0, eq), text.substr(eq + 1), where, diags)) {
    return *e;
  }
  diags.ThrowIfErrors();
  return {};
}

Scenario LoadScenario(const std::string& path, const std::vector<Override>& overrides) {
  std::string text;
  try {
    text = ReadFile(path);
  } catch (const std::exception&) {
    throw InputError(SourceLocation{path}, "cannot read world file '" + path + "'");
  }
  return ParseScenario(text, path, overrides);
}

}  // namespace formsim::scenario
