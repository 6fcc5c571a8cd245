// Scenario: a world file, validated once, as immutable plain data. Every key, its unit and its default
// are documented in worlds/README.md. Nothing here knows Bullet: the runner maps these definitions onto
// the simulator's settings.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <filesystem>
#include <string>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/core/types.hpp"
#include "formsim/geom/obstacle.hpp"
#include "formsim/path/path.hpp"
#include "formsim/scenario/choice.hpp"
#include "formsim/scenario/events.hpp"

namespace formsim::scenario {

// The world's choices, as values: each enum with the names the world file spells it by (one table, read by
// the parser, ToString and the docs' tests). Past the parser nothing compares strings.

enum class Plant { kBullet, kUnicycle };                       // physics | the paper's ideal model (eq. 1)
enum class EstimatorKind { kEkf, kGroundTruth };
enum class VirtualVehicle { kPathFollowing, kTrajectory };     // the robot's projection | moving on time
enum class PredictionTail { kHold, kZero };                    // the DMPC's inputs beyond M
enum class ArcProgressModel { kAuto, kOmega, kSpeed };         // auto: omega on circles, speed elsewhere
enum class PhysicsSolver { kMlcpDantzig, kPgs };
enum class CameraChoice { kAuto, kFit, kFollow };

inline constexpr std::array<Choice<Plant>, 2> kPlantNames{{{Plant::kBullet, "bullet"}, {Plant::kUnicycle, "unicycle"}}};
inline constexpr std::array<Choice<EstimatorKind>, 2> kEstimatorNames{
    {{EstimatorKind::kEkf, "ekf"}, {EstimatorKind::kGroundTruth, "ground_truth"}}};
inline constexpr std::array<Choice<VirtualVehicle>, 2> kVirtualVehicleNames{
    {{VirtualVehicle::kPathFollowing, "path_following"}, {VirtualVehicle::kTrajectory, "trajectory"}}};
inline constexpr std::array<Choice<PredictionTail>, 2> kTailNames{{{PredictionTail::kHold, "hold"}, {PredictionTail::kZero, "zero"}}};
inline constexpr std::array<Choice<ArcProgressModel>, 3> kArcProgressNames{
    {{ArcProgressModel::kAuto, "auto"}, {ArcProgressModel::kOmega, "omega"}, {ArcProgressModel::kSpeed, "speed"}}};
inline constexpr std::array<Choice<PhysicsSolver>, 2> kSolverNames{
    {{PhysicsSolver::kMlcpDantzig, "mlcp_dantzig"}, {PhysicsSolver::kPgs, "pgs"}}};
inline constexpr std::array<Choice<CameraChoice>, 3> kCameraNames{
    {{CameraChoice::kAuto, "auto"}, {CameraChoice::kFit, "fit"}, {CameraChoice::kFollow, "follow"}}};

// An obstacle's `kind` (obstacles.cpp; geom::ShapeKind).
inline constexpr std::array<Choice<geom::ShapeKind>, 4> kObstacleKindNames{{{geom::ShapeKind::kBox, "box"},
                                                                            {geom::ShapeKind::kCylinder, "cylinder"},
                                                                            {geom::ShapeKind::kWall, "wall"},
                                                                            {geom::ShapeKind::kPolygon, "polygon"}}};

inline const char* ToString(Plant v) { return NameOf(v, kPlantNames); }
inline const char* ToString(EstimatorKind v) { return NameOf(v, kEstimatorNames); }
inline const char* ToString(VirtualVehicle v) { return NameOf(v, kVirtualVehicleNames); }
inline const char* ToString(PredictionTail v) { return NameOf(v, kTailNames); }
inline const char* ToString(ArcProgressModel v) { return NameOf(v, kArcProgressNames); }
inline const char* ToString(PhysicsSolver v) { return NameOf(v, kSolverNames); }
inline const char* ToString(CameraChoice v) { return NameOf(v, kCameraNames); }

// One change to a world before it is validated: the value (YAML text) at a dotted key path such as
// `comms.loss`, `robots[1].start.yaw` or `seed` (the grammar of `--set` and of a world file's `set:`).
// Problems with it, and schema errors in what it sets, are reported at `where` (the flag or the `set:`
// entry), not in the base world.
struct Override {
  std::string key;
  std::string value;
  SourceLocation where;
};

struct PhysicsSpec {
  double dt = 1.0 / 240.0;                        // [s]
  std::array<double, 3> gravity{0.0, 0.0, -9.81};  // [m/s^2]
  PhysicsSolver solver = PhysicsSolver::kMlcpDantzig;
  int solver_iterations = 10;
  double global_cfm = 1e-6;
  double erp = 0.2;
  double contact_breaking_threshold = 0.02;       // [m]
  bool warm_starting = true;
  double max_joint_speed = 1000.0;                // [rad/s]
  bool sphere_wheels = true;
  double tip_angle = 1.0471975511965976;          // [rad]
};

struct SurfaceSpec {
  double lateral = 1.0;    // Coulomb friction coefficient
  double rolling = 0.0;    // [m]
  double spinning = 0.0;   // [m]
  double restitution = 0.0;
};

// Some of a surface's coefficients, for per-link overrides (unset = the link's group value).
struct SurfaceOverrideSpec {
  std::optional<double> lateral, rolling, spinning, restitution;
};

struct GroundSpec {
  SurfaceSpec surface{1.0, 0.0, 0.0, 0.0};
  double contact_stiffness = 0.0;  // [N/m], 0 = rigid
  double contact_damping = 0.0;    // [N*s/m]
};

// One piece of a scripted command, held from the previous segment's end until `until` [s].
struct ScriptSegment {
  double until = 0.0;  // [s]
  double a = 0.0;      // twist: v [m/s]; wheel_speeds: left side [rad/s]
  double b = 0.0;      // twist: omega [rad/s]; wheel_speeds: right side [rad/s]
};

struct Script {
  enum class Kind { kNone, kTwist, kWheelSpeeds } kind = Kind::kNone;
  std::vector<ScriptSegment> segments;  // increasing `until`; after the last one the robot stops
};

// A square weight matrix [row-major], given in the world file as a number (times identity), a list
// (diagonal) or a list of lists.
struct MatrixSpec {
  int n = 0;
  std::vector<double> values;  // n * n, row-major
  double operator()(int r, int c) const { return values[static_cast<std::size_t>(r * n + c)]; }
};

// The formation: the team's base path, each robot's path a parallel of it at an offset, the reference speed
// along it, and the graph of desired separations (docs/paths.md, worlds/README.md "formation").
struct FormationEdge {
  int i = 0, j = 0;             // robot ids
  double separation = 0.0;      // s^R_ij: desired sigma_i - sigma_j, progress on the base path in the direction of travel [m]
  double weight = 1.0;          // w_ij of the coupling cost (also used for w_ji)
  SourceLocation location;      // the edge's entry in the world file
};

// The base path as the world file gives it (`formation.path`, or the paper's circle of `center` and
// `base_radius`). `base` is the path built from it.
struct PathSpec {
  path::Kind kind = path::Kind::kCircle;
  std::array<double, 2> center{0.0, 0.0};  // circle, arc [m]
  double radius = 1.0;                     // circle, arc [m]
  bool clockwise = false;                  // circle
  std::array<double, 2> start{0.0, 0.0};   // line [m]
  double heading = 0.0;                    // line [rad]
  double length = 0.0;                     // line [m]
  double start_angle = 0.0, sweep = 0.0;   // arc [rad]
  path::WaypointsSpec waypoints;           // waypoints
  SourceLocation location;                 // the 'path' map (or the formation's)
};

struct FormationSpec {
  bool enabled = false;
  PathSpec path;                              // the base path Gamma
  std::shared_ptr<const path::Path> base;     // built from `path`
  bool paper_circle = false;                  // given as the paper's circle: center, base_radius, omega_r
  std::array<double, 2> center{0.0, 0.0};     // the paper's circle: its centre [m]
  double omega_r = 0.0;                       // the paper's circle: reference yaw rate [rad/s], sign = direction; else 0
  double base_radius = 1.0;                   // the paper's circle: R [m]
  double speed = 0.0;                         // v_r along the base path [m/s] (|omega_r| R on the paper's circle)
  double deceleration = 0.25;                 // open paths: how the reference comes to rest at the end [m/s^2]
  VirtualVehicle virtual_vehicle = VirtualVehicle::kPathFollowing;
  std::vector<FormationEdge> edges;
  SourceLocation location;                 // the 'formation' section
  SourceLocation speed_location;           // its 'speed' (or 'omega_r') key
};

// Input limits inside every robot's local MPC problem (issue 11; worlds/README.md, controller.constraints).
// Absent keys: no such limit.
struct ConstraintsSpec {
  bool enabled = false;                             // the section is present
  std::optional<std::array<double, 2>> v;           // [min, max] forward speed [m/s]
  std::optional<std::array<double, 2>> omega;       // [min, max] yaw rate [rad/s]
  std::optional<double> min_forward_speed;          // v >= this [m/s]
  bool wheels = false;                              // |v +- omega track/2| <= r * max wheel speed (robot's drive)
  std::optional<double> wheel_speed_max;            // [rad/s], overrides the drive's max wheel speed
  std::optional<double> accel_v;                    // |v_k - v_{k-1}| <= accel_v T [m/s^2]
  std::optional<double> accel_omega;                // [rad/s^2]
  SourceLocation location;
};

// The formation controller: its type (docs/controllers.md) and, for the Nash DMPC and the centralized MPC,
// the paper's parameters (eq. 8-19, Algorithm 1).
struct ControllerSpec {
  bool enabled = false;
  std::string type = "nash_dmpc";  // nash_dmpc | centralized_mpc | leader_follower | consensus | plugin | python
  std::string library;             // plugin: the shared library's path (resolved against the world's folder)
  std::string python_class;        // python: "module:Class" (formsim's Python package imports it)
  std::map<std::string, double> params;  // controller-specific parameters (`params:`), by name
  std::map<std::string, SourceLocation> params_locations;
  SourceLocation type_location, library_location, params_location, class_location;
  double period = 0.15;         // T [s]
  int prediction_horizon = 3;   // P
  int control_horizon = 1;      // M
  MatrixSpec q{3, {1, 0, 0, 0, 1, 0, 0, 0, 1}};  // Q_i (3 x 3), default for every robot
  MatrixSpec s{2, {1, 0, 0, 1}};                 // S_i (2 x 2)
  PredictionTail tail = PredictionTail::kHold;
  ArcProgressModel arc_progress = ArcProgressModel::kAuto;  // auto: omega (the paper) on circles, speed on any other path
  double eps = 1e-6;                   // Nash iteration tolerance on max_i ||u_i^{p+1} - u_i^p||
  int max_iter = 100;
  ConstraintsSpec constraints;
};

// Sensors of every robot (defaults: a lab setup - 4096-count wheel encoders, a MEMS gyro, 10 Hz motion
// capture over Wi-Fi). See worlds/README.md for each key.
struct SensorSpec {
  double odometry_rate = 0.0;            // [Hz], 0 = every physics tick
  int encoder_ticks_per_rev = 4096;
  double encoder_noise_ticks = 0.0;      // [counts]
  bool gyro = true;
  double gyro_noise_density = 3.0e-4;    // [rad/s/sqrt(Hz)]
  double gyro_bias_walk = 2.0e-5;        // [rad/s/sqrt(s)]
  double gyro_initial_bias = 0.0;        // [rad/s]
  double gyro_initial_bias_std = 2.0e-3; // [rad/s]
  bool fixes = true;
  double fix_rate = 10.0;                // [Hz]
  double fix_position_noise = 0.003;     // [m]
  bool fix_heading = true;
  double fix_heading_noise = 0.005;      // [rad]
  double fix_latency = 0.025;            // [s]
  std::vector<std::array<double, 2>> fix_outages;  // [start, end) [s]
  double wheel_slip_var_per_m = 1.0e-4;  // the EKF's odometry slip noise [m^2/m]
};

struct CommsSpec {
  bool enabled = false;  // false: the Nash rounds run in process (the paper's ideal exchange)
  double latency = 0.0;  // [s]
  double loss = 0.0;     // probability a message is lost
  double range = 0.0;    // [m], 0 = unlimited
  double command_deadline = 0.03;  // [s] after the control tick by which the command must take effect
};

struct RobotSpec {
  std::string name;
  std::string urdf;                 // resolved path
  Pose2 start;                      // robot frame on the ground [m, m, rad]
  std::optional<std::array<double, 3>> color;  // RGB in [0, 1] for renderers
  std::vector<std::string> left_wheels, right_wheels;
  std::optional<double> wheel_radius, track;   // [m]
  std::optional<double> max_torque;            // [N*m]
  std::optional<double> max_speed;             // [rad/s]
  double motor_lag = 0.0;                      // [s]
  double motor_max_acceleration = 0.0;         // [rad/s^2], 0 = none
  SurfaceSpec wheel_surface{1.0, 0.0, 0.0, 0.0};
  SurfaceSpec caster_surface{0.01, 0.0, 0.0, 0.0};
  SurfaceSpec body_surface{0.5, 0.0, 0.0, 0.0};
  std::map<std::string, SurfaceOverrideSpec> link_surfaces;
  Script script;
  double offset = 0.0;               // d_i: its path is the base path's parallel this far to the left [m] (formation worlds)
  double path_radius = 0.0;          // the paper's circles: R_i of its circle [m] (0: given by its offset)
  double phase = 0.0;                // the paper's circles: initial phase of its virtual vehicle [rad] (trajectory)
  std::optional<double> reference_along;  // trajectory: its virtual vehicle's progress at t = 0 [m] (else its formation place)
  SourceLocation offset_location;    // its `offset` (or `path_radius`) key
  std::optional<MatrixSpec> q, s;    // per-robot Q_i, S_i overrides
  Pose2 estimate_bias;               // constant offset added to the estimate the controller sees (ablations)
  SourceLocation location;          // the robot's entry in the world file
  SourceLocation urdf_location;     // its `urdf` key
  SourceLocation wheels_location;   // its `wheels` key (or the entry)
  SourceLocation links_location;    // its `friction.links` key (or the entry)
};

// Rendering defaults for `formsim run --video` (flags override them). Unset = the renderer's default.
struct RenderSpec {
  std::optional<int> width, height;           // [px]
  std::optional<double> fps;                  // [frames/s]
  std::optional<double> trail;                // [s]
  std::optional<double> camera_width;         // [m]
  std::optional<std::array<double, 2>> camera_center;  // [m]
  std::optional<CameraChoice> camera;         // fit, follow (the team) or auto
};

// A threshold on one of a run's summary metrics (`expect:` in the world file, `--expect` on the command
// line); a run that violates one exits with code 3. The metrics and their units: ExpectationMetrics().
struct Expectation {
  std::string metric;   // e.g. "formation_rms_max"
  double limit = 0.0;   // upper bound, in the metric's unit (unused for "verdict")
  std::string verdict;  // metric "verdict": the verdict the run must reach ("converged" or "not_converged")
  std::string event;    // the per-event metrics (recovery_time_max, ...): the event's name; empty = every event
  SourceLocation location;
};

// One entry of `obstacles:`: a static body with one shape (geom::StaticBodyDef), and where it was given
// (worlds/README.md, "obstacles").
struct ObstacleSpec {
  geom::StaticBodyDef body;
  SourceLocation location;  // its entry in the world file
};

// `safety:` (worlds/README.md, "safety"; docs/obstacles.md): a CBF-QP filter over every robot's command
// (control::SafetyFilter), whatever the controller. Off unless given.
struct SafetySpec {
  bool enabled = false;
  double min_distance = 0.1;  // kept between footprints [m]
  double gamma = 2.0;         // barrier gain [1/s]
  double offset = 0.05;       // the steered point ahead of the axle [m]
  double horizon = 3.0;       // neighbours and obstacles farther (clearance) are left out [m]
  SourceLocation location;
};

struct OutputSpec {
  double trace_rate = 60.0;  // [Hz]; 0 = every physics step
};

struct Scenario {
  std::string file;          // world file path as given
  std::string text;          // its bytes (copied into the run directory, hashed into run.json)
  std::string name;
  std::uint64_t seed = 0;
  double duration = 0.0;     // [s]
  std::vector<std::string> model_paths;  // resolved
  PhysicsSpec physics;
  GroundSpec ground;
  std::vector<RobotSpec> robots;
  OutputSpec output;
  RenderSpec render;
  Plant plant = Plant::kBullet;
  FormationSpec formation;
  ControllerSpec controller;
  SensorSpec sensors;
  EstimatorKind estimator = EstimatorKind::kEkf;
  CommsSpec comms;
  std::vector<ObstacleSpec> obstacles;  // static bodies, in the order given
  SafetySpec safety;
  std::vector<Expectation> expect;
  // Things that happen during the run, in file order (events.hpp; the runner applies them in time order).
  std::vector<Event> events;
  // Every edge the formation ever has, by id (events.hpp, ActiveEdge): the world's edges first, in their
  // order, then those that formation changes add, as first given.
  std::vector<ActiveEdge> formation_edges;
  // Where sections were given, so that checks made after parsing (controller parameters, sensor
  // definitions) can name the place.
  SourceLocation controller_location, controller_q_location, controller_s_location, sensors_location, comms_location;
  std::vector<std::string> warnings;   // formatted "file:line:col: warning: ..." lines (ranges.cpp)
  // When the world was changed by overrides (`extends:`/`set:` files, --set, --seed): the world file the
  // values came from, and the overrides in the order applied. `text` then holds the resolved document.
  std::string base_file;
  std::vector<Override> overrides;
};

// The file whose keys (and line numbers) the scenario's values come from: the base world when it was
// resolved through `extends:`, else the world file itself.
inline const std::string& ValuesFile(const Scenario& sc) { return sc.base_file.empty() ? sc.file : sc.base_file; }

// A short name for event k of sc.events: its `name`, or its action and robot(s), e.g. "motor_off r3".
std::string EventLabel(const Scenario& sc, std::size_t k);

// The metrics an Expectation may name, each with its unit and meaning (worlds/README.md has the table).
struct ExpectationMetric {
  const char* name;
  const char* unit;
  const char* meaning;
  bool lower_bound = false;  // the limit is a lower bound (the measure must be >= it); else an upper bound
};
const std::vector<ExpectationMetric>& ExpectationMetrics();
// Parses "METRIC=VALUE" (the --expect flag) into an Expectation; throws InputError naming `where`.
Expectation ParseExpectation(const std::string& text, const SourceLocation& where);

// Parses "KEY=VALUE" (the --set flag; VALUE is YAML, e.g. `comms.loss=0.2`, `controller.constraints={wheels:
// true}`) into an Override; throws InputError naming `where` for a malformed key path or value.
Override ParseOverride(const std::string& text, const SourceLocation& where);

// An override's value written in folder `from` with its relative file paths (robots[N].urdf, team.urdf,
// controller.library, model_paths, also inside a mapping value) rewritten to mean the same from folder `to`:
// paths resolve from the file that wrote them. `formsim sweep` writes each run's world with it.
std::string RebaseOverridePaths(const std::string& key, const std::string& value, const std::filesystem::path& from,
                                const std::filesystem::path& to);

// Reads and validates a world file. Throws InputError listing every problem as file:line:col.
// A world file may instead be `{extends: BASE, set: {KEY: VALUE, ...}}` (BASE relative to it, its own
// relative paths resolving from BASE's folder); `overrides` are applied after the file's own `set:`.
Scenario LoadScenario(const std::string& path, const std::vector<Override>& overrides = {});
// The same from text (`path` names it in messages and anchors relative paths).
Scenario ParseScenario(const std::string& text, const std::string& path, const std::vector<Override>& overrides = {});

}  // namespace formsim::scenario
