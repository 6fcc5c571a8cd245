// PyController: a Python controller object behind the C++ RobotController interface (see the header).
#include "controller_adapter.hpp"

#include <pybind11/stl.h>

#include <memory>
#include <string>

namespace formsim::python {
namespace {

// begin()/round(): a Message, a number (the scalar), a sequence of numbers (the values) or None.
bool ToMessage(const py::handle& r, control::Message& out) {
  if (r.is_none()) return false;
  if (py::isinstance<control::Message>(r)) {
    out = r.cast<control::Message>();
    return true;
  }
  if (py::isinstance<py::float_>(r) || py::isinstance<py::int_>(r)) {
    out = control::Message{};
    out.scalar = r.cast<double>();
    return true;
  }
  if (py::isinstance<py::iterable>(r) && !py::isinstance<py::str>(r)) {
    out = control::Message{};
    SetMessageValues(out, r.cast<py::iterable>());
    return true;
  }
  throw py::type_error("a controller's message must be a formsim.Message, a number, a sequence of numbers or None, not " +
                       py::repr(py::type::of(r)).cast<std::string>());
}

std::string Who(RobotId id, const char* method) { return "robot " + std::to_string(id) + ": " + method + "()"; }

// One entry of report(): a number (summed over the team) or a (number, "sum" | "mean" | "max" | "min") pair.
control::Figure ToFigure(const std::string& name, const py::handle& v, RobotId id) {
  const std::string who = Who(id, "report") + ": figure '" + name + "'";
  const auto number = [&](const py::handle& x) {
    if (py::isinstance<py::str>(x)) throw py::type_error(who + " must be a number, not a string");
    try {
      return x.cast<double>();
    } catch (const py::cast_error&) {
      throw py::type_error(who + " must be a number, not " + py::repr(py::type::of(x)).cast<std::string>());
    }
  };
  if (py::isinstance<py::tuple>(v) || py::isinstance<py::list>(v)) {
    const auto pair = v.cast<py::sequence>();
    if (py::len(pair) != 2 || !py::isinstance<py::str>(pair[1]))
      throw py::value_error(who + " must be a number or a (number, aggregate) pair, aggregate one of sum, mean, max, min");
    const std::string kind = pair[1].cast<std::string>();
    const auto aggregate = control::ParseAggregate(kind);
    if (!aggregate) throw py::value_error(who + ": aggregate must be one of sum, mean, max, min, not '" + kind + "'");
    return {name, number(pair[0]), *aggregate};
  }
  return {name, number(v)};
}

}  // namespace

control::Message MakeMessage(double scalar, py::iterable values) {
  control::Message msg;
  msg.scalar = scalar;
  SetMessageValues(msg, values);
  return msg;
}

py::tuple MessageValues(const control::Message& msg) {
  py::tuple t(static_cast<std::size_t>(msg.size));
  for (int k = 0; k < msg.size; ++k) t[static_cast<std::size_t>(k)] = py::float_(msg.values[static_cast<std::size_t>(k)]);
  return t;
}

void SetMessageValues(control::Message& msg, py::iterable values) {
  int n = 0;
  for (py::handle v : values) {
    if (n == control::kMaxMessageValues)
      throw py::value_error("a message holds at most " + std::to_string(control::kMaxMessageValues) + " values");
    msg.values[static_cast<std::size_t>(n++)] = v.cast<double>();
  }
  for (int k = n; k < msg.size; ++k) msg.values[static_cast<std::size_t>(k)] = 0.0;
  msg.size = n;
}

PyController::PyController(py::object obj, const control::RobotTask& task) : obj_(std::move(obj)), id_(task.id) {
  begin_ = obj_.attr("begin");
  round_ = obj_.attr("round");
  decide_ = obj_.attr("decide");
  if (py::hasattr(obj_, "max_rounds")) max_rounds_ = obj_.attr("max_rounds")().cast<int>();
  if (max_rounds_ < 1) throw py::value_error(Who(id_, "max_rounds") + " returned " + std::to_string(max_rounds_) + "; it must be >= 1");
}

PyController::~PyController() {
  py::gil_scoped_acquire gil;  // the simulation may be destroyed with the GIL released
  begin_ = round_ = decide_ = obj_ = py::object();
}

bool PyController::Begin(const control::ControlInput& in, control::Message& out) {
  py::gil_scoped_acquire gil;
  return ToMessage(begin_(in), out);
}

control::RoundOutput PyController::Round(int r, std::span<const control::Heard> heard, control::Message& out) {
  py::gil_scoped_acquire gil;
  py::list list(heard.size());
  for (std::size_t k = 0; k < heard.size(); ++k) {
    const control::Heard& h = heard[k];
    HeardCopy c{h.from, h.heard, h.fresh, h.step, h.round, std::nullopt};
    if (h.heard && h.msg) c.msg = *h.msg;
    list[k] = py::cast(std::move(c));
  }
  const py::object res = round_(r, list);
  if (res.is_none()) return {.converged = true, .change = 0.0, .send = false};
  if (!py::isinstance<RoundResult>(res))
    throw py::type_error(Who(id_, "round") + " must return a formsim.RoundOutput or None, not " +
                         py::repr(py::type::of(res)).cast<std::string>());
  const RoundResult& rr = res.cast<const RoundResult&>();
  return {.converged = rr.converged, .change = rr.change, .send = ToMessage(rr.message, out)};
}

control::Command PyController::Decide() {
  py::gil_scoped_acquire gil;
  const py::object res = decide_();
  if (py::isinstance<control::Command>(res)) return res.cast<control::Command>();
  if (py::isinstance<py::sequence>(res) && py::len(res) == 2) {
    const auto s = res.cast<py::sequence>();
    control::Command c;
    c.twist = {s[0].cast<double>(), s[1].cast<double>()};
    return c;
  }
  throw py::type_error(Who(id_, "decide") + " must return a formsim.Command or a (v, omega) pair, not " +
                       py::repr(py::type::of(res)).cast<std::string>());
}

control::Figures PyController::Report() const {
  py::gil_scoped_acquire gil;
  if (!py::hasattr(obj_, "report")) return {};
  const py::object res = obj_.attr("report")();
  control::Figures f;
  if (res.is_none()) return f;
  if (!py::isinstance<py::dict>(res))
    throw py::type_error(Who(id_, "report") + " must return a dict of figures or None, not " + py::repr(py::type::of(res)).cast<std::string>());
  for (auto kv : res.cast<py::dict>()) f.push_back(ToFigure(kv.first.cast<std::string>(), kv.second, id_));
  return f;
}

bool PyController::OnTaskChange(const control::RobotTask& task, const control::TaskChange& change) {
  py::gil_scoped_acquire gil;
  if (!py::hasattr(obj_, "on_task_change")) return false;
  const py::object res = obj_.attr("on_task_change")(task, change);
  if (!py::isinstance<py::bool_>(res))
    throw py::type_error(Who(id_, "on_task_change") + " must return True (taken over) or False (make the controller anew), not " +
                         py::repr(py::type::of(res)).cast<std::string>());
  return res.cast<bool>();
}

namespace {
// What the factory holds of Python: copies of the factory (the simulation keeps one to make a controller anew
// after a formation change) share it, and the last one lets it go with the GIL taken (a simulation may be
// destroyed with the GIL released).
struct FactoryState {
  py::object make;
  py::dict params;
  bool instances = false;
};
}  // namespace

runner::Simulation::ControllerFactory PythonFactory(py::object make, py::dict params) {
  const bool instances = py::isinstance<py::sequence>(make) && !py::isinstance<py::str>(make);
  std::shared_ptr<FactoryState> state(new FactoryState{std::move(make), std::move(params), instances}, [](FactoryState* s) {
    py::gil_scoped_acquire gil;
    delete s;
  });
  return [state](const control::RobotTask& task) -> std::unique_ptr<control::RobotController> {
    py::gil_scoped_acquire gil;  // also called between steps (a formation change), with the GIL released
    py::object obj;
    if (state->instances) {
      const auto seq = state->make.cast<py::sequence>();
      if (static_cast<int>(py::len(seq)) != task.team_size)
        throw py::value_error("controllers: " + std::to_string(py::len(seq)) + " instances for " + std::to_string(task.team_size) +
                              " robots");
      obj = seq[static_cast<std::size_t>(task.id)];
      obj.attr("task") = task;
      obj.attr("params") = state->params.attr("copy")();
    } else {
      obj = state->make(task, state->params.attr("copy")());
    }
    return std::make_unique<PyController>(std::move(obj), task);
  };
}

}  // namespace formsim::python
