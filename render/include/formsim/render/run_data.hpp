// The run directory (docs/run-directory.md) read into plain data: the scene and per-tick samples.
// The same TickSample type is what a live simulation hands to the render pipeline, so rendering during
// a run and re-rendering from its directory make the same frames.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace formsim::render {

inline constexpr int kRunFormatVersion = 1;

// One visual of a robot, in the robot frame (scene.json → robots[].visuals[]).
struct SceneVisual {
  enum class Type { kBox, kCylinder, kSphere, kPolygon };
  std::string role = "other";           // chassis, wheel, caster, other
  Type type = Type::kBox;
  std::array<double, 3> size{};         // box full size [m]
  double radius = 0.0;                  // cylinder / sphere [m]
  double length = 0.0;                  // cylinder length along its local z [m]
  std::vector<std::array<double, 2>> points;  // polygon footprint (local xy) [m]
  double z_min = 0.0, z_max = 0.0;      // polygon extrusion [m]
  std::array<double, 6> pose{};         // x y z [m], roll pitch yaw [rad] in the robot frame
};

struct SceneRobot {
  int id = 0;
  std::string name;
  std::array<double, 3> color{0.5, 0.5, 0.5};  // RGB in [0, 1]
  std::vector<SceneVisual> visuals;
};

// A reference path (scene.json -> paths[]): a circle, or a polyline through `points` (closed: its last
// point joins its first). `robot` is the robot whose path it is, -1 for the team's base path.
struct ScenePath {
  enum class Kind { kCircle, kPolyline };
  int robot = 0;
  std::array<double, 2> center{};  // circle centre [m]
  double radius = 0.0;             // circle radius [m]
  Kind kind = Kind::kCircle;
  std::vector<std::array<double, 2>> points;  // polyline vertices [m]
  bool closed = false;                        // polyline: a closed loop
};

// One shape of a static obstacle (scene.json -> obstacles[].shapes[]): its footprint in the world frame.
struct SceneObstacleShape {
  std::string kind;                           // box, cylinder, wall, polygon
  bool is_circle = false;                     // a cylinder: `center` and `radius`
  std::array<double, 2> center{};             // [m]
  double radius = 0.0;                        // [m]
  std::vector<std::array<double, 2>> points;  // the other kinds: a convex polygon, counter-clockwise [m]
  double height = 0.0;                        // [m]
};
struct SceneObstacle {
  std::string name;
  std::vector<SceneObstacleShape> shapes;
};

struct SceneEdge {
  int i = 0, j = 0;
  double desired_m = 0.0;  // s^R_ij [m]
};

// An event of the world's schedule (scene.json -> events[], docs/events.md): marked in plots and frames.
struct SceneEvent {
  double t = 0.0;      // when it is applied [s]
  std::string label;   // its name, or its action and robot(s)
  std::string action;  // motor_off, sensor_on, link_down, formation, ...
  int robot = -1;      // the robot it is about, or -1
  bool fault = true;   // false: a formation change
};

struct Scene {
  std::vector<SceneRobot> robots;  // in id order: robots[k].id == k
  std::vector<ScenePath> paths;
  std::vector<SceneObstacle> obstacles;
  std::vector<SceneEdge> edges;
  std::vector<SceneEvent> events;  // in the order applied
  std::array<double, 2> bounds_min{-1, -1}, bounds_max{1, 1};  // [m]
};

inline constexpr double kNotAvailable = std::numeric_limits<double>::quiet_NaN();

// One robot at one recorded tick (a trace.csv row). NaN means "not available" (an empty cell).
struct RobotSample {
  double x = 0.0, y = 0.0, yaw = 0.0;  // ground truth [m, m, rad]
  double est_x = kNotAvailable, est_y = kNotAvailable, est_yaw = kNotAvailable;  // estimate
  double x_e = kNotAvailable, y_e = kNotAvailable, alpha_e = kNotAvailable;      // path errors
  int ctrl_iter = -1;  // controller iterations (exchange rounds) of the latest control step; -1 when not available
  // Covariance of the estimate's position (est_cov_xx, est_cov_xy, est_cov_yy) [m^2].
  double est_cov_xx = kNotAvailable, est_cov_xy = kNotAvailable, est_cov_yy = kNotAvailable;
  double msgs_sent = kNotAvailable;  // messages its controller has handed to the exchange since the start
  unsigned faults = 0;  // the faults in force (trace.csv `faults`, a bit each: docs/run-directory.md); 0 when absent
};

// One formation edge at one recorded tick (a formation.csv row).
struct EdgeSample {
  double s_ij = kNotAvailable;     // [m]
  double desired = kNotAvailable;  // [m]
  double error = kNotAvailable;    // [m]
};

struct TickSample {
  std::int64_t tick = 0;
  double t = 0.0;                    // [s]
  std::vector<RobotSample> robots;   // indexed by robot id, size == scene robots
  std::vector<EdgeSample> edges;     // indexed by edge, size == scene edges
};

struct RunInfo {
  int format_version = 0;
  std::string status;  // complete / interrupted / failed
  double dt_s = 0.0;
  std::string world_file;
};

struct RunData {
  std::string dir;
  RunInfo info;
  Scene scene;
  std::vector<TickSample> samples;  // ascending tick
};

// Parses scene.json text; `file` names it in errors. Throws InputError.
Scene ParseScene(const std::string& text, const std::string& file);

// Parses trace.csv text into ascending per-tick samples of `scene`'s robots (edges left unavailable);
// `file` names it in errors. Throws InputError naming the file and line. `growing`: the text of a file
// still being written (a .partial of a run whose run.json says "running"), whose end may be cut anywhere:
// an unterminated last line and a last tick without every robot's row are left out.
std::vector<TickSample> ParseTrace(std::string_view text, const std::string& file, const Scene& scene,
                                   bool growing = false);

// Parses formation.csv text into the edge samples of `samples` (from ParseTrace: every tick must be
// there, every edge index within the scene's edges). Throws InputError naming the file and line.
// `growing`: as for ParseTrace; rows beyond the last tick of `samples` are left out too.
void ParseFormation(std::string_view text, const std::string& file, std::vector<TickSample>& samples,
                    bool growing = false);

// Reads and checks DIR/run.json only (format_version, status). Throws InputError naming the file.
RunInfo ReadRunInfo(const std::string& dir);

// Reads DIR/run.json, scene.json, trace.csv and formation.csv (a `.partial` file of an interrupted
// run is accepted with a warning). Throws InputError naming the file and line on any problem:
// a missing directory or file, another format_version, a malformed row.
RunData LoadRunDirectory(const std::string& dir);

}  // namespace formsim::render
