"""formsim from Python: step a formation-control world, read its state as NumPy arrays, write a
controller in Python, get runs as DataFrames.

    import formsim
    world = formsim.load_world("worlds/paper_three_robots.yaml", overrides={"seed": 3})
    sim = formsim.Simulation(world)            # the world's controller (or pass your own)
    sim.step_until(5.0)
    print(sim.time, sim.poses, sim.formation_errors)
    run = formsim.run(world, out="runs/x")     # the run directory `formsim run` writes
    run.trace.head()

The package is a thin layer over formsim's C++ library (the compiled module formsim._formsim): the same
simulation, controllers and run writer as the `formsim` command, so the same world gives the same bytes.
docs/python.md has the whole API.
"""
import os as _os

from . import _formsim
from ._formsim import (
    Command,
    ControlInput,
    DriveLimits,
    EdgeTask,
    Foot,
    Frame,
    Heard,
    InputError,
    MAX_MESSAGE_VALUES,
    Message,
    Path,
    Pose2,
    ReferenceMotion,
    RobotPath,
    RobotTask,
    RoundOutput,
    Simulation,
    Twist2,
    World,
    load_world,
    path_error,
    progress_gains,
    reference_at,
    set_log_level,
    wrap_angle,
)
from ._controller import Controller
from ._run import Run, read_run, TextProgress
from ._plotting import separations_figure

__version__ = _formsim.__version__

__all__ = [
    "Command", "ControlInput", "Controller", "DriveLimits", "EdgeTask", "Foot", "Frame", "Heard", "InputError",
    "MAX_MESSAGE_VALUES", "Message", "Path", "Pose2", "ReferenceMotion", "RobotPath", "RobotTask", "RoundOutput", "Run",
    "Simulation", "Twist2", "World", "load_world", "path_error", "progress_gains", "read_run", "reference_at", "run",
    "separations_figure", "set_log_level", "shipped_world", "wrap_angle",
    "__version__",
]


def shipped_world(name):
    """The path of a world shipped with formsim, e.g. shipped_world("paper_three_robots") (".yaml" optional).

    From a build tree: the source tree's worlds/; installed: <prefix>/share/formsim/worlds/.
    """
    from . import _paths
    if not name.endswith(".yaml"):
        name += ".yaml"
    path = _os.path.join(_paths.DATA_DIR, "worlds", name)
    if not _os.path.exists(path):
        raise FileNotFoundError(f"no shipped world '{name}' in {_os.path.dirname(path)}")
    return path


def run(world, out, controller=None, name="python", progress=False, overrides=None):
    """Runs a world to the end and writes its run directory exactly as `formsim run WORLD --out OUT` does
    (trace.csv, formation.csv, summary.json, run.json, scene.json, world.yaml; docs/run-directory.md).

    world:      a World (load_world) or the path of a world file (then loaded with `overrides`).
    out:        the output folder (created; an earlier run's outputs there are replaced).
    controller: None (the world's controller.type), or as for Simulation: a Controller class / factory
                callable(task, params), or a list of instances, one per robot; `name` labels it in
                run.json and summary.json.
    progress:   True (a line on stderr) or a callable(fraction in [0, 1]).

    Returns read_run(out), with the runner's outcome in .result (status, steps, verdict, ...).
    A Python controller's exception stops the run (run.json says "failed") and is raised here.
    """
    if not isinstance(world, World):
        world = load_world(_os.fspath(world), overrides or {})
    elif overrides:
        raise ValueError("overrides apply when the world is given as a path; load_world(path, overrides) instead")
    out = _os.fspath(out)
    result = _formsim._run(world, out, controller, name, progress)
    r = read_run(out)
    r.result = result
    return r
