// A run's outcome as plain data before it is text (OSQP's info struct, MuJoCo's mjData: the values first,
// printing last). Summarize() fills a RunSummary from a simulation that has finished; Judge() checks the
// world's `expect:` over its fields through one table of metrics (ExpectationMeasures()); ToSummaryJson()
// and ToRunJson() print the two files of the run directory (docs/run-directory.md) from the same fields.
// runner::Run returns both structs (RunResult), the CLI takes its exit code from the judgement and the
// Python package converts them once; nothing is read back from the files.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "formsim/control/figures.hpp"
#include "formsim/runner/metrics.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::runner {

class Simulation;

// Format version of the run directory (docs/run-directory.md).
inline constexpr int kRunFormatVersion = 1;

struct RunTiming {
  double wall_time = 0.0;   // of the stepping loop [s]
  double setup_time = 0.0;  // loading and checking the world and building the simulation [s]
  int threads = 1;          // of the per-robot stages
};

// What run.json says from the start of a run ("running"), before anything has stepped.
struct RunHeader {
  std::string formsim_version;
  std::string world_file;
  std::string world_hash;  // FNV-1a 64 of world.yaml (the resolved document when overridden), hex
  struct Override {
    std::string key, value, from;  // `from`: "FILE:LINE:COL" of the override, or the flag
  };
  std::string base_world;           // only when overrides changed the world
  std::vector<Override> overrides;  // in the order applied
  std::uint64_t seed = 0;
  scenario::Plant plant = scenario::Plant::kBullet;
  double dt = 0.0;  // [s]
  std::string controller_type;
  bool centralized = false;
};

// One formation edge: its error |s_ij - s^R_ij| over the run and its verdict. With events, the final window
// starts no earlier than the run's last phase (RunSummary::final_phase_from).
struct EdgeSummary {
  std::string i, j;       // robot names
  double desired = 0.0;   // s^R_ij [m] (with events: the one in force at the end, or when it was removed)
  SeriesStats error;      // [m], over kFinalWindowS with kSettleToleranceM
  double max_run = 0.0;   // largest |error| over the whole run [m]
  Verdict verdict = Verdict::kNotConverged;
  Trend trend;            // mean |error| over the last window and the one before
  // Worlds with events: an edge a formation change added or removed (a removed one is not judged: its
  // window figures are of its last 10 s in force, and it counts in neither the verdict nor the window metrics).
  bool active = true;                 // in the formation at the end of the run
  std::optional<double> added_at;     // [s], an edge an event added
  std::optional<double> removed_at;   // [s], the last time an event removed it (when not active at the end)
};

// How the formation recovered from one event (worlds with formation edges). The formation error is e(t) =
// max over the edges in force of |s_ij - s^R_ij|; the event's phase runs from its tick to the next event at a
// later tick (or the end of the run).
struct EventRecovery {
  double error_before = 0.0;  // max e over the kRecoveryBeforeS before the event [m]
  double peak = 0.0;          // max e over its phase [m]
  // From the event until e stays below kSettleToleranceM for the rest of the phase, the stretch at least
  // kMinSettledHoldS long (0 when e never reached the tolerance in the phase) [s]; none: it did not settle.
  std::optional<double> settle_time;
  double rms_window = 0.0;    // RMS of e over the first kRecoveryWindowS of the phase (or all of it) [m]
  double window = 0.0;        // that window's length [s]
  double phase_end = 0.0;     // [s]
};

// One event of the world.
struct EventSummary {
  std::size_t index = 0;  // in the world's `events` list
  std::string name;       // the world's, or empty
  std::string label;      // its name, or its action and robot(s)
  std::string action;     // the world-file key: motor_off, sensor_on, link_down, formation, ...
  std::string robot;      // the robot it is about (empty: the radio's links, the formation)
  bool fault = true;      // a fault (not announced) or a formation change (told to the controllers)
  double at = 0.0;        // [s] as given
  bool applied = false;   // false: after the end of the run
  double t = 0.0;         // [s] when applied (its tick's time)
  long long tick = 0;
  std::optional<EventRecovery> recovery;  // applied, in a world with formation edges
};

// A stretch of the run between events (phase 0 from the start to the first event).
struct PhaseSummary {
  double from = 0.0, to = 0.0;           // [s]
  std::vector<std::size_t> events;       // the events applied at its start (indices into RunSummary::events)
  std::size_t edges = 0;                 // formation edges in force
  Verdict verdict = Verdict::kNotConverged;  // of e(t) over its last kFinalWindowS (or all of it)
  double max_last = 0.0;                 // max e over that window [m]
  double peak = 0.0;                     // max e over the phase [m]
  std::optional<double> settled_at;      // [s] when e came below the tolerance for the rest of the phase
};

// The run's verdict: the worst edge's, with how many converged (formation worlds with edges).
struct VerdictSummary {
  Verdict status = Verdict::kConverged;
  std::size_t edges_converged = 0, edges = 0;
};

struct WheelSummary {
  std::string joint;
  std::string side;  // "left" | "right"
  double radius = 0.0;  // [m]
};

// Pose fixes of one robot: its sensors' counters and its estimator's.
struct PoseFixSummary {
  long long measured = 0, delivered = 0, skipped_outage = 0;  // sensors
  long long applied = 0, applied_delayed = 0, rejected = 0;   // estimator
};

// The physics health check's limits of one robot and the largest fraction of each the run reached.
struct HealthSummary {
  double speed_limit = 0.0, height_limit = 0.0, acceleration_limit = 0.0, yaw_rate_limit = 0.0;  // [m/s, m, m/s^2, rad/s]
  double speed_peak = 0.0, height_peak = 0.0, acceleration_peak = 0.0, yaw_rate_peak = 0.0;      // fractions of the limits
};

// Path-tracking errors of one robot from ground truth: x_e [m], y_e [m], alpha_e [rad] (eq. 3).
enum TrackingComponent : std::size_t { kXe = 0, kYe = 1, kAlphaE = 2 };

struct RobotSummary {
  std::string name, urdf;
  // The drive as loaded
  std::vector<WheelSummary> wheels;
  double wheel_radius = 0.0, track = 0.0, max_torque = 0.0, max_speed = 0.0;  // [m, m, N m, rad/s]
  // Tracking (formation worlds): indexed by TrackingComponent; settle_time is not reported
  std::optional<std::array<SeriesStats, 3>> tracking;
  std::optional<double> estimation_error_rms;  // |belief - truth| position, whole run [m] (with estimators)
  std::optional<PoseFixSummary> pose_fixes;    // robots with sensors
  long long saturated_ticks = 0;  // ticks whose wheel command was scaled down at the speed limit
  double slip_rms = 0.0, slip_max_abs = 0.0;  // drive wheels after the first second, record ticks
  double max_tilt = 0.0;          // [rad]
  bool tipped = false;
  std::optional<double> tipped_at;  // [s], when tipped
  long long stalled_steps = 0;      // physics steps with a stalled drive motor (sim/health.hpp)
  // Local QP solves made feasible by dropping rate limits (its controller's `qp_relaxed` figure: nash_dmpc
  // with controller.constraints), when the controller reports it.
  std::optional<double> qp_relaxed;
  // Proximity (every run, proximity.hpp): smallest footprint distances over the run and contact events.
  std::optional<double> min_separation;     // to the nearest robot [m]; none when alone
  std::string nearest_robot;
  std::optional<double> min_clearance;      // to the nearest obstacle [m]; none without obstacles
  std::string nearest_obstacle;
  long long contact_events = 0;             // of the pairs it is in
  std::optional<HealthSummary> health;  // physical plants
};

struct LinkSummary {
  std::string from, to;  // robot names
  // dropped: by loss, range and a link that is down (events); dropped_range and dropped_down: of those.
  long long sent = 0, delivered = 0, dropped = 0, dropped_range = 0, late = 0, dropped_down = 0;
};

// Counted by the meter every controller is wrapped in (controllers.hpp: ControllerMeter).
struct MeterSummary {
  long long messages_sent = 0;
  double time_per_step_us = 0.0, time_per_step_mean_us = 0.0;  // median and mean [us]; machine-dependent
};

struct ControllerSummary {
  std::string type;
  bool centralized = false;
  long long steps = 0;  // control steps ended
  double iterations_mean = 0.0;
  long long iterations_max = 0, not_converged_steps = 0;
  std::optional<MeterSummary> meter;
  control::Figures figures;  // its own, made over the team (control::AggregateOverTeam)
  scenario::EstimatorKind estimator = scenario::EstimatorKind::kEkf;  // the world's estimator
  // With comms: the simulated radio's links and rounds per control period
  std::optional<std::vector<LinkSummary>> links;
  int rounds_per_period = 0;
};

// One pair of bodies that touched or came within kNearPairM (proximity.hpp).
struct PairSummary {
  std::string kind;  // "robot_robot" | "robot_obstacle"
  std::string a, b;  // robot names; for robot_obstacle b is the obstacle's name
  std::optional<double> min_distance, min_distance_at;  // [m], [s]; when it came within kNearPairM
  long long events = 0;
  std::optional<double> first_contact;  // [s]
  double contact_time = 0.0;            // [s]
  double max_impulse = 0.0;             // [N s] in one step (manifolds)
};

struct ContactTotals {
  long long events = 0, pairs = 0;      // contact events; pairs that touched
  std::optional<double> first_contact;  // [s]
  double contact_time = 0.0;            // summed over pairs [s]
};

// Contacts and clearances of the run (every run, every controller).
struct ProximitySummary {
  std::string source;  // "bullet_manifolds" | "footprint_overlap" (a plant without contacts)
  std::size_t obstacles = 0;
  ContactTotals robot_robot, robot_obstacle;
  std::optional<double> min_separation, min_separation_at;  // the smallest over robot pairs [m], [s]
  std::string min_separation_pair;                           // "r1-r2"
  std::optional<double> min_clearance, min_clearance_at;    // the smallest robot-obstacle distance
  std::string min_clearance_robot, min_clearance_obstacle;
  std::vector<PairSummary> pairs;  // sorted: robot pairs, then robot-obstacle pairs
};

// The safety layer's figures (safety:), over every robot and physics tick.
struct SafetySummary {
  double min_distance = 0.0, gamma = 0.0, offset = 0.0, horizon = 0.0;  // its parameters [m], [1/s], [m], [m]
  long long ticks = 0;             // robot-ticks filtered
  long long active_ticks = 0;      // robot-ticks the filter changed the command
  long long infeasible_ticks = 0;  // robot-ticks stopped on an infeasible QP
  double mean_change = 0.0;        // ||u - u_nom|| over the active ticks [m/s]
  double max_change = 0.0;         // [m/s]
  std::vector<std::string> stopped_robots;  // robots that were stopped on an infeasible QP at least once
};

struct RunSummary {
  RunHeader header;
  std::string status;  // "complete" | "interrupted" | "failed"
  std::string error;   // why it failed (the physics health check's message), else empty
  std::string world;   // the world's name
  long long steps = 0;
  double sim_time = 0.0;  // [s]
  RunTiming timing;
  double real_time_factor = 0.0;             // of the stepping loop
  double real_time_factor_end_to_end = 0.0;  // sim time over set-up + loop
  double peak_rss_bytes = 0.0;               // of the process when summarized
  std::vector<std::pair<std::string, double>> stage_wall_times;  // [s] by stage of Simulation::Step, in order
  double trace_rate_hz = 0.0;
  bool formation = false;  // a formation world (formation.csv, tracking errors)
  std::vector<EdgeSummary> edges;
  std::optional<VerdictSummary> verdict;  // worlds with formation edges
  std::vector<RobotSummary> robots;
  std::optional<ControllerSummary> controller;  // formation controllers (not scripted commands)
  ProximitySummary proximity;
  std::optional<SafetySummary> safety;  // worlds with safety:
  std::vector<std::string> warnings;
  // Worlds with events (empty otherwise): each event with its recovery, the phases between them, and where the
  // final window of the edges and the verdict starts (the last phase at least kMinSettledHoldS long).
  std::vector<EventSummary> events;
  std::vector<PhaseSummary> phases;
  std::optional<double> final_phase_from;  // [s]
};

// Recovery figures: the window before an event [s], and the window after it the RMS is taken over [s] (as the
// final window of the run's metrics).
inline constexpr double kRecoveryBeforeS = 1.0;
inline constexpr double kRecoveryWindowS = kFinalWindowS;

// What run.json says while the run is going.
RunHeader DescribeRun(const Simulation& sim);
// The outcome of `sim` after Finish(): `status` "complete", "interrupted" or "failed" (then sim.failure()
// is the error). Reads the process's peak memory (getrusage) now.
RunSummary Summarize(const Simulation& sim, const std::string& status, const RunTiming& timing,
                     std::vector<std::string> warnings);

// One expectation judged.
struct ExpectationResult {
  std::string metric;
  std::string event;                  // per-event metrics: the event named, or empty (every event)
  double limit = 0.0;                 // numeric metrics: the bound, in the metric's unit
  bool lower_bound = false;           // the limit is a lower bound (min_separation_m, min_clearance_m)
  std::string required;               // "verdict": the verdict required
  std::optional<double> measured;     // numeric metrics: the worst value (+inf: never settles); nullopt: nothing to measure
  std::string measured_verdict;       // "verdict": the run's ("none" without formation edges)
  std::string worst;                  // whose the worst value is: "edge r1-r2", "robot r1", "controller"
  bool passed = false;
  // The line `formsim run` prints for a violated one, with the expectation's place in the world or its
  // flag: "worlds/x.yaml:50:3: expect: formation_rms_max <= 0.01 m: edge r1-r2 measured 0.0123 m".
  std::string message;
};

// The run's verdict and the world's expectations judged, in the order given.
struct RunJudgement {
  std::string verdict;  // "converged" | "not_converged" | "diverging"; empty without formation edges
  std::vector<ExpectationResult> expectations;
  // The messages of the violated expectations, in order (the CLI exits 3 when there is one).
  std::vector<std::string> Failures() const;
  bool Passed() const;
};

RunJudgement Judge(const RunSummary& summary, std::span<const scenario::Expectation> expect);

// The metric table: how each numeric expectation metric of scenario::ExpectationMetrics() (names, units,
// meanings) is measured on a RunSummary - the worst value over what it ranges over and whose it is, or
// nullopt when the run has nothing to measure it on (no formation, no estimator). "verdict" is judged
// apart. A new metric is a row here next to its row in scenario::ExpectationMetrics() (which the world
// file's parser knows); tests/unit/runner/test_run_summary.cpp fails when the two tables differ.
struct Measured {
  double value = 0.0;
  std::string whose;
};
struct ExpectationMeasure {
  const char* metric;
  std::function<std::optional<Measured>(const RunSummary&)> measure;
  // The per-event metrics (recovery_time_max, ...) instead: over the event named (every event when empty).
  std::function<std::optional<Measured>(const RunSummary&, const std::string& event)> measure_event = nullptr;
};
std::span<const ExpectationMeasure> ExpectationMeasures();
// The row of `metric`, or nullptr.
const ExpectationMeasure* FindExpectationMeasure(const std::string& metric);

// summary.json and run.json (docs/run-directory.md) as written, with a final newline.
std::string ToSummaryJson(const RunSummary& summary);
std::string ToRunJson(const RunSummary& summary, const RunJudgement& judgement);
// run.json while the run is going: the header, "status": "running".
std::string ToRunJson(const RunHeader& header);

}  // namespace formsim::runner
