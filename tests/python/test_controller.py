"""Controllers written in Python: the contract (they see beliefs, never the truth; determinism), the
same bytes as the same law in C++, errors that stop the run with the traceback, and the world-file form."""
import filecmp
import json
import os
import traceback

import numpy as np
import pytest

import formsim
from arc_follower import ArcFollower
from conftest import KINEMATIC, PAPER, write_world


class Recorder(ArcFollower):
    """ArcFollower that keeps every input it was given."""

    def __init__(self, task, params=None):
        super().__init__(task, params)
        self.inputs = []

    def begin(self, inp):
        self.inputs.append(inp)
        return super().begin(inp)


def test_controller_sees_beliefs_not_truth(short_paper):
    world = formsim.load_world(short_paper)
    made = []

    def factory(task, params):
        made.append(Recorder(task, params))
        return made[-1]

    sim = formsim.Simulation(world, factory)
    assert [c.task.id for c in made] == [0, 1, 2]
    assert [len(c.task.edges) for c in made] == [1, 2, 1]  # the chain r1-r2-r3
    sim.step_until(0.9)  # tick 216: the next step is a control step (every 36 ticks)
    beliefs, covariances, truth = sim.beliefs, sim.covariances, sim.poses
    sim.step()
    for i, c in enumerate(made):
        inp = c.inputs[-1]
        assert inp.t == pytest.approx(0.9, abs=1e-12)
        # what it is given: exactly the simulation's belief of this robot (an EKF estimate)...
        assert (inp.belief.x, inp.belief.y, inp.belief.yaw) == tuple(beliefs[i])
        assert np.array_equal(inp.covariance, covariances[i])
        # ... which is not the ground truth
        assert (inp.belief.x, inp.belief.y) != tuple(truth[i, :2])
        assert not any(hasattr(inp, a) for a in ("truth", "pose", "twist", "x", "y"))
    assert [inp.step for inp in made[0].inputs] == list(range(len(made[0].inputs)))


def test_estimate_bias_moves_the_true_circle(tmp_path):
    """A controller acting only on its belief: a +0.10 m bias in every robot's x estimate shifts where
    the robots really drive by -0.10 m in x (on the kinematic plant with ground-truth estimates)."""
    bias = 0.10  # [m]
    base = PAPER.parent / "paper_three_robots_kinematic.yaml"
    plain = write_world(tmp_path, base, "plain.yaml")
    text = open(plain).read()
    biased = tmp_path / "biased.yaml"
    biased.write_text(text.replace("    path_radius:", f"    estimate_bias: {{x: {bias}}}\n    path_radius:"))
    centres = []
    for w in (plain, str(biased)):
        sim = formsim.Simulation(formsim.load_world(w), ArcFollower)
        sim.step_until(30.0)
        xy = []
        while not sim.done:  # the last 15 s, settled: the circle each robot drives
            sim.step_until(sim.time + 0.05)
            xy.append(sim.poses[:, :2])
        centres.append([circle_centre(np.asarray(xy)[:, i]) for i in range(3)])
    shift = np.asarray(centres[1]) - np.asarray(centres[0])
    # measured -0.100000 m in x and |dy| < 1e-14 m for each robot (the kinematic plant with ground-truth
    # estimates is invariant under translation); margin 1 um for the circle fit's rounding
    assert np.allclose(shift[:, 0], -bias, atol=1e-6), shift
    assert np.allclose(shift[:, 1], 0.0, atol=1e-6), shift


def circle_centre(points):
    """Least-squares circle through points (K x 2): x^2 + y^2 + D x + E y + F = 0; the centre (-D/2, -E/2)."""
    a = np.column_stack([points, np.ones(len(points))])
    b = -(points ** 2).sum(axis=1)
    d, e, _ = np.linalg.lstsq(a, b, rcond=None)[0]
    return (-d / 2, -e / 2)


def test_deterministic_and_equal_to_the_cpp_plugin(tmp_path, plugin_library):
    """The Python port of examples/controllers/proportional_follower.cpp gives the plug-in's trace bytes,
    and two Python runs give the same bytes."""
    world = formsim.load_world(str(PAPER))
    a = formsim.run(world, out=tmp_path / "py_a", controller=ArcFollower)
    b = formsim.run(world, out=tmp_path / "py_b", controller=ArcFollower)
    plugin_world = write_world(tmp_path, PAPER, "plugin.yaml",
                               [("  period: 0.15", f"  type: plugin\n  library: {plugin_library}\n  period: 0.15")])
    c = formsim.run(plugin_world, out=tmp_path / "plugin")
    for name in ("trace.csv", "formation.csv"):
        assert filecmp.cmp(os.path.join(a.path, name), os.path.join(b.path, name), shallow=False), name
        assert filecmp.cmp(os.path.join(a.path, name), os.path.join(c.path, name), shallow=False), name
    assert a.summary["controller"]["type"] == "python" and c.summary["controller"]["type"] == "plugin"
    assert a.summary["verdict"]["status"] == "converged"


class Exploding(ArcFollower):
    def decide(self):
        if self.task.id == 1 and self.sigma > 0.5:
            raise ZeroDivisionError("robot 2 gave up")
        return super().decide()


def test_exception_stops_the_run_with_traceback(short_paper):
    sim = formsim.Simulation(formsim.load_world(short_paper), Exploding)
    with pytest.raises(ZeroDivisionError, match="robot 2 gave up") as err:
        sim.step_until(3.0)
    frames = [f.name for f in traceback.extract_tb(err.value.__traceback__)]
    assert "decide" in frames  # the controller's own frame is in the traceback
    assert 0.0 < sim.time < 3.0
    assert "ZeroDivisionError" in sim.stopped or "robot 2 gave up" in sim.stopped
    with pytest.raises(RuntimeError, match="stopped"):
        sim.step()
    assert sim.poses.shape == (3, 3)  # still readable


def test_exception_in_formsim_run_marks_the_run_failed(short_paper, tmp_path):
    out = tmp_path / "failed"
    with pytest.raises(ZeroDivisionError):
        formsim.run(short_paper, out=out, controller=Exploding)
    run = json.loads((out / "run.json").read_text())
    assert run["status"] == "failed" and "robot 2 gave up" in run["error"]


@pytest.mark.parametrize("bad, error", [
    ("return 'fast'", TypeError),                              # not a Command
    ("return formsim.Message(values=range(17))", ValueError),  # 17 > 16 values
])
def test_bad_return_values_raise(short_paper, bad, error):
    src = f"class Bad(ArcFollower):\n    def decide(self):\n        {bad}\n"
    ns = {"ArcFollower": ArcFollower, "formsim": formsim}
    exec(src, ns)
    sim = formsim.Simulation(formsim.load_world(short_paper), ns["Bad"])
    with pytest.raises(error):
        sim.step()


class Reporting(ArcFollower):
    """ArcFollower reporting one figure of each kind, valued robot id + 1."""

    def report(self):
        v = self.task.id + 1
        return {"summed": v, "sum": (v, "sum"), "mean": (v, "mean"), "max": (v, "max"), "min": [v, "min"]}


def test_report_figures_are_made_over_the_team(tmp_path):
    """Robots 0, 1, 2 report 1, 2, 3: the team's figures are 6 (summed, the default), 2 (mean), 3 (max) and
    1 (min), in summary.json and in sim.controller_figures."""
    short = write_world(tmp_path, KINEMATIC, "short.yaml", [("duration: 45.0", "duration: 1.0")])
    want = {"summed": 6.0, "sum": 6.0, "mean": 2.0, "max": 3.0, "min": 1.0}
    run = formsim.run(short, out=tmp_path / "run", controller=Reporting, name="reporting")
    assert run.summary["controller"]["reporting"] == want
    sim = formsim.Simulation(formsim.load_world(short), Reporting)
    sim.run()
    assert sim.controller_figures == want


@pytest.mark.parametrize("figure, error, match", [
    ((1.0, "average"), ValueError, "aggregate must be one of sum, mean, max, min, not 'average'"),
    ((1.0, "max", 2), ValueError, "a number or a .number, aggregate. pair"),
    ("many", TypeError, "figure 'x' must be a number"),
])
def test_bad_report_figures_raise(tmp_path, figure, error, match):
    short = write_world(tmp_path, KINEMATIC, "short.yaml", [("duration: 45.0", "duration: 0.5")])

    class Bad(ArcFollower):
        def report(self):
            return {"x": figure}

    sim = formsim.Simulation(formsim.load_world(short), Bad)
    sim.run()
    with pytest.raises(error, match=match):
        sim.controller_figures
    with pytest.raises(error, match=match):  # formsim.run: raised at the end, run.json says failed
        formsim.run(short, out=tmp_path / "bad", controller=Bad)
    assert json.loads((tmp_path / "bad" / "run.json").read_text())["status"] == "failed"


def test_instances_and_world_file_class(tmp_path):
    world = formsim.load_world(str(PAPER.parent / "paper_three_robots_kinematic.yaml"))
    instances = [ArcFollower.__new__(ArcFollower) for _ in range(3)]

    class Late(ArcFollower):  # instances made before the task is known: the simulation sets .task
        def __init__(self):
            formsim.Controller.__init__(self)

        def begin(self, inp):
            if not hasattr(self, "hint"):
                ArcFollower.__init__(self, self.task, self.params)
            return super().begin(inp)

    instances = [Late() for _ in range(3)]
    sim = formsim.Simulation(world, instances)
    assert [c.task.id for c in instances] == [0, 1, 2]
    sim.step_until(2.0)
    with pytest.raises(ValueError, match="2 instances for 3 robots"):
        formsim.Simulation(world, instances[:2])
    # the world file names the class; params come from controller.params
    here = os.path.dirname(os.path.abspath(__file__))
    wf = write_world(tmp_path, PAPER.parent / "paper_three_robots_kinematic.yaml", "py_ctl.yaml",
                     [("  period: 0.15", "  type: python\n  class: arc_follower:ArcFollower\n  params: {k_arc: 2.0}\n  period: 0.15")])
    w = formsim.load_world(wf)
    assert w.controller_type == "python" and w.controller_class is ArcFollower
    s = formsim.Simulation(w)
    s.step_until(0.2)
    assert s.controller_type == "python"
    del here


def test_iterative_controller_rounds(short_paper):
    """max_rounds() > 1 and converged=False run several exchange rounds per step, as the Nash rounds do."""

    class Iterating(ArcFollower):
        def max_rounds(self):
            return 4

        def round(self, r, heard):
            super().round(r, heard)
            return formsim.RoundOutput(converged=r >= 3, change=1.0 / r, message=self.sigma)

    sim = formsim.Simulation(formsim.load_world(short_paper), Iterating)
    sim.step_until(1.0)
    assert sim.control["last_rounds"] == 3 and sim.control["rounds_max"] == 3


class TaskTaker(ArcFollower):
    """ArcFollower that records the formation changes it is told of; robot 2 (id 1) does not take them over."""
    told = []
    made = []

    def __init__(self, task, params=None):
        super().__init__(task, params)
        TaskTaker.made.append(task.id)

    def on_task_change(self, task, change):
        TaskTaker.told.append((task.id, change.t, change.neighbours, [e.separation for e in task.edges]))
        if task.id == 1:
            return False  # made anew from the class, for the new task
        return super().on_task_change(task, change)


def test_a_formation_change_is_told_through_on_task_change(tmp_path):
    """A world's formation change reaches the Python controllers whose edges changed (docs/events.md), with
    their whole new task; one that returns False is made anew; a fault (robot_stop) is not announced."""
    events = ("events:\n  - {at: 0.5, robot_stop: {robot: r3}}\n"
              "  - at: 1.01\n    formation: {separations: [{i: r1, j: r2, separation: 0.7}]}\n")
    world = write_world(tmp_path, KINEMATIC, "ev.yaml", [("duration: 45.0", "duration: 2.0")], append=events)
    TaskTaker.told, TaskTaker.made = [], []
    run = formsim.run(world, out=tmp_path / "ev", controller=TaskTaker)
    assert run.run["status"] == "complete"
    assert TaskTaker.made == [0, 1, 2, 1]  # three at the start, robot 2 again for its new task
    told = sorted(TaskTaker.told)
    assert [t[0] for t in told] == [0, 1]  # r3's edge (r2 - r3) did not change; its stop is not announced
    assert told[0][1] == pytest.approx(1.01, abs=1e-2) and not told[0][2]
    assert told[0][3] == [pytest.approx(0.7)]
    assert told[1][3][0] == pytest.approx(-0.7)  # seen from r2: s^R_21 = -s^R_12
    events = run.summary["events"]
    assert [e["action"] for e in events] == ["robot_stop", "formation"] and all(e["applied"] for e in events)


def test_a_python_controller_gets_the_map(tmp_path):
    """The task carries every static obstacle's footprint in the world frame (docs/obstacles.md, "What a
    controller knows") and the robot's own footprint in its body frame: the same shapes the world file gives."""
    # A 1 x 0.4 m box at (5, 1) turned 90 deg, and a 0.25 m pillar at (-4, 3): far from the paper's circles.
    obstacles = ("obstacles:\n"
                 "  - {name: crate, kind: box, size: [1.0, 0.4, 0.5], pose: {x: 5.0, y: 1.0, yaw: 1.5707963267948966}}\n"
                 "  - {name: pillar, kind: cylinder, radius: 0.25, position: [-4.0, 3.0]}\n")
    world = write_world(tmp_path, KINEMATIC, "map.yaml", [("duration: 45.0", "duration: 0.3")], append=obstacles)
    made = []

    def factory(task, params):
        made.append(ArcFollower(task, params))
        return made[-1]

    formsim.Simulation(formsim.load_world(world), factory).step_until(0.3)
    assert len(made) == 3
    for c in made:
        crate, pillar = c.task.obstacles
        # The box turned by 90 deg: 0.4 m along x and 1.0 m along y about (5, 1).
        xs, ys = [v[0] for v in crate.vertices], [v[1] for v in crate.vertices]
        assert len(crate.vertices) == 4 and crate.radius == 0.0
        assert min(xs) == pytest.approx(4.8, abs=1e-9) and max(xs) == pytest.approx(5.2, abs=1e-9)
        assert min(ys) == pytest.approx(0.5, abs=1e-9) and max(ys) == pytest.approx(1.5, abs=1e-9)
        assert crate.distance_to(5.0, 3.0) == pytest.approx(1.5, abs=1e-9)
        # The pillar: a point with a radius, or a polygon about it; either way 0.25 m from its axis.
        assert pillar.distance_to(-4.0, 4.0) == pytest.approx(0.75, abs=0.25 * 0.02)
        assert pillar.distance_to(-4.0, 3.0) <= 0.0
        # Its own footprint, in the body frame: about the origin, the diffbot's size (< 0.5 m across).
        own = c.task.footprint
        assert own.distance_to(0.0, 0.0) <= 0.0 and own.distance_to(1.0, 0.0) > 0.5
