#include "formsim/runner/run_summary.hpp"

#include <sys/resource.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <variant>

#include "formsim/comms/network.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/core/hash.hpp"
#include "formsim/core/version.hpp"
#include "formsim/estimation/estimator.hpp"
#include "formsim/runner/events.hpp"
#include "formsim/runner/exchange.hpp"
#include "formsim/runner/proximity.hpp"
#include "formsim/runner/simulation.hpp"
#include "formsim/sim/health.hpp"
#include "formsim/sim/sensors.hpp"

namespace formsim::runner {
namespace {

using Json = nlohmann::ordered_json;

// ---- Summarize: the simulation's state and metrics into plain fields ----

// Every edge the formation ever has (scenario.formation_edges; a scenario built by hand: the world's edges).
std::vector<scenario::ActiveEdge> AllEdges(const scenario::Scenario& sc) {
  return sc.formation_edges.empty() ? InitialEdges(sc) : sc.formation_edges;
}

// The edges through the run's formation changes: in force at the end, last added, last removed, the
// separation last in force.
struct EdgeHistory {
  std::vector<char> active;
  std::vector<std::optional<double>> added_at, removed_at;
  std::vector<double> desired;
};

EdgeHistory EdgesThroughEvents(const Simulation& sim, const std::vector<scenario::ActiveEdge>& all) {
  const scenario::Scenario& sc = sim.world().scenario;
  EdgeHistory h;
  const std::size_t n = all.size();
  h.active.assign(n, 0);
  h.added_at.assign(n, std::nullopt);
  h.removed_at.assign(n, std::nullopt);
  for (std::size_t k = 0; k < n; ++k) h.desired.push_back(all[k].separation);
  for (const scenario::ActiveEdge& e : InitialEdges(sc)) h.active[static_cast<std::size_t>(e.id)] = 1;
  for (const AppliedEvent& a : sim.state().events) {
    const auto* fc = std::get_if<scenario::FormationChange>(&sc.events[a.index].action);
    if (!fc) continue;
    std::vector<char> now(n, 0);
    for (const scenario::ActiveEdge& e : fc->after) {
      const auto k = static_cast<std::size_t>(e.id);
      now[k] = 1;
      h.desired[k] = e.separation;
      if (!h.active[k]) h.added_at[k] = a.t;
    }
    for (std::size_t k = 0; k < n; ++k)
      if (h.active[k] && !now[k]) h.removed_at[k] = a.t;
    h.active = std::move(now);
  }
  return h;
}

std::vector<EdgeSummary> SummarizeEdges(const Simulation& sim, std::optional<double> since_opt) {
  const scenario::Scenario& sc = sim.world().scenario;
  const RunMetrics& m = sim.metrics();
  const std::vector<scenario::ActiveEdge> all = AllEdges(sc);
  const EdgeHistory h = EdgesThroughEvents(sim, all);
  const double since = since_opt.value_or(-std::numeric_limits<double>::infinity());
  std::vector<EdgeSummary> edges;
  for (std::size_t k = 0; k < all.size(); ++k) {
    const auto& e = all[k];
    EdgeSummary s;
    s.i = sc.robots[static_cast<std::size_t>(e.i)].name;
    s.j = sc.robots[static_cast<std::size_t>(e.j)].name;
    s.desired = h.desired[k];
    s.active = h.active[k] != 0;
    s.added_at = h.added_at[k];
    if (!s.active) s.removed_at = h.removed_at[k];
    const double from = s.active ? since : -std::numeric_limits<double>::infinity();  // a removed edge: its own last window
    s.error = m.edges[k].Stats(kFinalWindowS, kSettleToleranceM, from);
    s.max_run = m.edges[k].MaxAbs();
    s.verdict = m.edges[k].Judge(kFinalWindowS, kSettleToleranceM, from);
    s.trend = m.edges[k].TrendOver(kFinalWindowS, from);
    edges.push_back(std::move(s));
  }
  return edges;
}

std::optional<VerdictSummary> OverallVerdict(const std::vector<EdgeSummary>& edges) {
  if (edges.empty()) return std::nullopt;
  VerdictSummary v;
  for (const EdgeSummary& e : edges) {
    if (!e.active) continue;  // removed by an event: not judged
    ++v.edges;
    v.status = std::max(v.status, e.verdict);
    if (e.verdict == Verdict::kConverged) ++v.edges_converged;
  }
  if (v.edges == 0) return std::nullopt;
  return v;
}

// ---- Events: phases and recovery ----

// The samples of `s` with from <= t < to.
struct Slice {
  const std::vector<double>* t = nullptr;
  const std::vector<double>* e = nullptr;
  std::size_t begin = 0, end = 0;
  bool empty() const { return begin >= end; }
};

Slice SliceOf(const Series& s, double from, double to) {
  const auto& t = s.times();
  Slice sl{&t, &s.values(), 0, 0};
  sl.begin = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), from) - t.begin());
  sl.end = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), to) - t.begin());
  return sl;
}

double MaxOf(const Slice& s) {
  double m = 0.0;
  for (std::size_t k = s.begin; k < s.end; ++k) m = std::max(m, std::abs((*s.e)[k]));
  return m;
}

// When e comes below the tolerance for the rest of [from, to) for at least kMinSettledHoldS (or from `from`
// when it never reached the tolerance there); none if it does not.
std::optional<double> SettledAt(const Slice& s, double from, double to) {
  if (s.empty()) return std::nullopt;
  std::size_t k = s.end;
  while (k > s.begin && std::abs((*s.e)[k - 1]) < kSettleToleranceM) --k;
  if (k == s.begin) return from;
  if (k < s.end && to - (*s.t)[k] >= kMinSettledHoldS - 1e-9) return (*s.t)[k];
  return std::nullopt;
}

// The verdict of Series::Judge over a slice (its last kFinalWindowS, and the window before it).
Verdict SliceVerdict(const Slice& s, double* max_last) {
  *max_last = 0.0;
  if (s.empty()) return Verdict::kNotConverged;
  const double t_end = (*s.t)[s.end - 1];
  double last = 0.0, prev = 0.0;
  int n_last = 0, n_prev = 0;
  for (std::size_t k = s.begin; k < s.end; ++k) {
    const double t = (*s.t)[k], a = std::abs((*s.e)[k]);
    if (t >= t_end - kFinalWindowS - 1e-9) {
      *max_last = std::max(*max_last, a);
      last += a;
      ++n_last;
    } else if (t >= t_end - 2.0 * kFinalWindowS - 1e-9) {
      prev += a;
      ++n_prev;
    }
  }
  if (*max_last < kSettleToleranceM) return Verdict::kConverged;
  const double ml = n_last ? last / n_last : 0.0, mp = n_prev ? prev / n_prev : 0.0;
  if (n_prev > 0 && ml > kSettleToleranceM && ml - mp > kSettleToleranceM) return Verdict::kDiverging;
  return Verdict::kNotConverged;
}

// Events, phases and the start of the final phase of `s` (filled in place).
void SummarizeEvents(const Simulation& sim, RunSummary& s) {
  const scenario::Scenario& sc = sim.world().scenario;
  if (sc.events.empty()) return;
  const double end = s.sim_time;
  const std::vector<AppliedEvent>& applied = sim.state().events;
  for (std::size_t k = 0; k < sc.events.size(); ++k) {
    const scenario::Event& ev = sc.events[k];
    EventSummary e;
    e.index = k;
    e.name = ev.name;
    e.label = scenario::EventLabel(sc, k);
    e.action = scenario::ActionKey(ev.action);
    if (const int r = scenario::ActionRobot(ev.action); r >= 0) e.robot = sc.robots[static_cast<std::size_t>(r)].name;
    e.fault = scenario::IsFault(ev.action);
    e.at = ev.at;
    s.events.push_back(std::move(e));
  }
  // Phase starts: 0 and every tick an event was applied on (events of one tick share their phase).
  std::vector<double> starts{0.0};
  std::vector<std::vector<std::size_t>> at_start(1);
  std::vector<std::size_t> edges_in_force{InitialEdges(sc).size()};
  std::size_t edges_now = edges_in_force.back();
  long long phase_tick = 0;  // events at tick 0 belong to phase 0
  for (const AppliedEvent& a : applied) {
    EventSummary& e = s.events[a.index];
    e.applied = true;
    e.t = a.t;
    e.tick = a.tick;
    if (a.tick != phase_tick) {
      starts.push_back(a.t);
      at_start.emplace_back();
      edges_in_force.push_back(edges_now);
      phase_tick = a.tick;
    }
    if (const auto* fc = std::get_if<scenario::FormationChange>(&sc.events[a.index].action)) edges_now = fc->after.size();
    at_start.back().push_back(a.index);
    edges_in_force.back() = edges_now;
  }
  const Series& fe = sim.metrics().formation_error;
  for (std::size_t p = 0; p < starts.size(); ++p) {
    PhaseSummary ph;
    ph.from = starts[p];
    ph.to = p + 1 < starts.size() ? starts[p + 1] : end;
    ph.events = at_start[p];
    ph.edges = edges_in_force[p];
    // The final phase takes the last sample (at the end of the run) too.
    const Slice sl = SliceOf(fe, ph.from, p + 1 < starts.size() ? ph.to : std::numeric_limits<double>::infinity());
    ph.verdict = SliceVerdict(sl, &ph.max_last);
    ph.peak = MaxOf(sl);
    ph.settled_at = SettledAt(sl, ph.from, ph.to);
    if (!fe.empty()) {
      for (std::size_t k : ph.events) {
        EventRecovery r;
        r.phase_end = ph.to;
        r.error_before = MaxOf(SliceOf(fe, ph.from - kRecoveryBeforeS, ph.from));
        r.peak = ph.peak;
        if (ph.settled_at) r.settle_time = *ph.settled_at - ph.from;
        const double w_end = std::min(ph.from + kRecoveryWindowS, ph.to);
        const Slice w = SliceOf(fe, ph.from, p + 1 < starts.size() || w_end < end ? w_end : std::numeric_limits<double>::infinity());
        double sq = 0.0;
        for (std::size_t q = w.begin; q < w.end; ++q) sq += (*w.e)[q] * (*w.e)[q];
        r.rms_window = w.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(w.end - w.begin));
        r.window = w_end - ph.from;
        s.events[k].recovery = r;
      }
    }
    s.phases.push_back(std::move(ph));
  }
  // The final window of the edges and the verdict: within the last phase that lasts kMinSettledHoldS or more.
  for (std::size_t p = s.phases.size(); p-- > 0;)
    if (end - s.phases[p].from >= kMinSettledHoldS || p == 0) {
      s.final_phase_from = s.phases[p].from;
      break;
    }
}

std::optional<HealthSummary> SummarizeHealth(const sim::WorldHealth* health, int robot) {
  if (!health) return std::nullopt;
  const sim::HealthLimits& l = health->limits(robot);
  const sim::HealthLimits& p = health->peak_fraction(robot);
  return HealthSummary{l.max_speed, l.max_height, l.max_acceleration, l.max_yaw_rate,
                       p.max_speed, p.max_height, p.max_acceleration, p.max_yaw_rate};
}

RobotSummary SummarizeRobot(const Simulation& sim, std::size_t i) {
  const scenario::RobotSpec& spec = sim.world().scenario.robots[i];
  const sim::RobotModel& mdl = sim.world().models[i];
  const RobotSimState& st = sim.state().robots[i];
  const RunMetrics& m = sim.metrics();
  RobotSummary r;
  r.name = spec.name;
  r.urdf = spec.urdf;
  for (const auto& w : mdl.drive.wheels)
    r.wheels.push_back({w.joint_name, w.side == sim::WheelSide::kLeft ? "left" : "right", w.radius});
  r.wheel_radius = mdl.drive.wheel_radius;
  r.track = mdl.drive.track;
  r.max_torque = mdl.drive.max_torque;
  r.max_speed = mdl.drive.max_speed;
  if (sim.world().scenario.formation.enabled) {
    r.tracking.emplace();
    for (std::size_t c = 0; c < 3; ++c) (*r.tracking)[c] = m.tracking[i][c].Stats(kFinalWindowS, kSettleToleranceM);
  }
  if (sim.has_estimates()) r.estimation_error_rms = m.estimation[i].Rms();
  if (const sim::RobotSensors* sen = sim.sensors(i)) {
    const sim::SensorCounters& c = sen->counters();
    const estimation::EstimatorCounters& e = sim.estimator(i)->counters();
    r.pose_fixes = PoseFixSummary{c.fixes_measured, c.fixes_delivered, c.fixes_skipped_outage,
                                  e.fixes_applied, e.fixes_delayed, e.fixes_rejected};
  }
  r.saturated_ticks = st.saturated_ticks;
  r.slip_rms = m.SlipRms(i);
  r.slip_max_abs = m.slip_max_abs[i];
  r.max_tilt = st.max_tilt;
  r.tipped = st.tipped;
  if (st.tipped) r.tipped_at = st.tipped_at;
  r.stalled_steps = sim.health() ? sim.health()->stalled_steps(static_cast<int>(i)) : 0;
  r.health = SummarizeHealth(sim.health(), static_cast<int>(i));
  const RobotProximity& p = sim.proximity().robots()[i];
  const scenario::Scenario& sc = sim.world().scenario;
  if (std::isfinite(p.min_separation)) {
    r.min_separation = p.min_separation;
    r.nearest_robot = sc.robots[static_cast<std::size_t>(p.nearest_robot)].name;
  }
  if (std::isfinite(p.min_clearance)) {
    r.min_clearance = p.min_clearance;
    r.nearest_obstacle = sc.obstacles[static_cast<std::size_t>(p.nearest_obstacle)].body.name;
  }
  r.contact_events = p.contact_events;
  return r;
}

ProximitySummary SummarizeProximity(const Simulation& sim) {
  const scenario::Scenario& sc = sim.world().scenario;
  const ProximityMonitor& pm = sim.proximity();
  const double dt = sc.physics.dt;
  ProximitySummary s;
  s.source = ToString(pm.source());
  s.obstacles = sc.obstacles.size();
  for (const PairRecord& p : pm.Pairs()) {
    const bool rr = p.kind == sim::Contact::Kind::kRobotRobot;
    PairSummary out;
    out.kind = rr ? "robot_robot" : "robot_obstacle";
    out.a = sc.robots[static_cast<std::size_t>(p.a)].name;
    out.b = rr ? sc.robots[static_cast<std::size_t>(p.b)].name : sc.obstacles[static_cast<std::size_t>(p.b)].body.name;
    if (std::isfinite(p.min_distance)) {
      out.min_distance = p.min_distance;
      out.min_distance_at = p.min_distance_t;
    }
    out.events = p.events;
    if (p.first_contact_t >= 0) out.first_contact = p.first_contact_t;
    out.contact_time = static_cast<double>(p.contact_steps) * dt;
    out.max_impulse = p.max_impulse;
    ContactTotals& tot = rr ? s.robot_robot : s.robot_obstacle;
    tot.events += p.events;
    if (p.events > 0) ++tot.pairs;
    if (p.first_contact_t >= 0 && (!tot.first_contact || p.first_contact_t < *tot.first_contact)) tot.first_contact = p.first_contact_t;
    tot.contact_time += out.contact_time;
    s.pairs.push_back(std::move(out));
  }
  for (std::size_t i = 0; i < pm.robots().size(); ++i) {
    const RobotProximity& r = pm.robots()[i];
    if (std::isfinite(r.min_separation) && (!s.min_separation || r.min_separation < *s.min_separation)) {
      s.min_separation = r.min_separation;
      s.min_separation_at = r.min_separation_t;
      const std::size_t j = static_cast<std::size_t>(r.nearest_robot);
      s.min_separation_pair = sc.robots[std::min(i, j)].name + "-" + sc.robots[std::max(i, j)].name;
    }
    if (std::isfinite(r.min_clearance) && (!s.min_clearance || r.min_clearance < *s.min_clearance)) {
      s.min_clearance = r.min_clearance;
      s.min_clearance_at = r.min_clearance_t;
      s.min_clearance_robot = sc.robots[i].name;
      s.min_clearance_obstacle = sc.obstacles[static_cast<std::size_t>(r.nearest_obstacle)].body.name;
    }
  }
  return s;
}

std::optional<std::vector<LinkSummary>> SummarizeLinks(const Simulation& sim) {
  const Exchange* ex = sim.exchange();
  if (!ex || !ex->network()) return std::nullopt;
  const auto& robots = sim.world().scenario.robots;
  const comms::Network& net = *ex->network();
  std::vector<LinkSummary> links;
  for (int a = 0; a < net.size(); ++a) {
    for (RobotId b : ex->neighbours(a)) {
      const comms::LinkCounters& lc = net.Counters(a, b);
      links.push_back({robots[static_cast<std::size_t>(a)].name, robots[static_cast<std::size_t>(b)].name, lc.sent,
                       lc.delivered, lc.dropped_loss + lc.dropped_range + lc.dropped_down, lc.dropped_range, lc.late,
                       lc.dropped_down});
    }
  }
  return links;
}

std::optional<ControllerSummary> SummarizeController(const Simulation& sim) {
  if (!sim.has_controller()) return std::nullopt;
  const ControlSimState& c = sim.state().control;
  ControllerSummary s;
  s.type = sim.controller_type();
  s.centralized = sim.centralized();
  s.steps = c.steps;
  s.iterations_mean = c.steps ? static_cast<double>(c.rounds_sum) / static_cast<double>(c.steps) : 0.0;
  s.iterations_max = c.rounds_max;
  s.not_converged_steps = c.not_converged_steps;
  if (const ControllerMeter* meter = sim.controller_meter())  // the same for every controller type
    s.meter = MeterSummary{meter->messages_sent, meter->MedianMicroseconds(), meter->MeanMicroseconds()};
  s.figures = sim.ControllerFigures();
  s.estimator = sim.world().scenario.estimator;
  s.links = SummarizeLinks(sim);
  if (s.links) s.rounds_per_period = sim.exchange()->schedule().rounds;
  return s;
}

// The process's peak resident memory [bytes] (getrusage; Linux reports kB); 0 if unavailable.
double PeakRssBytes() {
  rusage usage{};
  return getrusage(RUSAGE_SELF, &usage) == 0 ? static_cast<double>(usage.ru_maxrss) * 1024.0 : 0.0;
}

// ---- Judge ----

// "file:line:col: " (or "key: " for a flag) before a violated expectation's line.
std::string Where(const SourceLocation& at) {
  if (at.line > 0) return at.file + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": ";
  return at.key.empty() ? "" : at.key + ": ";
}

std::string UnitOf(const std::string& metric) {
  for (const auto& k : scenario::ExpectationMetrics())
    if (metric == k.name) return k.unit;
  return "";
}

ExpectationResult JudgeVerdict(const RunSummary& s, const scenario::Expectation& e) {
  ExpectationResult r;
  r.metric = e.metric;
  r.required = e.verdict;
  r.measured_verdict = s.verdict ? ToString(s.verdict->status) : "none";
  const std::string& got = r.measured_verdict;
  r.passed = got == "converged" || (e.verdict == "not_converged" && got == "not_converged");
  r.message = Where(e.location) + "expect: verdict " + e.verdict + ": the run's verdict is " + got;
  return r;
}

bool IsLowerBound(const std::string& metric) {
  for (const auto& k : scenario::ExpectationMetrics())
    if (metric == k.name) return k.lower_bound;
  return false;
}

ExpectationResult JudgeMetric(const RunSummary& s, const scenario::Expectation& e) {
  const ExpectationMeasure* row = FindExpectationMeasure(e.metric);
  FORMSIM_ASSERT(row != nullptr, "Judge: no measure for the expectation metric " + e.metric);
  const std::optional<Measured> m = row->measure_event ? row->measure_event(s, e.event) : row->measure(s);
  const std::string unit = UnitOf(e.metric);
  ExpectationResult r;
  r.metric = e.metric;
  r.event = e.event;
  r.limit = e.limit;
  r.lower_bound = IsLowerBound(e.metric);
  if (m) {
    r.measured = m->value;
    r.worst = m->whose;
  }
  r.passed = m && (r.lower_bound ? m->value >= e.limit : m->value <= e.limit);
  const char* op = r.lower_bound ? ">=" : "<=";
  char buf[256];
  const std::string metric = e.event.empty() ? e.metric : e.metric + " (event " + e.event + ")";
  if (!m && !e.event.empty())
    std::snprintf(buf, sizeof buf, "expect: %s %s %g %s: this run has no applied event named '%s'", metric.c_str(), op,
                  e.limit, unit.c_str(), e.event.c_str());
  else if (!m)
    std::snprintf(buf, sizeof buf, "expect: %s %s %g %s: this run has nothing to measure it on", e.metric.c_str(), op, e.limit, unit.c_str());
  else if (!std::isfinite(m->value))
    std::snprintf(buf, sizeof buf, "expect: %s %s %g %s: %s never settles", metric.c_str(), op, e.limit, unit.c_str(), m->whose.c_str());
  else
    std::snprintf(buf, sizeof buf, "expect: %s %s %g %s: %s measured %.6g %s", metric.c_str(), op, e.limit, unit.c_str(),
                  m->whose.c_str(), m->value, unit.c_str());
  r.message = Where(e.location) + buf;
  return r;
}

// ---- The metric table ----

std::string Whose(const EdgeSummary& e) { return "edge " + e.i + "-" + e.j; }
std::string Whose(const EventSummary& e) {
  char t[32];
  std::snprintf(t, sizeof t, "%.6g", e.t);
  return "event " + e.label + " at " + t + " s";
}

// The largest value(event) over the applied events with a recovery (the one named `name`, or all), +inf for
// one that never settles.
template <class F>
std::function<std::optional<Measured>(const RunSummary&, const std::string&)> WorstEvent(F value) {
  return [value](const RunSummary& s, const std::string& name) {
    std::optional<Measured> worst;
    for (const EventSummary& e : s.events) {
      if (!e.applied || !e.recovery || (!name.empty() && e.name != name)) continue;
      const double v = value(*e.recovery);
      if (!worst || v > worst->value) worst = Measured{v, Whose(e)};
    }
    return worst;
  };
}
std::string Whose(const RobotSummary& r) { return "robot " + r.name; }

// The largest value(item) over `items` of the summary and whose it is (the first of equal ones); items whose
// value is nullopt do not count.
template <class Item, class F>
std::function<std::optional<Measured>(const RunSummary&)> WorstOf(std::vector<Item> RunSummary::*items, F value) {
  return [items, value](const RunSummary& s) {
    std::optional<Measured> worst;
    for (const Item& x : s.*items) {
      const std::optional<double> v = value(x);
      if (v && (!worst || *v > worst->value)) worst = Measured{*v, Whose(x)};
    }
    return worst;
  };
}

// The smallest value(robot) over the robots and whose it is (lower-bound metrics).
template <class F>
std::function<std::optional<Measured>(const RunSummary&)> LeastOf(F value) {
  return [value](const RunSummary& s) {
    std::optional<Measured> least;
    for (const RobotSummary& x : s.robots) {
      const std::optional<double> v = value(x);
      if (v && (!least || *v < least->value)) least = Measured{*v, Whose(x)};
    }
    return least;
  };
}

// When the run's first contact happened [s] (+inf: never).
double FirstContact(const ProximitySummary& p) {
  double t = std::numeric_limits<double>::infinity();
  for (const auto* c : {&p.robot_robot, &p.robot_obstacle})
    if (c->first_contact) t = std::min(t, *c->first_contact);
  return t;
}

// A robot's tracking statistic of one component (formation worlds).
auto TrackingRms(TrackingComponent c) {
  return [c](const RobotSummary& r) -> std::optional<double> {
    if (!r.tracking) return std::nullopt;
    return (*r.tracking)[c].rms_window;
  };
}

const std::vector<ExpectationMeasure>& MeasureTable() {
  static const std::vector<ExpectationMeasure> kTable = {
      // Edges an event removed are not judged on the final window (nor on settling).
      {"formation_rms_max", WorstOf(&RunSummary::edges, [](const EdgeSummary& e) {
         return e.active ? std::optional(e.error.rms_window) : std::nullopt;
       })},
      {"formation_max", WorstOf(&RunSummary::edges, [](const EdgeSummary& e) {
         return e.active ? std::optional(e.error.max_window) : std::nullopt;
       })},
      {"formation_run_max", WorstOf(&RunSummary::edges, [](const EdgeSummary& e) { return std::optional(e.max_run); })},
      {"settle_time_max", WorstOf(&RunSummary::edges, [](const EdgeSummary& e) -> std::optional<double> {  // never settled: +inf
         if (!e.active) return std::nullopt;
         return e.error.settle_time.value_or(std::numeric_limits<double>::infinity());
       })},
      {"y_e_rms_max", WorstOf(&RunSummary::robots, TrackingRms(kYe))},
      {"alpha_e_rms_max", WorstOf(&RunSummary::robots, TrackingRms(kAlphaE))},
      {"estimation_error_rms_max", WorstOf(&RunSummary::robots, [](const RobotSummary& r) { return r.estimation_error_rms; })},
      {"saturated_ticks_max",
       WorstOf(&RunSummary::robots, [](const RobotSummary& r) { return std::optional(static_cast<double>(r.saturated_ticks)); })},
      {"not_converged_steps_max",
       [](const RunSummary& s) -> std::optional<Measured> {
         if (!s.controller) return std::nullopt;
         return Measured{static_cast<double>(s.controller->not_converged_steps), "controller"};
       }},
      {"collisions_max",
       [](const RunSummary& s) -> std::optional<Measured> {
         const ProximitySummary& p = s.proximity;
         std::string whose = "the run";
         const double first = FirstContact(p);
         for (const PairSummary& x : p.pairs)  // the pair that touched first
           if (x.first_contact && *x.first_contact == first) {
             whose = (x.kind == "robot_robot" ? "robots " : "robot and obstacle ") + x.a + "-" + x.b + " (first)";
             break;
           }
         return Measured{static_cast<double>(p.robot_robot.events + p.robot_obstacle.events), whose};
       }},
      {"min_separation_m", LeastOf([](const RobotSummary& r) { return r.min_separation; })},
      {"min_clearance_m", LeastOf([](const RobotSummary& r) { return r.min_clearance; })},
      {"recovery_time_max", nullptr, WorstEvent([](const EventRecovery& r) {
         return r.settle_time.value_or(std::numeric_limits<double>::infinity());
       })},
      {"recovery_peak_max", nullptr, WorstEvent([](const EventRecovery& r) { return r.peak; })},
  };
  return kTable;
}

// ---- JSON ----

Json Nullable(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

Json TrackingJson(const SeriesStats& s) {
  return {{"rms_last_10s", s.rms_window}, {"max_last_10s", s.max_window}, {"final", s.final_value}};
}

Json EdgeJson(const EdgeSummary& e, bool events) {
  Json j = {{"i", e.i},
          {"j", e.j},
          {"desired_m", e.desired},
          {"formation_error_m",
           {{"final", e.error.final_value},
            {"rms_last_10s", e.error.rms_window},
            {"max_last_10s", e.error.max_window},
            {"settle_time_s", Nullable(e.error.settle_time)},
            {"max_run", e.max_run}}},
          {"verdict",
           {{"status", e.active ? ToString(e.verdict) : "removed"},
            {"mean_abs_last_10s", e.trend.mean_abs_last},
            {"mean_abs_previous_10s", e.trend.has_prev ? Json(e.trend.mean_abs_prev) : Json(nullptr)}}}};
  if (events) {  // worlds with events only (the others' files stay as they were)
    j["active"] = e.active;
    j["added_at_s"] = Nullable(e.added_at);
    j["removed_at_s"] = Nullable(e.removed_at);
  }
  return j;
}

Json EventJson(const EventSummary& e) {
  Json j{{"index", e.index}, {"name", e.name.empty() ? Json(nullptr) : Json(e.name)}, {"label", e.label},
         {"action", e.action}, {"robot", e.robot.empty() ? Json(nullptr) : Json(e.robot)}, {"fault", e.fault},
         {"at_s", e.at}, {"applied", e.applied}};
  if (e.applied) {
    j["t_s"] = e.t;
    j["tick"] = e.tick;
  }
  if (const auto& r = e.recovery)
    j["recovery"] = {{"error_before_m", r->error_before}, {"peak_m", r->peak}, {"settle_time_s", Nullable(r->settle_time)},
                     {"rms_window_m", r->rms_window}, {"window_s", r->window}, {"phase_end_s", r->phase_end}};
  else
    j["recovery"] = nullptr;
  return j;
}

Json PhaseJson(const PhaseSummary& p) {
  return {{"from_s", p.from}, {"to_s", p.to}, {"events", p.events}, {"edges", p.edges}, {"verdict", ToString(p.verdict)},
          {"max_last_10s_m", p.max_last}, {"peak_m", p.peak}, {"settled_at_s", Nullable(p.settled_at)}};
}

Json RobotSummaryJson(const RobotSummary& r) {
  Json j{{"name", r.name}};
  if (r.tracking) {
    j["x_e_m"] = TrackingJson((*r.tracking)[kXe]);
    j["y_e_m"] = TrackingJson((*r.tracking)[kYe]);
    j["alpha_e_rad"] = TrackingJson((*r.tracking)[kAlphaE]);
  }
  if (r.estimation_error_rms) j["estimation_error_rms_m"] = *r.estimation_error_rms;
  if (const auto& p = r.pose_fixes)
    j["pose_fixes"] = {{"measured", p->measured}, {"delivered", p->delivered}, {"skipped_outage", p->skipped_outage},
                       {"applied", p->applied},   {"applied_delayed", p->applied_delayed}, {"rejected", p->rejected}};
  j["saturated_ticks"] = r.saturated_ticks;
  j["slip_rms"] = r.slip_rms;
  j["slip_max_abs"] = r.slip_max_abs;
  j["tipped"] = r.tipped;
  if (r.stalled_steps > 0) j["stalled_steps"] = r.stalled_steps;  // only when a motor stalled (docs/run-directory.md)
  if (r.qp_relaxed) j["qp_relaxed"] = *r.qp_relaxed;
  j["min_separation_m"] = Nullable(r.min_separation);
  if (r.min_separation) j["nearest_robot"] = r.nearest_robot;
  j["min_clearance_m"] = Nullable(r.min_clearance);
  if (r.min_clearance) j["nearest_obstacle"] = r.nearest_obstacle;
  j["contact_events"] = r.contact_events;
  return j;
}

Json TotalsJson(const ContactTotals& c) {
  return {{"events", c.events}, {"pairs", c.pairs}, {"first_contact_s", Nullable(c.first_contact)}, {"contact_time_s", c.contact_time}};
}

// summary.json's "contacts" and "distances" (docs/run-directory.md).
void ProximityJson(const ProximitySummary& p, Json& j) {
  j["contacts"] = {{"source", p.source},
                   {"contact_distance_m", sim::kContactDistanceM},
                   {"events", p.robot_robot.events + p.robot_obstacle.events},
                   {"robot_robot", TotalsJson(p.robot_robot)},
                   {"robot_obstacle", TotalsJson(p.robot_obstacle)}};
  Json pairs = Json::array();
  for (const PairSummary& x : p.pairs)
    pairs.push_back({{"kind", x.kind},
                     {"from", x.a},
                     {"to", x.b},
                     {"min_distance_m", Nullable(x.min_distance)},
                     {"min_distance_at_s", Nullable(x.min_distance_at)},
                     {"events", x.events},
                     {"first_contact_s", Nullable(x.first_contact)},
                     {"contact_time_s", x.contact_time},
                     {"max_impulse_ns", x.max_impulse}});
  j["distances"] = {{"obstacles", p.obstacles},
                    {"near_pair_m", kNearPairM},
                    {"min_separation_m", Nullable(p.min_separation)},
                    {"min_separation_at_s", Nullable(p.min_separation_at)},
                    {"min_separation_pair", p.min_separation_pair},
                    {"min_clearance_m", Nullable(p.min_clearance)},
                    {"min_clearance_at_s", Nullable(p.min_clearance_at)},
                    {"min_clearance_robot", p.min_clearance_robot},
                    {"min_clearance_obstacle", p.min_clearance_obstacle},
                    {"pairs", pairs}};
}

Json ControllerJson(const ControllerSummary& c) {
  Json j{{"type", c.type},
         {"centralized", c.centralized},
         {"steps", c.steps},
         {"iterations_mean", c.iterations_mean},
         {"iterations_max", c.iterations_max},
         {"not_converged_steps", c.not_converged_steps}};
  if (c.meter) {
    j["messages_sent"] = c.meter->messages_sent;
    j["time_per_step_us"] = c.meter->time_per_step_us;  // machine-dependent (not in the digests)
    j["time_per_step_mean_us"] = c.meter->time_per_step_mean_us;
  }
  Json own = Json::object();
  for (const control::Figure& f : c.figures) own[f.name] = f.value;
  j[c.type] = own;
  return j;
}

constexpr const char* kVerdictRule =
    "converged: max |formation error| over the last 10 s < settle_tolerance_m; diverging: its mean |error| over the last "
    "10 s exceeds the tolerance and the mean of the 10 s before by more than the tolerance; else not_converged";

constexpr const char* kPhaseRule =
    "with events: the last 10 s are taken within the run's last phase (from final_phase_from_s), edges removed by an "
    "event are not judged; each phase has its own verdict on the formation error e(t) = max over the edges in force";

Json HeaderJson(const RunHeader& h, const std::string& status) {
  Json run;
  run["format_version"] = kRunFormatVersion;
  run["status"] = status;
  run["formsim_version"] = h.formsim_version;
  run["world_file"] = h.world_file;
  run["world_hash_fnv1a64"] = h.world_hash;
  if (!h.base_world.empty()) {
    run["base_world"] = h.base_world;
    Json overrides = Json::array();
    for (const auto& o : h.overrides) overrides.push_back({{"key", o.key}, {"value", o.value}, {"from", o.from}});
    run["overrides"] = overrides;
  }
  run["seed"] = h.seed;
  run["plant"] = scenario::ToString(h.plant);
  run["dt_s"] = h.dt;
  run["controller"] = {{"type", h.controller_type}, {"centralized", h.centralized}};
  return run;
}

Json RobotRunJson(const RobotSummary& r) {
  Json wheels = Json::array();
  for (const auto& w : r.wheels) wheels.push_back({{"joint", w.joint}, {"side", w.side}, {"radius_m", w.radius}});
  Json health = nullptr;
  if (const auto& h = r.health)
    health = {{"speed_limit_mps", h->speed_limit},
              {"height_limit_m", h->height_limit},
              {"acceleration_limit_mps2", h->acceleration_limit},
              {"yaw_rate_limit_radps", h->yaw_rate_limit},
              {"peak_fraction",
               {{"speed", h->speed_peak}, {"height", h->height_peak}, {"acceleration", h->acceleration_peak}, {"yaw_rate", h->yaw_rate_peak}}}};
  return {{"name", r.name},
          {"urdf", r.urdf},
          {"wheels", wheels},
          {"wheel_radius_m", r.wheel_radius},
          {"track_m", r.track},
          {"max_torque_nm", r.max_torque},
          {"max_speed_radps", r.max_speed},
          {"saturated_ticks", r.saturated_ticks},
          {"slip_rms", r.slip_rms},
          {"slip_max_abs", r.slip_max_abs},
          {"max_tilt_rad", r.max_tilt},
          {"tipped", r.tipped},
          {"tipped_at_s", Nullable(r.tipped_at)},
          {"stalled_steps", r.stalled_steps},
          {"health", health}};
}

Json ExpectationJson(const ExpectationResult& e) {
  Json r{{"metric", e.metric}};
  if (e.metric == "verdict") {
    r["required"] = e.required;
    r["measured"] = e.measured_verdict;
    r["passed"] = e.passed;
    return r;
  }
  if (!e.event.empty()) r["event"] = e.event;
  r["limit"] = e.limit;
  r["bound"] = e.lower_bound ? "min" : "max";
  r["measured"] = e.measured ? (std::isfinite(*e.measured) ? Json(*e.measured) : Json("never")) : Json(nullptr);
  r["passed"] = e.passed;
  if (e.measured) r["worst"] = e.worst;
  return r;
}

}  // namespace

RunHeader DescribeRun(const Simulation& sim) {
  const scenario::Scenario& sc = sim.world().scenario;
  RunHeader h;
  h.formsim_version = kVersion;
  h.world_file = sc.file;
  h.world_hash = Fnv1a64Hex(sc.text);  // of world.yaml: the resolved document when overridden
  h.base_world = sc.base_file;
  if (!sc.base_file.empty()) {
    for (const auto& o : sc.overrides) {
      const std::string at = o.where.line > 0 ? ":" + std::to_string(o.where.line) + ":" + std::to_string(o.where.column) : "";
      h.overrides.push_back({o.key, o.value, o.where.file + at});
    }
  }
  h.seed = sc.seed;
  h.plant = sc.plant;
  h.dt = sc.physics.dt;
  h.controller_type = sim.controller_type();
  h.centralized = sim.centralized();
  return h;
}

RunSummary Summarize(const Simulation& sim, const std::string& status, const RunTiming& timing,
                     std::vector<std::string> warnings) {
  const scenario::Scenario& sc = sim.world().scenario;
  RunSummary s;
  s.header = DescribeRun(sim);
  s.status = status;
  if (sim.failed()) s.error = sim.failure();
  s.world = sc.name;
  s.steps = sim.tick();
  s.sim_time = static_cast<double>(sim.tick()) * sc.physics.dt;
  s.timing = timing;
  s.real_time_factor = timing.wall_time > 0 ? s.sim_time / timing.wall_time : 0.0;
  const double total = timing.setup_time + timing.wall_time;
  s.real_time_factor_end_to_end = total > 0 ? s.sim_time / total : 0.0;
  s.peak_rss_bytes = PeakRssBytes();
  for (const auto& [name, seconds] : sim.stage_times().Named()) s.stage_wall_times.emplace_back(name, seconds);
  s.trace_rate_hz = 1.0 / (static_cast<double>(sim.record_every()) * sc.physics.dt);
  s.formation = sc.formation.enabled;
  SummarizeEvents(sim, s);
  s.edges = SummarizeEdges(sim, s.final_phase_from);
  s.verdict = OverallVerdict(s.edges);
  for (std::size_t i = 0; i < sim.state().robots.size(); ++i) s.robots.push_back(SummarizeRobot(sim, i));
  s.controller = SummarizeController(sim);
  s.proximity = SummarizeProximity(sim);
  if (const SafetyLayer* layer = sim.safety()) {
    SafetySummary& f = s.safety.emplace();
    const scenario::SafetySpec& spec = layer->spec();
    f.min_distance = spec.min_distance, f.gamma = spec.gamma, f.offset = spec.offset, f.horizon = spec.horizon;
    double change = 0.0;
    for (std::size_t i = 0; i < layer->robots().size(); ++i) {
      const RobotSafety& r = layer->robots()[i];
      f.ticks += r.ticks;
      f.active_ticks += r.active_ticks;
      f.infeasible_ticks += r.infeasible_ticks;
      change += r.change_sum;
      f.max_change = std::max(f.max_change, r.change_max);
      if (r.infeasible_ticks > 0) f.stopped_robots.push_back(sim.world().scenario.robots[i].name);
    }
    f.mean_change = f.active_ticks > 0 ? change / static_cast<double>(f.active_ticks) : 0.0;
  }
  s.warnings = std::move(warnings);
  if (sim.has_controller() && !sim.centralized()) {  // rate limits relaxed: per robot, and a warning each
    const std::vector<control::Figures> figures = sim.RobotFigures();
    for (std::size_t i = 0; i < figures.size() && i < s.robots.size(); ++i)
      for (const control::Figure& f : figures[i]) {
        if (f.name != "qp_relaxed") continue;
        s.robots[i].qp_relaxed = f.value;
        if (f.value > 0)
          s.warnings.push_back("robot '" + s.robots[i].name + "': its local QP was infeasible with the rate limits in " +
                               std::to_string(std::llround(f.value)) +
                               " solves and was relaxed by dropping the fewest rate rows (docs/controller.md, "
                               "'Infeasible rate limits'; summary.json robots[].qp_relaxed)");
      }
  }
  return s;
}

std::vector<std::string> RunJudgement::Failures() const {
  std::vector<std::string> out;
  for (const ExpectationResult& e : expectations)
    if (!e.passed) out.push_back(e.message);
  return out;
}

bool RunJudgement::Passed() const {
  return std::all_of(expectations.begin(), expectations.end(), [](const ExpectationResult& e) { return e.passed; });
}

RunJudgement Judge(const RunSummary& summary, std::span<const scenario::Expectation> expect) {
  RunJudgement j;
  if (summary.verdict) j.verdict = ToString(summary.verdict->status);
  for (const scenario::Expectation& e : expect)
    j.expectations.push_back(e.metric == "verdict" ? JudgeVerdict(summary, e) : JudgeMetric(summary, e));
  return j;
}

std::span<const ExpectationMeasure> ExpectationMeasures() { return MeasureTable(); }

const ExpectationMeasure* FindExpectationMeasure(const std::string& metric) {
  for (const ExpectationMeasure& m : MeasureTable())
    if (metric == m.metric) return &m;
  return nullptr;
}

// Both files print strings that came from the user's files (names, paths): the readers refuse text that is not
// UTF-8, and a string that is not (from a program's own world) is printed with U+FFFD rather than throwing
// halfway between the two files.
static std::string Dump(const Json& j) { return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n"; }

std::string ToSummaryJson(const RunSummary& s) {
  Json j;
  j["format_version"] = kRunFormatVersion;
  j["status"] = s.status;
  j["world"] = s.world;
  j["plant"] = scenario::ToString(s.header.plant);
  j["sim_time_s"] = s.sim_time;
  j["real_time_factor"] = s.real_time_factor;
  j["settle_tolerance_m"] = kSettleToleranceM;
  Json edges = Json::array();
  for (const EdgeSummary& e : s.edges) edges.push_back(EdgeJson(e, !s.events.empty()));
  j["edges"] = edges;
  if (s.verdict) {
    j["verdict"] = {{"status", ToString(s.verdict->status)},
                    {"edges_converged", s.verdict->edges_converged},
                    {"edges", s.verdict->edges},
                    {"rule", kVerdictRule}};
    if (s.final_phase_from) {
      j["verdict"]["final_phase_from_s"] = *s.final_phase_from;
      j["verdict"]["phase_rule"] = kPhaseRule;
    }
  }
  if (!s.events.empty()) {
    Json events = Json::array(), phases = Json::array();
    for (const EventSummary& e : s.events) events.push_back(EventJson(e));
    for (const PhaseSummary& p : s.phases) phases.push_back(PhaseJson(p));
    j["events"] = events;
    j["phases"] = phases;
  }
  Json robots = Json::array();
  for (const RobotSummary& r : s.robots) robots.push_back(RobotSummaryJson(r));
  j["robots"] = robots;
  // Every metric of the table as an expectation would measure it (the worst value and whose it is; null:
  // nothing to measure it on; "never": a settle time that never came), so that a study can judge
  // statistics over its runs without deriving them again (sweeps' expect:).
  Json& metrics = j["metrics"] = Json::object();
  for (const ExpectationMeasure& m : ExpectationMeasures()) {
    const std::optional<Measured> v = m.measure_event ? m.measure_event(s, "") : m.measure(s);  // per-event ones: every event
    metrics[m.metric] = v ? Json{{"value", std::isfinite(v->value) ? Json(v->value) : Json("never")}, {"whose", v->whose}} : Json(nullptr);
  }
  if (const auto& c = s.controller) {
    j["controller"] = ControllerJson(*c);
    j["estimator"] = scenario::ToString(c->estimator);
    if (c->links) {
      Json links = Json::array();
      for (const LinkSummary& l : *c->links)
        links.push_back({{"from", l.from}, {"to", l.to}, {"sent", l.sent}, {"delivered", l.delivered},
                         {"dropped", l.dropped}, {"dropped_range", l.dropped_range}, {"late", l.late},
                         {"dropped_down", l.dropped_down}});
      j["links"] = links;
      j["rounds_per_period"] = c->rounds_per_period;
    }
  }
  ProximityJson(s.proximity, j);
  if (const auto& f = s.safety) {
    j["safety"] = {{"min_distance_m", f->min_distance},
                   {"gamma_per_s", f->gamma},
                   {"offset_m", f->offset},
                   {"horizon_m", f->horizon},
                   {"robot_ticks", f->ticks},
                   {"active_ticks", f->active_ticks},
                   {"active_fraction", f->ticks > 0 ? static_cast<double>(f->active_ticks) / static_cast<double>(f->ticks) : 0.0},
                   {"infeasible_ticks", f->infeasible_ticks},
                   {"mean_change_mps", f->mean_change},
                   {"max_change_mps", f->max_change},
                   {"stopped_robots", f->stopped_robots}};
  }
  return Dump(j);
}

std::string ToRunJson(const RunHeader& header) { return Dump(HeaderJson(header, "running")); }

std::string ToRunJson(const RunSummary& s, const RunJudgement& judgement) {
  const bool complete = s.status == "complete";
  const std::size_t n = s.robots.size();
  Json run = HeaderJson(s.header, s.status);
  if (!s.error.empty()) run["error"] = s.error;
  run["steps"] = s.steps;
  run["sim_time_s"] = s.sim_time;
  run["wall_time_s"] = s.timing.wall_time;
  run["real_time_factor"] = s.real_time_factor;
  run["setup_time_s"] = s.timing.setup_time;
  run["real_time_factor_end_to_end"] = s.real_time_factor_end_to_end;
  run["threads"] = s.timing.threads;
  run["peak_rss_bytes"] = s.peak_rss_bytes;
  run["peak_rss_per_robot_bytes"] = n ? s.peak_rss_bytes / static_cast<double>(n) : 0.0;
  Json& stages = run["stage_wall_time_s"] = Json::object();
  for (const auto& [name, seconds] : s.stage_wall_times) stages[name] = seconds;
  run["trace_rate_hz"] = s.trace_rate_hz;
  run["files"] = {{"trace", complete ? "trace.csv" : "trace.csv.partial"},
                  {"formation", s.formation ? (complete ? "formation.csv" : "formation.csv.partial") : ""},
                  {"summary", "summary.json"}};
  Json robots = Json::array();
  for (const RobotSummary& r : s.robots) robots.push_back(RobotRunJson(r));
  run["robots"] = robots;
  run["warnings"] = s.warnings;
  run["verdict"] = judgement.verdict.empty() ? Json(nullptr) : Json(judgement.verdict);
  // What the expectations on contacts and distances judge (collisions_max, min_separation_m, min_clearance_m).
  run["safety"] = {{"contact_source", s.proximity.source},
                   {"contact_events", s.proximity.robot_robot.events + s.proximity.robot_obstacle.events},
                   {"robot_robot_events", s.proximity.robot_robot.events},
                   {"robot_obstacle_events", s.proximity.robot_obstacle.events},
                   {"min_separation_m", Nullable(s.proximity.min_separation)},
                   {"min_clearance_m", Nullable(s.proximity.min_clearance)},
                   {"safety_layer", s.safety.has_value()},
                   {"safety_infeasible_ticks", s.safety ? s.safety->infeasible_ticks : 0}};
  Json expectations = Json::array();
  for (const ExpectationResult& e : judgement.expectations) expectations.push_back(ExpectationJson(e));
  run["expectations"] = expectations;
  return Dump(run);
}

}  // namespace formsim::runner
