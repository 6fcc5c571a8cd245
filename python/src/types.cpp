// The value types of the controller interface (control/robot_controller.hpp) as Python classes, and the
// path-error helpers a controller written in Python needs (control/error_state.hpp). Every object Python
// receives is its own copy: nothing points into the simulation.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>

#include "bindings.hpp"
#include "controller_adapter.hpp"
#include "formsim/control/error_state.hpp"
#include "formsim/control/robot_controller.hpp"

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
  py::class_<control::CirclePath>(m, "CirclePath",
                                  "A robot's reference circle: centre (cx, cy) [m], radius [m], omega_r [rad/s] (sign = direction).")
      .def(py::init([](double cx, double cy, double r, double w) { return control::CirclePath{cx, cy, r, w}; }),
           py::arg("cx") = 0.0, py::arg("cy") = 0.0, py::arg("radius") = 1.0, py::arg("omega_r") = 1.5)
      .def_readwrite("cx", &control::CirclePath::cx)
      .def_readwrite("cy", &control::CirclePath::cy)
      .def_readwrite("radius", &control::CirclePath::radius)
      .def_readwrite("omega_r", &control::CirclePath::omega_r)
      .def("__repr__", [](const control::CirclePath& c) {
        return "CirclePath(cx=" + Fmt(c.cx) + ", cy=" + Fmt(c.cy) + ", radius=" + Fmt(c.radius) + ", omega_r=" + Fmt(c.omega_r) + ")";
      });
}

void BindTask(py::module_& m) {
  py::class_<control::EdgeTask>(m, "EdgeTask", "One formation edge seen from a robot: neighbour j, desired separation s^R_ij [m], weight, R_j [m].")
      .def_readonly("j", &control::EdgeTask::j, "the neighbour's robot id")
      .def_readonly("separation", &control::EdgeTask::separation, "s^R_ij on the base path [m]")
      .def_readonly("weight", &control::EdgeTask::weight, "w_ij [1/m^2]")
      .def_readonly("radius_j", &control::EdgeTask::radius_j, "the neighbour's circle radius R_j [m]");
  py::class_<control::DriveLimits>(m, "DriveLimits", "A differential drive's limits as a controller may plan with them.")
      .def_readonly("wheel_radius", &control::DriveLimits::wheel_radius, "[m]")
      .def_readonly("track", &control::DriveLimits::track, "distance between left and right wheel contacts [m]")
      .def_readonly("max_wheel_speed", &control::DriveLimits::max_wheel_speed, "[rad/s] (inf = none)")
      .def_readonly("max_wheel_acceleration", &control::DriveLimits::max_wheel_acceleration, "[rad/s^2] (0 = none)");
  py::class_<control::RobotTask>(m, "RobotTask",
                                 "What one robot is asked to do, fixed for the run (control::RobotTask): its id, circle, "
                                 "formation edges (in the order round() hears them), control period and drive limits.")
      .def_readonly("id", &control::RobotTask::id)
      .def_readonly("team_size", &control::RobotTask::team_size)
      .def_readonly("path", &control::RobotTask::path, "its reference circle (CirclePath)")
      .def_readonly("base_radius", &control::RobotTask::base_radius, "R of the base path [m]")
      .def_readonly("phase0", &control::RobotTask::phase0, "virtual_vehicle: trajectory - the phase at t = 0 [rad]")
      .def_readonly("trajectory", &control::RobotTask::trajectory, "the virtual vehicle moves on time")
      .def_readonly("edges", &control::RobotTask::edges, "list of EdgeTask, in the order of round()'s `heard`")
      .def_readonly("period", &control::RobotTask::period, "control period T [s]")
      .def_readonly("drive", &control::RobotTask::drive, "DriveLimits")
      .def_readonly("initial_belief", &control::RobotTask::initial_belief, "its belief at t = 0 (Pose2)")
      .def("__repr__", [](const control::RobotTask& t) {
        return "RobotTask(id=" + std::to_string(t.id) + ", radius=" + Fmt(t.path.radius) + ", edges=" + std::to_string(t.edges.size()) + ")";
      });
}

void BindInputs(py::module_& m) {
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
  m.def("polar_angle", &control::PolarAngle, py::arg("pose"), py::arg("path"),
        "Polar angle [rad] of `pose` about the circle's centre, in (-pi, pi].");
  m.def(
      "path_error",
      [](const Pose2& pose, const control::CirclePath& path, double prev) {
        const control::ErrorState e = control::PathFollowingError(pose, path, prev);
        return py::make_tuple(e.x[0], e.x[1], e.x[2], e.polar_angle);
      },
      py::arg("pose"), py::arg("path"), py::arg("prev_polar_angle"),
      "The paper's path errors (eq. 3) of `pose` against its circle, with the orthogonal projection as virtual "
      "vehicle: (x_e [m], y_e [m], alpha_e [rad], polar angle [rad] unwrapped next to prev_polar_angle).");
}

}  // namespace

void BindTypes(py::module_& m) {
  BindGeometry(m);
  BindTask(m);
  BindInputs(m);
  BindOutputs(m);
  BindPathHelpers(m);
}

}  // namespace formsim::python
