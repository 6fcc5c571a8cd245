// The value types of the controller interface (control/robot_controller.hpp) as Python classes, and the
// path-error helpers a controller written in Python needs (control/error_state.hpp). Every object Python
// receives is its own copy: nothing points into the simulation.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "controller_adapter.hpp"
#include "formsim/control/error_state.hpp"
#include "formsim/control/reference.hpp"
#include "formsim/path/path.hpp"
#include "formsim/control/robot_controller.hpp"
#include "formsim/geom/convex.hpp"

namespace formsim::python {
namespace {

using control::Command;
using control::Message;

std::string Fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

void BindGeometry(py::module_& m) {
  py::class_<Pose2>(m, "Pose2", "A planar pose: x, y [m] and yaw [rad] (REP-103: x forward, yaw counter-clockwise).")
      .def(py::init([](double x, double y, double yaw) { return Pose2{x, y, yaw}; }), py::arg("x") = 0.0,
           py::arg("y") = 0.0, py::arg("yaw") = 0.0)
      .def_readwrite("x", &Pose2::x, "[m]")
      .def_readwrite("y", &Pose2::y, "[m]")
      .def_readwrite("yaw", &Pose2::yaw, "[rad]")
      .def("__iter__", [](const Pose2& p) { return py::iter(py::make_tuple(p.x, p.y, p.yaw)); })
      .def("__repr__", [](const Pose2& p) { return "Pose2(x=" + Fmt(p.x) + ", y=" + Fmt(p.y) + ", yaw=" + Fmt(p.yaw) + ")"; });
  py::class_<Twist2>(m, "Twist2", "A body twist: forward speed v [m/s] and yaw rate omega [rad/s].")
      .def(py::init([](double v, double w) { return Twist2{v, w}; }), py::arg("v") = 0.0, py::arg("omega") = 0.0)
      .def_readwrite("v", &Twist2::v, "[m/s]")
      .def_readwrite("omega", &Twist2::omega, "[rad/s]")
      .def("__repr__", [](const Twist2& t) { return "Twist2(v=" + Fmt(t.v) + ", omega=" + Fmt(t.omega) + ")"; });
}

// Paths (formsim/path/path.hpp): the base path, a robot's path (its parallel) and projections onto it.
void BindPaths(py::module_& m) {
  py::class_<path::Frame>(m, "Frame", "A path at one arc coordinate: x, y [m], heading [rad] (continuous, not wrapped), curvature [1/m] (positive left).")
      .def_readonly("x", &path::Frame::x)
      .def_readonly("y", &path::Frame::y)
      .def_readonly("heading", &path::Frame::heading)
      .def_readonly("curvature", &path::Frame::curvature)
      .def("__repr__", [](const path::Frame& f) {
        return "Frame(x=" + Fmt(f.x) + ", y=" + Fmt(f.y) + ", heading=" + Fmt(f.heading) + ", curvature=" + Fmt(f.curvature) + ")";
      });
  py::class_<path::Foot>(m, "Foot",
                         "Where a point projects onto a robot's path: sigma (progress on the base path [m]), arc (along this "
                         "path [m]), x, y, heading (the tangent, continuous) and curvature of this path there, its radius of "
                         "curvature, lateral (the point's signed distance from the path, left +), turn_radius (signed radius of "
                         "the parallel through the point) and param (pass it back as the next projection's hint).")
      .def_readonly("sigma", &path::Foot::sigma)
      .def_readonly("arc", &path::Foot::arc)
      .def_readonly("x", &path::Foot::x)
      .def_readonly("y", &path::Foot::y)
      .def_readonly("heading", &path::Foot::heading)
      .def_readonly("curvature", &path::Foot::curvature)
      .def_readonly("radius", &path::Foot::radius)
      .def_readonly("lateral", &path::Foot::lateral)
      .def_readonly("turn_radius", &path::Foot::turn_radius)
      .def_readonly("param", &path::Foot::param)
      .def("__repr__", [](const path::Foot& f) {
        return "Foot(sigma=" + Fmt(f.sigma) + ", lateral=" + Fmt(f.lateral) + ", heading=" + Fmt(f.heading) + ")";
      });
  py::class_<path::Path, std::shared_ptr<path::Path>>(m, "Path",
                                                       "The team's base path: a directed curve parametrized by its arc length "
                                                       "sigma [m] (a circle, line, arc or smoothed waypoints; docs/paths.md).")
      .def_property_readonly("kind", [](const path::Path& p) { return path::ToString(p.kind()); })
      .def_property_readonly("closed", &path::Path::closed)
      .def_property_readonly("length", &path::Path::length, "[m] (one lap when closed)")
      .def("at", &path::Path::At, py::arg("sigma"), "The Frame at arc coordinate sigma [m] (laps; the end tangents beyond an open path's ends).")
      .def("curvature", &path::Path::CurvatureAt, py::arg("sigma"), "[1/m] at sigma")
      .def("project", [](const path::Path& p, double x, double y, double hint) { return p.Project({x, y}, hint); },
           py::arg("x"), py::arg("y"), py::arg("hint") = std::nan(""),
           "The arc coordinate [m] of the nearest point within 3 m of `hint` (NaN: anywhere).")
      .def("polyline", [](const path::Path& p, double offset) {
             std::vector<std::pair<double, double>> out;
             for (const path::Point& q : p.Polyline(offset)) out.push_back({q.x, q.y});
             return out;
           }, py::arg("offset") = 0.0, "Points [(x, y)] of the parallel at `offset` [m], within 2 mm of the curve.")
      .def("__repr__", [](const path::Path& p) { return "Path(" + p.Describe() + ")"; });
  py::class_<path::ParallelPath>(m, "RobotPath",
                                 "A robot's path: the parallel of the base path at its lateral offset [m] (left of the direction of "
                                 "travel positive; the paper's concentric circles are one case).")
      .def_property_readonly("base", [](const path::ParallelPath& p) { return std::const_pointer_cast<path::Path>(p.base_ptr()); })
      .def_property_readonly("offset", &path::ParallelPath::offset, "[m]")
      .def_property_readonly("circle_radius", &path::ParallelPath::circle_radius, "on a circle its radius R_i [m], else 0")
      .def("at", &path::ParallelPath::At, py::arg("sigma"), "The Frame of this path abeam base progress sigma [m].")
      .def("arc", &path::ParallelPath::Arc, py::arg("sigma"), "Arc length along this path from base progress 0 to sigma [m].")
      .def("speed_ratio", &path::ParallelPath::SpeedRatio, py::arg("sigma"), "Metres of this path per metre of base path at sigma.")
      .def("project", [](const path::ParallelPath& p, const Pose2& q, double hint) { return p.Project({q.x, q.y}, hint); },
           py::arg("pose"), py::arg("hint") = std::nan(""),
           "The Foot of `pose` on this path, found next to `hint` (the previous Foot's param; NaN: anywhere).")
      .def("__repr__", [](const path::ParallelPath& p) { return "RobotPath(offset=" + Fmt(p.offset()) + ", base=" + p.base().Describe() + ")"; });
  py::class_<path::ReferenceMotion>(m, "ReferenceMotion",
                                    "How the formation's reference moves along the base path: speed [m/s], and on an open path "
                                    "where it stops (stop_distance [m] from its start, braking at deceleration [m/s^2]).")
      .def_readonly("speed", &path::ReferenceMotion::speed, "[m/s]")
      .def_readonly("stop_distance", &path::ReferenceMotion::stop_distance, "[m] (inf: never stops)")
      .def_readonly("deceleration", &path::ReferenceMotion::deceleration, "[m/s^2]")
      .def_readonly("yaw_rate", &path::ReferenceMotion::yaw_rate, "the paper's omega_r on its circle [rad/s] (0: given as a speed)")
      .def("distance_at", &path::ReferenceMotion::DistanceAt, py::arg("t"), "distance travelled since t = 0 [m]")
      .def("speed_at", &path::ReferenceMotion::SpeedAt, py::arg("t"), "[m/s]")
      .def("stop_time", &path::ReferenceMotion::StopTime, "when it comes to rest [s] (inf: never)");
}

void BindTask(py::module_& m) {
  py::class_<control::EdgeTask>(m, "EdgeTask", "One formation edge seen from a robot: neighbour j, desired separation s^R_ij = sigma_i - sigma_j [m], weight, the neighbour's path.")
      .def_readonly("j", &control::EdgeTask::j, "the neighbour's robot id")
      .def_readonly("separation", &control::EdgeTask::separation, "s^R_ij: desired sigma_i - sigma_j on the base path [m]")
      .def_readonly("weight", &control::EdgeTask::weight, "w_ij [1/m^2]")
      .def_readonly("path_j", &control::EdgeTask::path_j, "the neighbour's RobotPath");
  py::class_<control::DriveLimits>(m, "DriveLimits", "A differential drive's limits as a controller may plan with them.")
      .def_readonly("wheel_radius", &control::DriveLimits::wheel_radius, "[m]")
      .def_readonly("track", &control::DriveLimits::track, "distance between left and right wheel contacts [m]")
      .def_readonly("max_wheel_speed", &control::DriveLimits::max_wheel_speed, "[rad/s] (inf = none)")
      .def_readonly("max_wheel_acceleration", &control::DriveLimits::max_wheel_acceleration, "[rad/s^2] (0 = none)");
  py::class_<geom::Convex2>(m, "Footprint",
                            "A convex region of the ground (geom::Convex2): a polygon (vertices counter-clockwise; one "
                            "vertex is a point) grown by a radius. An obstacle's in the world frame, a robot's in its body "
                            "frame [m].")
      .def_property_readonly(
          "vertices",
          [](const geom::Convex2& c) {
            std::vector<std::pair<double, double>> v;
            for (const geom::Vec2& p : c.vertices) v.emplace_back(p.x, p.y);
            return v;
          },
          "list of (x, y) [m], counter-clockwise")
      .def_readonly("radius", &geom::Convex2::radius, "[m] (a cylinder's; 0 for polygons)")
      .def(
          "distance_to",
          [](const geom::Convex2& c, double x, double y) { return geom::ClosestToPoint(c, {x, y}).distance; },
          py::arg("x"), py::arg("y"), "signed distance from the region to the point (x, y) [m], negative inside")
      .def("__repr__", [](const geom::Convex2& c) {
        return "Footprint(vertices=" + std::to_string(c.vertices.size()) + ", radius=" + Fmt(c.radius) + ")";
      });
  py::class_<control::RobotTask>(m, "RobotTask",
                                 "What one robot is asked to do (control::RobotTask; a formation change gives it a new one: Controller.on_task_change): its id, its path, the "
                                 "formation's reference motion, its formation edges (in the order round() hears them), "
                                 "control period and drive limits.")
      .def_readonly("id", &control::RobotTask::id)
      .def_readonly("team_size", &control::RobotTask::team_size)
      .def_readonly("path", &control::RobotTask::path, "its RobotPath (the parallel of the base path at its offset)")
      .def_readonly("reference", &control::RobotTask::reference, "the formation's ReferenceMotion along the base path")
      .def_readonly("reference_sigma0", &control::RobotTask::reference_sigma0, "with virtual_vehicle trajectory, its virtual vehicle's progress at t = 0 [m]")
      .def_readonly("trajectory", &control::RobotTask::trajectory, "the virtual vehicle moves on time")
      .def_readonly("edges", &control::RobotTask::edges, "list of EdgeTask, in the order of round()'s `heard`")
      .def_readonly("period", &control::RobotTask::period, "control period T [s]")
      .def_readonly("drive", &control::RobotTask::drive, "DriveLimits")
      .def_readonly("initial_belief", &control::RobotTask::initial_belief, "its belief at t = 0 (Pose2)")
      .def_readonly("obstacles", &control::RobotTask::obstacles,
                    "list of Footprint, every static obstacle's in the world frame (the map; other robots are known only "
                    "from their messages)")
      .def_readonly("footprint", &control::RobotTask::footprint, "its own Footprint, in its body frame")
      .def("__repr__", [](const control::RobotTask& t) {
        return "RobotTask(id=" + std::to_string(t.id) + ", offset=" + Fmt(t.path.offset()) + ", edges=" + std::to_string(t.edges.size()) + ")";
      });
}

void BindInputs(py::module_& m) {
  py::class_<control::TaskChange>(m, "TaskChange",
                                  "What changed in a robot's task (Controller.on_task_change): t [s] when the formation changed, "
                                  "edges (separations, weights or neighbours changed), neighbours (neighbours came or went).")
      .def_readonly("t", &control::TaskChange::t)
      .def_readonly("edges", &control::TaskChange::edges)
      .def_readonly("neighbours", &control::TaskChange::neighbours)
      .def("__repr__", [](const control::TaskChange& c) {
        return "TaskChange(t=" + Fmt(c.t) + ", edges=" + (c.edges ? "True" : "False") +
               ", neighbours=" + (c.neighbours ? "True" : "False") + ")";
      });

  py::class_<control::ControlInput>(m, "ControlInput",
                                    "What a controller is given at the start of a control step: time t [s], step index, "
                                    "its belief (Pose2, the estimator's - never the ground truth) and covariance (3x3, "
                                    "of x, y, yaw: m^2, m*rad, rad^2).")
      .def_readonly("t", &control::ControlInput::t, "[s]")
      .def_readonly("step", &control::ControlInput::step, "control step index (0, 1, ...)")
      .def_readonly("belief", &control::ControlInput::belief, "the robot's estimate of its pose (Pose2)")
      .def_property_readonly("covariance", [](const control::ControlInput& in) { return Eigen::Matrix3d(in.covariance); },
                             "3x3 ndarray (a copy)");
  py::class_<Message>(m, "Message",
                      "What a robot sends its neighbours in one round: a scalar and up to 16 values (floats).")
      .def(py::init(&MakeMessage), py::arg("scalar") = 0.0, py::arg("values") = py::tuple())
      .def_readwrite("scalar", &Message::scalar)
      .def_property("values", &MessageValues, [](Message& msg, py::iterable v) { SetMessageValues(msg, v); },
                    "tuple of the values used (at most 16)")
      .def("__repr__", [](const Message& msg) {
        return "Message(scalar=" + Fmt(msg.scalar) + ", values=" + py::repr(MessageValues(msg)).cast<std::string>() + ")";
      });
  m.attr("MAX_MESSAGE_VALUES") = control::kMaxMessageValues;
  py::class_<HeardCopy>(m, "Heard",
                        "The newest message a robot holds from one neighbour when a round starts (a copy).")
      .def_readonly("sender", &HeardCopy::from, "the neighbour's robot id")
      .def_readonly("heard", &HeardCopy::heard, "False until the first message from this neighbour arrives")
      .def_readonly("fresh", &HeardCopy::fresh, "it is the message meant for this round (not an older one kept after a loss)")
      .def_readonly("step", &HeardCopy::step, "control step it was sent in (-1: never heard)")
      .def_readonly("round", &HeardCopy::round, "round it was sent in")
      .def_readonly("message", &HeardCopy::msg, "the Message, or None when not heard")
      .def("__repr__", [](const HeardCopy& h) {
        return "Heard(sender=" + std::to_string(h.from) + ", heard=" + (h.heard ? "True" : "False") + ", fresh=" + (h.fresh ? "True" : "False") +
               ", step=" + std::to_string(h.step) + ")";
      });
}

void BindOutputs(py::module_& m) {
  py::class_<Command>(m, "Command",
                      "A command: a body twist (v [m/s], omega [rad/s]) or left/right wheel speeds [rad/s]. "
                      "Build one with Command.twist(v, omega) or Command.wheel_speeds(left, right).")
      .def(py::init([](double v, double w) { return Command{Command::Kind::kTwist, {v, w}, 0.0, 0.0}; }),
           py::arg("v") = 0.0, py::arg("omega") = 0.0)
      .def_static("twist", [](double v, double w) { return Command{Command::Kind::kTwist, {v, w}, 0.0, 0.0}; },
                  py::arg("v"), py::arg("omega"), "A body twist command: v [m/s], omega [rad/s].")
      .def_static("wheel_speeds", [](double l, double r) { return Command{Command::Kind::kWheelSpeeds, {}, l, r}; },
                  py::arg("left"), py::arg("right"), "A wheel speed command: left, right joint speeds [rad/s].")
      .def_property_readonly("kind", [](const Command& c) { return c.kind == Command::Kind::kTwist ? "twist" : "wheel_speeds"; })
      .def_property_readonly("v", [](const Command& c) { return c.twist.v; }, "[m/s] (twist)")
      .def_property_readonly("omega", [](const Command& c) { return c.twist.omega; }, "[rad/s] (twist)")
      .def_readonly("left", &Command::left, "[rad/s] (wheel_speeds)")
      .def_readonly("right", &Command::right, "[rad/s] (wheel_speeds)")
      .def("__repr__", [](const Command& c) {
        return c.kind == Command::Kind::kTwist ? "Command.twist(v=" + Fmt(c.twist.v) + ", omega=" + Fmt(c.twist.omega) + ")"
                                               : "Command.wheel_speeds(left=" + Fmt(c.left) + ", right=" + Fmt(c.right) + ")";
      });
  py::class_<RoundResult>(m, "RoundOutput",
                          "What round() returns: converged (the step ends when every robot is), change (how much its "
                          "decision moved, for the iteration statistics) and the message to send (None: send nothing).")
      .def(py::init([](bool c, double ch, py::object msg) { return RoundResult{c, ch, std::move(msg)}; }),
           py::arg("converged") = true, py::arg("change") = 0.0, py::arg("message") = py::none())
      .def_readwrite("converged", &RoundResult::converged)
      .def_readwrite("change", &RoundResult::change)
      .def_readwrite("message", &RoundResult::message);
}

void BindPathHelpers(py::module_& m) {
  m.def("wrap_angle", &WrapAngle, py::arg("angle"), "Wraps an angle [rad] into (-pi, pi].");
  m.def(
      "path_error",
      [](const Pose2& pose, const path::ParallelPath& path, double hint) {
        const control::ErrorState e = control::PathFollowingError(pose, path, hint);
        return py::make_tuple(e.x[0], e.x[1], e.x[2], e.sigma, e.hint);
      },
      py::arg("pose"), py::arg("path"), py::arg("hint") = std::nan(""),
      "The paper's path errors (eq. 3) of `pose` against its RobotPath, with the orthogonal projection as virtual "
      "vehicle: (x_e [m], y_e [m], alpha_e [rad], sigma [m] its progress on the base path, hint) - pass the hint to "
      "the next call (NaN: search the whole path).");
  m.def(
      "reference_at",
      [](const path::ParallelPath& path, const path::ReferenceMotion& ref, double sigma, double t, double T) {
        control::StepReference r;
        control::ReferenceSchedule(path, ref, sigma, t, T, std::span<control::StepReference>(&r, 1));
        return py::make_tuple(r.v, r.omega);
      },
      py::arg("path"), py::arg("reference"), py::arg("sigma"), py::arg("t"), py::arg("period"),
      "(v [m/s], omega [rad/s]): the mean speed and yaw rate of the virtual vehicle at base progress sigma [m] over "
      "the period from t [s] (on the paper's circles |omega_r| R_i and omega_r).");
  m.def(
      "progress_gains",
      [](const path::ParallelPath& path, const path::ReferenceMotion& ref, double sigma, double t, double T) {
        const control::ProgressGains g = control::Gains(path, ref, sigma, t, T);
        return py::make_tuple(g.speed, g.yaw);
      },
      py::arg("path"), py::arg("reference"), py::arg("sigma"), py::arg("t"), py::arg("period"),
      "(speed, yaw): metres of base-path progress per metre of the robot's own path (R / R_i on the paper's "
      "circles) and per radian it turns, over the period from t.");
}

}  // namespace

void BindTypes(py::module_& m) {
  BindGeometry(m);
  BindPaths(m);
  BindTask(m);
  BindInputs(m);
  BindOutputs(m);
  BindPathHelpers(m);
}

}  // namespace formsim::python
