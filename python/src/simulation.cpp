// formsim.Simulation (runner::Simulation stepped from Python) and formsim._run (runner::Run with the
// RunWriter: the CLI's run directory). Stepping releases the GIL; Python controllers take it per call.
// Every array handed to Python is a fresh copy of the state between steps.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "bindings.hpp"
#include "controller_adapter.hpp"
#include "formsim/comms/network.hpp"
#include "formsim/runner/controller_guard.hpp"
#include "formsim/runner/exchange.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim/runner/simulation.hpp"

namespace formsim::python {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Stepping checks for Ctrl-C (and calls a progress callback) about this many times per run.
constexpr long long kChecksPerRun = 100;

using Array = py::array_t<double>;

py::dict ToDict(const control::Figures& f) {
  py::dict d;
  for (const control::Figure& x : f) d[py::str(x.name)] = x.value;
  return d;
}

py::dict CountersDict(const comms::LinkCounters& c) {
  py::dict d;
  d["sent"] = c.sent;
  d["delivered"] = c.delivered;
  d["dropped_loss"] = c.dropped_loss;
  d["dropped_range"] = c.dropped_range;
  d["dropped_down"] = c.dropped_down;
  d["late"] = c.late;
  d["in_flight"] = c.in_flight();
  return d;
}

// progress=True: a text line on stderr (formsim._run.TextProgress); a callable is used as given.
py::object ProgressCallable(py::object progress) {
  if (progress.is_none() || (py::isinstance<py::bool_>(progress) && !progress.cast<bool>())) return py::none();
  if (py::isinstance<py::bool_>(progress)) return py::module_::import("formsim._run").attr("TextProgress")();
  return progress;
}

// A controller's exception raised again in Python: a Python controller's own (a Python exception, or the
// adapter's TypeError/ValueError for a return value of the wrong kind) with formsim's `message` as a note
// (PEP 678; the robot, control step, time and call), any other as a RuntimeError with the message.
[[noreturn]] void RaiseWithNote(const std::exception_ptr& original, const std::string& message) {
  auto with_note = [&](py::error_already_set& e) {
    if (py::hasattr(e.value(), "add_note")) e.value().attr("add_note")("formsim: " + message);
  };
  try {
    std::rethrow_exception(original);
  } catch (py::error_already_set& e) {
    with_note(e);
    throw;
  } catch (const py::builtin_exception& b) {
    b.set_error();
    py::error_already_set e;
    with_note(e);
    throw e;
  } catch (...) {
    throw std::runtime_error(message);
  }
}

class PySimulation {
 public:
  PySimulation(std::shared_ptr<PyWorld> world, py::object controller, const std::string& name) : world_(std::move(world)) {
    const runner::PreparedWorld& pw = *world_->prepared;
    const scenario::Scenario& sc = pw.scenario;
    if (controller.is_none() && !world_->controller_class.is_none()) controller = world_->controller_class;
    if (controller.is_none()) {
      sim_ = std::make_unique<runner::Simulation>(pw);
      return;
    }
    py::dict params;
    for (const auto& [k, v] : sc.controller.params) params[py::str(k)] = v;
    try {
      sim_ = std::make_unique<runner::Simulation>(pw, PythonFactory(controller, params), name);
    } catch (const InputError& e) {
      RaiseInputError(e);
    }
    python_controllers_ = true;
  }
  ~PySimulation() {
    py::gil_scoped_release nogil;  // the controllers take it themselves while the simulation is torn down
    sim_.reset();
  }

  runner::Simulation& sim() { return *sim_; }

  void Step() {
    CheckCanStep();
    Stepping([this] { sim_->Step(); });
    RaiseControllerException();
  }
  void StepUntil(double t_end, const py::object& progress = py::none()) {
    const long long chunk = std::max<long long>(1, sim_->total_ticks() / kChecksPerRun);
    CheckNotFailed();  // stepping after a failure raises, whether or not there is time left to step
    while (!sim_->Done() && !sim_->failed() && sim_->time() < t_end) {
      CheckCanStep();
      const long long until = sim_->tick() + chunk;
      Stepping([&] {
        while (!sim_->Done() && !sim_->failed() && sim_->time() < t_end && sim_->tick() < until) sim_->Step();
      });
      RaiseControllerException();
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C: KeyboardInterrupt, between steps
      if (!progress.is_none()) progress(static_cast<double>(sim_->tick()) / static_cast<double>(sim_->total_ticks()));
    }
  }
  bool Run(py::object progress) {
    StepUntil(std::numeric_limits<double>::infinity(), ProgressCallable(std::move(progress)));
    const bool complete = sim_->Done() && !sim_->failed();
    Finish(complete);
    return complete;
  }
  void Finish(bool complete) {
    CheckIdle();
    Stepping([&] { sim_->Finish(complete); });
  }

  // Readers: copies of the state between steps.
  const runner::Simulation& Read() const {
    CheckIdle();
    return *sim_;
  }
  std::size_t n() const { return sim_->state().robots.size(); }
  template <class F>
  Array PerRobot(std::size_t cols, F&& f) const {
    const runner::Simulation& s = Read();
    Array a({n(), cols});
    auto v = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < n(); ++i) f(s.state().robots[i], i, &v(i, 0));
    return a;
  }
  Array Covariances() const {
    const runner::Simulation& s = Read();
    Array a({n(), std::size_t{3}, std::size_t{3}});
    auto v = a.mutable_unchecked<3>();
    for (std::size_t i = 0; i < n(); ++i)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) v(i, r, c) = s.state().robots[i].covariance(r, c);
    return a;
  }
  Array Commands() const {
    return PerRobot(2, [this](const runner::RobotSimState& r, std::size_t i, double* out) {
      const control::Command& c = r.command;
      if (c.kind == control::Command::Kind::kTwist) {
        out[0] = c.twist.v, out[1] = c.twist.omega;
        return;
      }
      const sim::DriveModel& d = world_->prepared->models[i].drive;  // wheel speeds as the twist they ask for
      out[0] = d.wheel_radius * (c.left + c.right) / 2.0;
      out[1] = d.wheel_radius * (c.right - c.left) / d.track;
    });
  }
  Array Wheels(bool targets) const {
    const std::size_t w = Read().plant().MaxWheels();
    return PerRobot(w, [&](const runner::RobotSimState& r, std::size_t, double* out) {
      for (std::size_t k = 0; k < w; ++k) out[k] = kNaN;
      if (targets) {
        for (std::size_t k = 0; k < std::min(w, r.targets.speeds.size()); ++k) out[k] = r.targets.speeds[k];
      } else if (r.truth.wheels) {
        for (std::size_t k = 0; k < std::min(w, r.truth.wheels->wheel_speed.size()); ++k) out[k] = r.truth.wheels->wheel_speed[k];
      }
    });
  }
  Array EdgeValues(int which) const {
    const runner::Simulation& s = Read();
    const auto& src = which == 0 ? s.state().edge_error : which == 1 ? s.state().edge_separation : s.last_record().desired;
    Array a(static_cast<py::ssize_t>(s.state().edge_error.size()));
    auto v = a.mutable_unchecked<1>();
    for (std::size_t k = 0; k < s.state().edge_error.size(); ++k) v(k) = k < src.size() ? src[k] : kNaN;
    return a;
  }
  py::object LinkCounters() const {
    const runner::Exchange* ex = Read().exchange();
    if (!ex || !ex->network()) return py::none();
    return CountersDict(ex->network()->Totals());
  }
  py::object LinkMatrix(const std::string& what) const {
    const runner::Exchange* ex = Read().exchange();
    if (!ex || !ex->network()) return py::none();
    const comms::Network& net = *ex->network();
    const auto size = static_cast<std::size_t>(net.size());
    py::array_t<long long> a({size, size});
    auto v = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < size; ++i)
      for (std::size_t j = 0; j < size; ++j)
        v(i, j) = i == j ? 0 : CountersDict(net.Counters(static_cast<RobotId>(i), static_cast<RobotId>(j)))[py::str(what)].cast<long long>();
    return a;
  }
  py::dict Control() const {
    const runner::ControlSimState& c = Read().state().control;
    py::dict d;
    d["steps"] = c.steps;
    d["rounds_sum"] = c.rounds_sum;
    d["rounds_max"] = c.rounds_max;
    d["not_converged_steps"] = c.not_converged_steps;
    d["last_rounds"] = c.last.rounds;
    d["last_converged"] = c.last.converged;
    d["last_change"] = c.last.last_change;
    return d;
  }
  const std::shared_ptr<PyWorld>& world() const { return world_; }
  bool python_controllers() const { return python_controllers_; }
  const std::optional<std::string>& stopped() const { return stopped_; }
  // After a step in which a controller raised (runner::Simulation::controller_exception): a Python
  // controller's own exception is raised again, with formsim's message (robot, control step, time, callback)
  // added as a note; a C++ controller's is a RuntimeError with that message. Once: later steps are refused.
  void RaiseControllerException() {
    if (raised_ || !sim_->failed() || !sim_->controller_exception()) return;
    raised_ = true;
    stopped_ = sim_->failure();
    RaiseWithNote(sim_->controller_exception(), sim_->failure());
  }


 private:
  void CheckIdle() const {
    if (busy_.load()) throw std::runtime_error("this Simulation is stepping in another thread");
  }
  void CheckNotFailed() const {
    CheckIdle();
    if (stopped_) throw std::runtime_error("this Simulation stopped: " + *stopped_);
    if (sim_->failed()) throw std::runtime_error("this Simulation failed: " + sim_->failure());
  }
  void CheckCanStep() const {
    CheckNotFailed();
    if (sim_->Done()) throw std::runtime_error("the run is over (tick " + std::to_string(sim_->tick()) + " of " + std::to_string(sim_->total_ticks()) + ")");
  }
  // Runs `f` with the GIL released. An exception from inside a step (a Python controller's) leaves the
  // simulation mid-tick: it is marked stopped and the exception goes on to Python.
  template <class F>
  void Stepping(F&& f) {
    busy_.store(true);
    try {
      py::gil_scoped_release nogil;
      f();
    } catch (py::error_already_set& e) {
      busy_.store(false);
      stopped_ = std::string("a controller raised ") + e.what();
      throw;
    } catch (const std::exception& e) {
      busy_.store(false);
      stopped_ = e.what();
      throw;
    }
    busy_.store(false);
  }

  std::shared_ptr<PyWorld> world_;
  bool raised_ = false;
  std::unique_ptr<runner::Simulation> sim_;
  bool python_controllers_ = false;
  std::atomic<bool> busy_{false};
  std::optional<std::string> stopped_;
};

// formsim.run's outcome (Run.result): the RunResult converted once, through the writers the run directory
// is printed with - "summary" is summary.json's dict and "run" run.json's, as computed, not read back - and
// the run's main figures by the names they had before (status, error, steps, sim_time, wall_time,
// verdict: "" without a formation, expectation_failures, warnings) with the output folder.
py::dict ResultDict(const runner::RunResult& r, const std::string& out) {
  const py::object loads = py::module_::import("json").attr("loads");
  const runner::RunSummary& s = r.summary;
  py::dict d;
  d["status"] = s.status;
  d["error"] = s.error;
  d["steps"] = s.steps;
  d["sim_time"] = s.sim_time;
  d["wall_time"] = s.timing.wall_time;
  d["verdict"] = r.judgement.verdict;
  d["expectation_failures"] = r.judgement.Failures();
  d["warnings"] = s.warnings;
  d["out"] = out;
  d["summary"] = loads(runner::ToSummaryJson(s));
  d["run"] = loads(runner::ToRunJson(s, r.judgement));
  return d;
}

// formsim.run's `out`: a folder, created if missing and writable, as `formsim run --out` wants it; anything
// else is an InputError at `out` before anything runs (an empty string would write into the current folder).
void CheckOutputFolder(const std::string& out) {
  namespace fs = std::filesystem;
  auto refuse = [&](const std::string& why) { RaiseInputError(InputError(SourceLocation{"", 0, 0, "out"}, why)); };
  if (out.empty()) refuse("out is empty: give the output folder of the run");
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) refuse("out '" + out + "' exists and is not a folder");
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) refuse("cannot create the output folder '" + out + "'" + (ec ? ": " + ec.message() : ""));
  if (::access(out.c_str(), W_OK | X_OK) != 0) refuse("cannot write into the output folder '" + out + "'");
}

// formsim.run's core: the CLI's run (runner::Run with its RunWriter) on a Simulation built here.
py::dict RunToDir(std::shared_ptr<PyWorld> world, const std::string& out, py::object controller, const std::string& name,
                  py::object progress) {
  CheckOutputFolder(out);
  PySimulation ps(std::move(world), std::move(controller), name);
  progress = ProgressCallable(std::move(progress));
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> pending;  // Ctrl-C or a progress callback's exception
  runner::RunOptions opt;
  opt.out_dir = out;
  opt.stop = &stop;
  opt.progress = [&](double f) {
    py::gil_scoped_acquire gil;
    if (pending) return;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!progress.is_none()) progress(f);
    } catch (py::error_already_set& e) {
      pending = e;
      stop.store(true);
    }
  };
  runner::RunResult r;
  try {
    py::gil_scoped_release nogil;
    r = runner::Run(ps.sim(), opt);
  } catch (py::error_already_set& e) {
    runner::MarkRunFailed(out, std::string("a Python controller raised ") + e.what());
    throw;
  } catch (const runner::ControllerError& e) {  // report() raised at the end of the run
    runner::MarkRunFailed(out, e.what());
    RaiseWithNote(e.original(), e.what());  // the GIL is held again here (nogil's scope has ended)
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    runner::MarkRunFailed(out, e.what());
    throw;
  }
  if (pending) throw *pending;
  ps.RaiseControllerException();  // run.json says "failed" with the message; the controller's exception goes on
  return ResultDict(r, out);
}

// The C++ loop that sim.run() is compared with (bench/python_overhead.py): Simulation::Run in one call.
double CppLoopSeconds(const std::shared_ptr<PyWorld>& world) {
  runner::Simulation sim(*world->prepared);
  py::gil_scoped_release nogil;
  const auto t0 = std::chrono::steady_clock::now();
  sim.Run();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const char* kSimulationDoc =
    "Simulation(world, controller=None, name='python')\n\n"
    "A world stepped one physics tick at a time (runner::Simulation): each step runs Control -> Actuate ->\n"
    "Record -> Advance -> Sense. `controller`: None (the world's controller.type), a formsim.Controller\n"
    "subclass or any callable `controller(task, params)` returning one controller per robot, or a list of\n"
    "controller instances (one per robot; each gets .task and .params). `name` labels them in outputs.\n"
    "Arrays are copies taken between steps (SI units, radians). A Python controller's exception stops the\n"
    "simulation and is raised from step()/step_until()/run() with its traceback.";

void BindSimulationClass(py::module_& m) {
  using S = PySimulation;
  py::class_<S>(m, "Simulation", kSimulationDoc)
      .def(py::init<std::shared_ptr<PyWorld>, py::object, const std::string&>(), py::arg("world"),
           py::arg("controller") = py::none(), py::arg("name") = "python")
      .def("step", &S::Step, "Runs one physics tick (dt). Raises RuntimeError when the run is over or stopped.")
      .def("step_until", [](S& s, double t) { s.StepUntil(t); }, py::arg("t"),
           "Steps until time >= t [s] or the end of the run (Ctrl-C raises KeyboardInterrupt between steps).")
      .def("run", &S::Run, py::arg("progress") = false,
           "Steps to the end of the run, then finish(). progress: True (a line on stderr) or a callable(fraction).\n"
           "Returns True if the run completed (not ended by a runtime failure, of the physics or a controller).")
      .def("finish", &S::Finish, py::arg("complete") = true, "Records the final state (run() does this). Idempotent.")
      .def_property_readonly("time", [](const S& s) { return s.Read().time(); }, "simulated time [s]")
      .def_property_readonly("tick", [](const S& s) { return s.Read().tick(); }, "physics ticks done")
      .def_property_readonly("total_ticks", [](const S& s) { return s.Read().total_ticks(); })
      .def_property_readonly("dt", [](const S& s) { return s.Read().world().scenario.physics.dt; }, "physics step [s]")
      .def_property_readonly("done", [](const S& s) { return s.Read().Done(); })
      .def_property_readonly("failed", [](const S& s) { return s.Read().failed(); }, "a runtime failure ended the run (physics health, or a controller that broke the contract)")
      .def_property_readonly("failure", [](const S& s) { return s.Read().failed() ? s.Read().failure() : std::string(); })
      .def_property_readonly("stopped", [](const S& s) { return s.stopped(); }, "why stepping stopped (a controller raised), or None")
      .def_property_readonly("world", &S::world)
      .def_property_readonly("n_robots", [](const S& s) { return s.Read().state().robots.size(); })
      .def_property_readonly("controller_type", [](const S& s) { return s.Read().controller_type(); })
      .def_property_readonly("centralized", [](const S& s) { return s.Read().centralized(); })
      .def_property_readonly("poses", [](const S& s) {
        return s.PerRobot(3, [](const runner::RobotSimState& r, std::size_t, double* o) { o[0] = r.truth.pose.x, o[1] = r.truth.pose.y, o[2] = r.truth.pose.yaw; });
      }, "N x 3 ground truth (x [m], y [m], yaw [rad], yaw unwrapped)")
      .def_property_readonly("twists", [](const S& s) {
        return s.PerRobot(2, [](const runner::RobotSimState& r, std::size_t, double* o) { o[0] = r.truth.twist.v, o[1] = r.truth.twist.omega; });
      }, "N x 2 ground truth (forward speed v [m/s], yaw rate omega [rad/s])")
      .def_property_readonly("beliefs", [](const S& s) {
        return s.PerRobot(3, [](const runner::RobotSimState& r, std::size_t, double* o) { o[0] = r.belief.x, o[1] = r.belief.y, o[2] = r.belief.yaw; });
      }, "N x 3: what each robot's controller sees (estimate + any configured bias)")
      .def_property_readonly("covariances", &S::Covariances, "N x 3 x 3 covariance of each estimate (x, y, yaw)")
      .def_property_readonly("path_errors", [](const S& s) {
        return s.PerRobot(3, [](const runner::RobotSimState& r, std::size_t, double* o) { for (int k = 0; k < 3; ++k) o[k] = r.truth_error.x[k]; });
      }, "N x 3 ground-truth path errors (x_e [m], y_e [m], alpha_e [rad], eq. 3)")
      .def_property_readonly("commands", &S::Commands,
                             "N x 2: the command in force as a body twist (v [m/s], omega [rad/s]); wheel-speed commands converted with the drive's radius and track")
      .def_property_readonly("executed_commands", [](const S& s) {
        return s.PerRobot(2, [](const runner::RobotSimState& r, std::size_t, double* o) { o[0] = r.drive_command.v, o[1] = r.drive_command.omega; });
      }, "N x 2: what the drive executes (after saturation at the wheel limits)")
      .def_property_readonly("wheel_speeds", [](const S& s) { return s.Wheels(false); },
                             "N x W wheel joint speeds [rad/s] (Bullet plant; NaN where a robot has fewer wheels; W = 0 on the unicycle)")
      .def_property_readonly("wheel_targets", [](const S& s) { return s.Wheels(true); }, "N x W wheel speed targets in force [rad/s]")
      .def_property_readonly("saturated_ticks", [](const S& s) {
        const auto& rs = s.Read().state().robots;
        py::array_t<long long> a(static_cast<py::ssize_t>(rs.size()));
        for (std::size_t i = 0; i < rs.size(); ++i) a.mutable_at(i) = rs[i].saturated_ticks;
        return a;
      }, "per robot: ticks whose wheel command was scaled down at the speed limit")
      .def_property_readonly("formation_errors", [](const S& s) { return s.EdgeValues(0); },
                             "per formation edge: separation error at the last record tick [m] (NaN before the first)")
      .def_property_readonly("separations", [](const S& s) { return s.EdgeValues(1); }, "per edge: s_ij at the last record tick [m]")
      .def_property_readonly("desired_separations", [](const S& s) { return s.EdgeValues(2); }, "per edge: the desired s^R_ij [m]")
      .def_property_readonly("link_counters", &S::LinkCounters,
                             "radio totals (sent, delivered, dropped_loss, dropped_range, dropped_down, late, in_flight), None in process")
      .def("link_counter_matrix", &S::LinkMatrix, py::arg("counter") = "sent",
           "N x N counts of one radio counter per directed link (row = sender), None in process")
      .def_property_readonly("control", &S::Control, "the exchange's counters: steps, rounds, convergence")
      .def_property_readonly("controller_figures",
                             [](const S& s) {
                               try {
                                 return ToDict(s.Read().ControllerFigures());
                               } catch (const runner::ControllerError& e) {  // report() raised: its own exception
                                 RaiseWithNote(e.original(), e.what());
                               }
                             },
                             "the controller's own figures (summary.json's controller section)")
      .def_property_readonly("stage_times", [](const S& s) {
        py::dict d;
        for (const auto& [name, seconds] : s.Read().stage_times().Named()) d[name] = seconds;
        return d;
      }, "wall time [s] spent in each stage of step() so far (run.json's stage_wall_time_s)");
}

}  // namespace

void BindSimulation(py::module_& m) {
  BindSimulationClass(m);
  m.def("_run", &RunToDir, py::arg("world"), py::arg("out"), py::arg("controller") = py::none(), py::arg("name") = "python",
        py::arg("progress") = false, "formsim.run's core: runs the world and writes the run directory as `formsim run` does.");
  m.def("_cpp_loop_seconds", &CppLoopSeconds, py::arg("world"),
        "Benchmark baseline: builds a Simulation of the world and runs it to the end in one C++ call\n"
        "(runner::Simulation::Run, the GIL released); returns the wall time of Run() alone [s].");
}

}  // namespace formsim::python
