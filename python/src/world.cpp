// formsim.InputError, formsim.World and formsim.load_world: a world file validated and prepared exactly as
// `formsim run` prepares it (runner::Prepare), with the CLI's messages for bad input.
#include <pybind11/stl.h>

#include <filesystem>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "formsim/runner/controller_registry.hpp"
#include "formsim/runner/controllers.hpp"
#include "formsim/runner/runner.hpp"

namespace formsim::python {
namespace {

PyObject* g_input_error = nullptr;  // the formsim.InputError type (a reference held for the process's life)

py::dict Diag(const Diagnostic& d) {
  py::dict x;
  x["file"] = d.where.file;
  x["line"] = d.where.line;
  x["column"] = d.where.column;
  x["key"] = d.where.key;
  x["message"] = d.message;
  x["text"] = d.Format();
  return x;
}

// A Python value of an override as YAML text (JSON is YAML): True -> true, 0.2 -> 0.2, [1, 2] -> [1, 2].
std::string YamlText(const py::handle& v) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  return py::module_::import("json").attr("dumps")(v).cast<std::string>();
}

// `overrides` in order, each checked by the grammar of `formsim run --set` and named in messages as
// overrides["KEY"] (the CLI names its flag, --set KEY=VALUE).
std::vector<scenario::Override> Overrides(const py::dict& overrides) {
  std::vector<scenario::Override> list;
  for (auto kv : overrides) {
    const std::string key = py::str(kv.first).cast<std::string>();
    list.push_back(scenario::ParseOverride(key + "=" + YamlText(kv.second), {"overrides[\"" + key + "\"]", 0, 0, ""}));
  }
  return list;
}

// `controller: {type: python, class: module:Class}`: imports the module (the world file's folder first on
// sys.path while importing) and returns the class. A failed import is an input error at `class`.
py::object ImportControllerClass(const scenario::Scenario& sc) {
  const std::string& spec = sc.controller.python_class;
  const std::string module = spec.substr(0, spec.find(':')), name = spec.substr(spec.find(':') + 1);
  py::list path = py::module_::import("sys").attr("path");
  const std::string dir = std::filesystem::absolute(sc.file).parent_path().string();
  path.insert(0, dir);
  SourceLocation where = sc.controller.class_location;
  where.key = "controller.class";
  try {
    py::object cls = py::module_::import(module.c_str()).attr(name.c_str());
    path.attr("remove")(dir);
    if (!PyCallable_Check(cls.ptr())) throw InputError(where, "controller class '" + spec + "' is not callable");
    return cls;
  } catch (py::error_already_set& e) {
    path.attr("remove")(dir);
    throw InputError(where, "cannot import controller class '" + spec + "': " + std::string(py::str(e.value())) + " (" +
                                std::string(py::str(e.type().attr("__name__"))) + ")");
  }
}

std::shared_ptr<PyWorld> LoadWorld(const std::string& path, const py::dict& overrides) {
  try {
    auto w = std::make_shared<PyWorld>();
    w->prepared = std::make_shared<const runner::PreparedWorld>(runner::Prepare(path, Overrides(overrides)));
    const scenario::Scenario& sc = w->prepared->scenario;
    w->controller_class = sc.controller.enabled && runner::ControllerTypeOf(sc).door == runner::ControllerDoor::kPython ? ImportControllerClass(sc) : py::none();
    return w;
  } catch (const InputError& e) {
    RaiseInputError(e);
  }
}

py::list Edges(const scenario::Scenario& sc) {
  py::list l;
  for (const auto& e : sc.formation.edges) l.append(py::make_tuple(e.i, e.j, e.separation));
  return l;
}

py::list Warnings(const runner::PreparedWorld& pw) {
  py::list l;
  for (const auto& w : pw.scenario.warnings) l.append(w);
  for (const auto& m : pw.models)
    for (const auto& w : m.warnings) l.append(w);
  for (const auto& w : pw.warnings) l.append(w.Format());
  return l;
}

}  // namespace

void RaiseInputError(const InputError& e) {
  py::list diags;
  for (const auto& d : e.diagnostics()) diags.append(Diag(d));
  py::object exc = py::reinterpret_borrow<py::object>(g_input_error)(e.what());
  exc.attr("diagnostics") = diags;
  PyErr_SetObject(g_input_error, exc.ptr());
  throw py::error_already_set();
}

void BindErrors(py::module_& m) {
  static py::exception<InputError> type(m, "InputError", PyExc_ValueError);
  type.doc() =
      "Bad input (world file, URDF, overrides): str(e) lists every problem as 'file:line:col: error: ...', one per "
      "line, exactly as `formsim run` prints them; e.diagnostics holds them as dicts (file, line, column, key, "
      "message, text).";
  g_input_error = type.inc_ref().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      try {
        RaiseInputError(e);
      } catch (py::error_already_set& set) {
        set.restore();
      }
    }
  });
}

void BindWorld(py::module_& m) {
  py::class_<PyWorld, std::shared_ptr<PyWorld>>(m, "World",
                                                 "A validated world (formsim.load_world): the scenario and every robot's "
                                                 "model, loaded as `formsim run` loads them. Immutable; one World may feed "
                                                 "many Simulations.")
      .def_property_readonly("file", [](const PyWorld& w) { return w.prepared->scenario.file; }, "the world file's path")
      .def_property_readonly("name", [](const PyWorld& w) { return w.prepared->scenario.name; })
      .def_property_readonly("seed", [](const PyWorld& w) { return w.prepared->scenario.seed; })
      .def_property_readonly("duration", [](const PyWorld& w) { return w.prepared->scenario.duration; }, "[s]")
      .def_property_readonly("dt", [](const PyWorld& w) { return w.prepared->scenario.physics.dt; }, "physics step [s]")
      .def_property_readonly("plant", [](const PyWorld& w) { return std::string(scenario::ToString(w.prepared->scenario.plant)); }, "'bullet' or 'unicycle'")
      .def_property_readonly("robot_names", [](const PyWorld& w) {
        std::vector<std::string> n;
        for (const auto& r : w.prepared->scenario.robots) n.push_back(r.name);
        return n;
      })
      .def_property_readonly("edges", [](const PyWorld& w) { return Edges(w.prepared->scenario); },
                             "formation edges as (i, j, s^R_ij [m]), robot indices 0-based")
      .def_property_readonly("controller_type", [](const PyWorld& w) {
        const auto& c = w.prepared->scenario.controller;
        return c.enabled ? c.type : std::string("scripted");
      })
      .def_property_readonly("controller_period", [](const PyWorld& w) { return w.prepared->scenario.controller.period; }, "T [s]")
      .def_property_readonly("controller_params", [](const PyWorld& w) { return w.prepared->scenario.controller.params; },
                             "the world's controller.params (dict of numbers)")
      .def_property_readonly("controller_class", [](const PyWorld& w) { return w.controller_class; },
                             "type: python - the class the world file names (imported), else None")
      .def_property_readonly("warnings", [](const PyWorld& w) { return Warnings(*w.prepared); },
                             "the pre-run checks' warnings, as `formsim run` logs them")
      .def("__repr__", [](const PyWorld& w) {
        return "<formsim.World '" + w.prepared->scenario.name + "' from " + w.prepared->scenario.file + ">";
      });
  m.def("load_world", &LoadWorld, py::arg("path"), py::arg("overrides") = py::dict(),
        "load_world(path, overrides={}) -> World\n\n"
        "Parses and validates the world file at `path` and loads its robots' URDFs, as `formsim run` does.\n"
        "`overrides` maps dotted keys to values, as `formsim run --set KEY=VALUE` (e.g. {'comms.loss': 0.2,\n"
        "'seed': 3, 'robots[1].start.yaw': 0.1}); a value is given as YAML text (str) or a Python value (its\n"
        "JSON). With `controller: {type: python, class: module:Class}` the class is imported here (the world\n"
        "file's folder first on sys.path).\n\n"
        "Raises formsim.InputError listing every problem as 'file:line:col: error: ...'.");
}

}  // namespace formsim::python
