"""The controller boundary for Python controllers (docs/controllers.md, "The contract"; issue 24): NaN and
Inf in a command or a message fail the run naming the robot, the control step, the time and the method; an
exception is raised again with its own type and formsim's message as a note; every stepping call after a
failure raises; formsim.run's `out` is a folder or an InputError, and nothing is written outside it."""
import json
import math
import os

import pytest

import formsim
from arc_follower import ArcFollower
from conftest import KINEMATIC, write_world


def short(tmp_path):
    return write_world(tmp_path, KINEMATIC, "short.yaml", [("duration: 45.0", "duration: 1.5")])


def bad_at_step(step, robot=1, decide=None, message=None, raise_in=None):
    """ArcFollower whose robot `robot` misbehaves on control step `step`."""

    class Bad(ArcFollower):
        def begin(self, inp):
            self._now = inp.step == step and self.task.id == robot
            if self._now and raise_in == "begin":
                raise KeyError("the controller's own")
            return super().begin(inp)

        def round(self, r, heard):
            out = super().round(r, heard)
            if self._now and message is not None:
                return formsim.RoundOutput(converged=True, message=message)
            return out

        def decide(self):
            if self._now and decide is not None:
                return decide
            return super().decide()

    return Bad


@pytest.mark.parametrize("decide, what", [
    ((math.nan, 0.0), "in Decide: its command's v is nan"),
    ((0.5, math.inf), "in Decide: its command's omega is inf"),
])
def test_non_finite_command_fails_the_run_naming_robot_step_time(tmp_path, decide, what):
    sim = formsim.Simulation(formsim.load_world(short(tmp_path)), bad_at_step(2, decide=decide))
    assert sim.run() is False
    assert sim.failed
    assert "controller failure: robot 'r2' at control step 2 (t = 0.3 s), " + what in sim.failure
    assert "physics" not in sim.failure
    assert math.isclose(sim.time, 0.3, abs_tol=1e-9)
    # Stepping after the failure raises, from every stepping call (step_until and run returned silently).
    for call in (sim.step, lambda: sim.step_until(1.0), sim.run):
        with pytest.raises(RuntimeError, match="this Simulation (failed|stopped)"):
            call()


def test_non_finite_message_fails_the_run(tmp_path):
    sim = formsim.Simulation(formsim.load_world(short(tmp_path)), bad_at_step(3, message=formsim.Message(math.nan, [])))
    sim.run()
    assert sim.failed
    assert "robot 'r2' at control step 3 (t = 0.45 s), in Round 1: its message's scalar is nan" in sim.failure


def test_an_exception_is_raised_again_with_a_note(tmp_path):
    sim = formsim.Simulation(formsim.load_world(short(tmp_path)), bad_at_step(2, raise_in="begin"))
    with pytest.raises(KeyError) as e:
        sim.run()
    assert any("formsim: controller failure: robot 'r2' at control step 2 (t = 0.3 s), in Begin: raised KeyError" in n
               for n in getattr(e.value, "__notes__", []))
    assert sim.failed and "in Begin" in sim.failure
    with pytest.raises(RuntimeError):
        sim.step_until(1.0)


def test_run_writes_failed_with_the_message(tmp_path):
    out = tmp_path / "run"
    r = formsim.run(short(tmp_path), out=out, controller=bad_at_step(2, decide=(math.nan, 0.0)))
    assert r.result["status"] == "failed"
    run = json.loads((out / "run.json").read_text())
    assert run["status"] == "failed"
    assert "robot 'r2' at control step 2 (t = 0.3 s), in Decide" in run["error"]
    assert not (out / "trace.csv").exists()  # only trace.csv.partial: nothing looks complete


@pytest.mark.parametrize("kind", ["empty", "a file"])
def test_out_must_be_a_folder(tmp_path, monkeypatch, kind):
    monkeypatch.chdir(tmp_path)
    world = formsim.load_world(short(tmp_path))
    out = ""
    if kind == "a file":
        out = tmp_path / "a_file"
        out.write_text("not a folder\n")
    before = sorted(os.listdir(tmp_path))
    with pytest.raises(formsim.InputError, match="out"):
        formsim.run(world, out=out)
    assert sorted(os.listdir(tmp_path)) == before  # ./run.json was overwritten by out=""
