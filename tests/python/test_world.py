"""load_world: a validated world, and bad input as formsim.InputError with exactly the CLI's messages."""
import pathlib
import subprocess

import pytest

import formsim
from conftest import PAPER, SOURCE_DIR, write_world

BAD_WORLDS = sorted((SOURCE_DIR / "tests" / "data" / "bad_worlds").glob("*.yaml"))


def test_paper_world_loads(paper_world):
    w = paper_world
    assert w.name == "paper_three_robots"
    assert w.robot_names == ["r1", "r2", "r3"]
    assert w.plant == "bullet"
    assert w.duration == 45.0
    assert w.dt == pytest.approx(1 / 240, abs=1e-15)
    assert w.controller_type == "nash_dmpc"
    assert w.controller_period == 0.15
    assert w.controller_class is None
    assert [(i, j) for i, j, _ in w.edges] == [(0, 1), (1, 2)]
    assert w.edges[0][2] == pytest.approx(0.5235987755982988, abs=1e-15)  # pi/6 [m]


@pytest.mark.parametrize("bad", BAD_WORLDS, ids=lambda p: p.stem)
def test_input_error_matches_cli(bad, cli, tmp_path):
    """str(InputError) is what `formsim run` prints on stderr (exit 2), every file:line:col line of it."""
    with pytest.raises(formsim.InputError) as err:
        formsim.load_world(str(bad))
    p = subprocess.run([cli, "run", str(bad), "--out", str(tmp_path / "out"), "--progress", "off"],
                       capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    errors = [line for line in p.stderr.splitlines() if not line.startswith("[")]  # not the [info] log lines
    assert str(err.value) == "\n".join(errors)
    diags = err.value.diagnostics
    assert len(diags) == len(str(err.value).splitlines())
    assert all(d["text"] in str(err.value) for d in diags)


def test_input_error_lists_every_problem(tmp_path):
    world = write_world(tmp_path, PAPER, "two_errors.yaml",
                        [("duration: 45.0", "duration: -1.0"), ("omega_r: 1.5", "omega_r: 0")])
    with pytest.raises(formsim.InputError) as err:
        formsim.load_world(world)
    lines = str(err.value).splitlines()
    assert len(lines) == 2, lines
    assert all(line.startswith(world + ":") and ": error: " in line for line in lines)
    assert {d["line"] for d in err.value.diagnostics} == {9, 15}  # the lines of duration and omega_r
    assert isinstance(err.value, ValueError)  # InputError is a ValueError: bad input


def test_missing_file_is_input_error(tmp_path):
    with pytest.raises(formsim.InputError, match="no_such_world.yaml"):
        formsim.load_world(str(tmp_path / "no_such_world.yaml"))


def test_python_controller_class_errors(tmp_path):
    base = PAPER
    no_class = write_world(tmp_path, base, "no_class.yaml", [("  period: 0.15", "  type: python\n  period: 0.15")])
    with pytest.raises(formsim.InputError, match=r"no_class.yaml:\d+:\d+: error: controller type 'python' needs 'class'"):
        formsim.load_world(no_class)
    bad_form = write_world(tmp_path, base, "bad_form.yaml",
                           [("  period: 0.15", "  type: python\n  class: nocolon\n  period: 0.15")])
    with pytest.raises(formsim.InputError, match=r"expected 'module:Class'"):
        formsim.load_world(bad_form)
    missing = write_world(tmp_path, base, "missing.yaml",
                          [("  period: 0.15", "  type: python\n  class: no_such_module_xyz:Ctl\n  period: 0.15")])
    with pytest.raises(formsim.InputError) as err:
        formsim.load_world(missing)
    assert "cannot import controller class 'no_such_module_xyz:Ctl'" in str(err.value)
    assert "[controller.class]" in str(err.value) or "controller.class" in str(err.value)
    wrong_type = write_world(tmp_path, base, "class_on_nash.yaml",
                             [("  period: 0.15", "  class: a:B\n  period: 0.15")])
    with pytest.raises(formsim.InputError, match="'class' belongs to controller type 'python'"):
        formsim.load_world(wrong_type)


def test_python_controller_in_cli_is_input_error(tmp_path, cli):
    """`formsim run` does not embed Python: type python is a bad-input error (exit 2) naming the key, and
    nothing is written."""
    (tmp_path / "ctl.py").write_text("import formsim\nclass C(formsim.Controller):\n    pass\n")
    world = write_world(tmp_path, PAPER, "py.yaml", [("  period: 0.15", "  type: python\n  class: ctl:C\n  period: 0.15")])
    assert formsim.load_world(world).controller_class.__name__ == "C"  # fine from Python
    out = tmp_path / "out"
    p = subprocess.run([cli, "run", world, "--out", str(out), "--progress", "off"], capture_output=True, text=True)
    assert p.returncode == 2
    assert "controller.type" in p.stderr and "runs only from Python" in p.stderr, p.stderr
    assert p.stderr.splitlines()[-1].startswith(world + ":")
    assert not out.exists()


def test_overrides(cli, tmp_path):
    """load_world's overrides are formsim run's --set: the same world, the same trace bytes."""
    w = formsim.load_world(str(PAPER), overrides={"seed": 3, "duration": 2.0, "robots[1].start.heading_error": 0.1})
    assert w.seed == 3 and w.duration == 2.0
    run = formsim.run(w, out=tmp_path / "py")
    p = subprocess.run([cli, "run", str(PAPER), "--out", str(tmp_path / "cli"), "--progress", "off", "--seed", "3",
                        "--set", "duration=2.0", "--set", "robots[1].start.heading_error=0.1"], capture_output=True, text=True)
    assert p.returncode in (0, 3), p.stderr  # 3: the world's expect: thresholds are not met in 2 s
    assert (tmp_path / "py" / "trace.csv").read_bytes() == (tmp_path / "cli" / "trace.csv").read_bytes()
    assert run.run["overrides"] and "seed" in str(run.run["overrides"])


def test_bad_overrides_name_the_override():
    with pytest.raises(formsim.InputError) as err:
        formsim.load_world(str(PAPER), overrides={"comms.loss": 2.0})
    assert str(err.value).startswith('overrides["comms.loss"]'), str(err.value)
    with pytest.raises(formsim.InputError, match=r'overrides\["robots\[7\]\.path_radius"\]'):
        formsim.load_world(str(PAPER), overrides={"robots[7].path_radius": 1.0})
