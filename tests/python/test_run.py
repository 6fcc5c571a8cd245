"""formsim.run writes the CLI's run directory (byte-identical trace.csv), and read_run reads one back."""
import filecmp
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import formsim
from conftest import KINEMATIC, PAPER, SOURCE_DIR, write_world


@pytest.mark.parametrize("world", [PAPER, PAPER.parent / "paper_consensus_lossy.yaml"], ids=lambda p: p.stem)
def test_same_bytes_as_the_cli(world, cli, tmp_path):
    """The same world run from Python and from `formsim run` gives byte-identical trace.csv,
    formation.csv and summary.json except for its timing fields."""
    py = formsim.run(str(world), out=tmp_path / "py")
    p = subprocess.run([cli, "run", str(world), "--out", str(tmp_path / "cli"), "--progress", "off"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    for name in ("trace.csv", "formation.csv", "scene.json", "world.yaml"):
        assert filecmp.cmp(tmp_path / "py" / name, tmp_path / "cli" / name, shallow=False), name
    a, b = py.summary, json.loads((tmp_path / "cli" / "summary.json").read_text())
    for s in (a, b):  # machine-dependent figures (tools/world_digests.py VOLATILE)
        s.pop("real_time_factor")
        for key in ("time_per_step_us", "time_per_step_mean_us"):
            s["controller"].pop(key, None)
    assert a == b
    assert py.result["status"] == "complete" and py.run["status"] == "complete"


def test_result_is_the_outcome_the_files_were_printed_from(tmp_path):
    """formsim.run's .result is the runner's RunResult converted once: its summary and run dicts are what
    summary.json and run.json say, its failures those of run.json's expectations."""
    world = write_world(tmp_path, KINEMATIC, "k.yaml", [("duration: 45.0", "duration: 5.0")],
                        append="expect:\n  formation_rms_max: 1.0\n  y_e_rms_max: 0.000001\n  verdict: converged\n")
    run = formsim.run(world, out=tmp_path / "k")
    r = run.result
    assert r["summary"] == run.summary and r["run"] == run.run
    assert (r["status"], r["error"], r["steps"]) == ("complete", "", 1200)
    assert (r["sim_time"], r["wall_time"]) == (run.run["sim_time_s"], run.run["wall_time_s"])
    assert r["verdict"] == run.summary["verdict"]["status"] == run.run["verdict"]
    expectations = run.run["expectations"]
    assert [e["metric"] for e in expectations] == ["formation_rms_max", "y_e_rms_max", "verdict"]
    assert expectations[0]["passed"] and not expectations[1]["passed"]  # 1 um cross-track error: not in 5 s
    failed = [e["metric"] for e in expectations if not e["passed"]]
    assert len(r["expectation_failures"]) == len(failed)
    for metric, line in zip(failed, r["expectation_failures"]):
        assert f"expect: {metric} " in line, line


def test_sweep_report_metrics_agree_with_the_judged_expectations(tmp_path):
    """tools/sweep_report.py reads summary.json in another process: its columns named as the `expect:`
    metrics are the values the runner judged (run.json expectations[].measured); a settle time that never
    comes is "never" in run.json and empty in the report."""
    sys.path.insert(0, str(SOURCE_DIR / "tools"))
    import sweep_report
    lower = ["min_separation_m", "min_clearance_m"]  # lower bounds
    metrics = [name for name, _, _ in sweep_report.AGGREGATES] + ["not_converged_steps_max", "collisions_max"] + lower
    assert sorted(metrics + sweep_report.EVENT_METRICS) == sorted(m for m in sweep_report.UNITS)
    expect = "expect:\n" + "".join(f"  {m}: {0 if m in lower else 1000}\n" for m in metrics)
    for name, base in (("kinematic", KINEMATIC), ("lossy", PAPER.parent / "paper_consensus_lossy.yaml")):
        world = write_world(tmp_path, base, name + ".yaml", [("duration: 45.0", "duration: 12.0")], append=expect)
        run = formsim.run(world, out=tmp_path / name)
        ours = sweep_report.summary_metrics(run.summary)
        judged = {e["metric"]: e["measured"] for e in run.run["expectations"]}
        assert sorted(judged) == sorted(metrics)
        for m in metrics:
            assert ours.get(m) == (None if judged[m] == "never" else judged[m]), (name, m)


def test_read_run_tables(tmp_path):
    run = formsim.run(str(KINEMATIC), out=tmp_path / "k")
    n_robots, n_edges = 3, 2
    records = round(45.0 * 60) + 1  # trace_rate 60 Hz over 45 s, the final state included
    tr = run.trace
    assert len(tr) == n_robots * records
    assert {"tick", "t", "robot", "x", "y", "yaw", "est_x", "x_e", "y_e", "alpha_e"} <= set(tr.columns)
    assert tr["t"].iloc[-1] == 45.0
    assert len(run.formation) == n_edges * records
    assert list(run.formation.columns) == ["tick", "t", "edge", "i", "j", "s_ij", "desired", "error"]
    assert run.summary["world"] == "paper_three_robots_kinematic"
    assert run.run["status"] == "complete"
    assert isinstance(run.scene, dict)
    # the numbers are exactly the file's (round-trip parsing)
    first = open(os.path.join(run.path, "trace.csv")).readlines()[1].split(",")
    assert repr(float(tr["x"].iloc[0])) == repr(float(first[3]))
    # without pandas: NumPy structured arrays with the same values
    raw = formsim.read_run(run.path, use_pandas=False)
    assert isinstance(raw.trace, np.ndarray) and raw.trace.dtype.names[:3] == ("tick", "t", "robot")
    assert np.array_equal(raw.trace["x"], tr["x"].to_numpy())
    assert np.array_equal(raw.formation["error"], run.formation["error"].to_numpy())


def test_read_run_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        formsim.read_run(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="trace.csv"):
        formsim.read_run(tmp_path / "empty").trace


def test_plot_and_render(tmp_path):
    short = write_world(tmp_path, KINEMATIC, "short.yaml", [("duration: 45.0", "duration: 2.0")])
    run = formsim.run(short, out=tmp_path / "run")
    plots = run.plot(tmp_path / "plots", dpi=50)
    for png in ("path_errors.png", "separations.png", "trajectories.png"):
        assert os.path.getsize(os.path.join(plots, png)) > 1000, png
    frames = run.render(frames=tmp_path / "frames", args=["--width", "160", "--height", "120", "--fps", "5"])
    pngs = sorted(os.listdir(frames))
    assert len(pngs) == 11, pngs  # 2 s at 5 frames/s, both ends
    assert formsim.separations_figure(run, tmp_path / "sep.png") is not None
    assert os.path.getsize(tmp_path / "sep.png") > 1000


def _colour_pixels(png, rgb, tol=0.03, min_cover=0.3):
    """How many pixels of `png` show colour `rgb` (0..1 each) drawn over white with some coverage: on the
    segment from white to `rgb` (a thin or translucent line's anti-aliased pixels) within `tol`, at least
    `min_cover` of the way."""
    import matplotlib.image
    import numpy as np
    img = matplotlib.image.imread(png)[..., :3].reshape(-1, 3)
    d, u = 1.0 - img, 1.0 - np.asarray(rgb)
    k = d @ u / (u @ u)  # how far from white towards the colour
    off = np.linalg.norm(d - np.outer(k, u), axis=1)
    return int(((k >= min_cover) & (off <= tol)).sum())


def test_plots_mark_events(tmp_path):
    """A run with events: every time plot has a line at each event (a fault red, a formation change blue,
    tools/plot_run.py mark_events) and recovery.png exists; the same world without events has neither."""
    fault, change = (0.75, 0.12, 0.12), (0.12, 0.32, 0.70)
    events = ("events:\n  - {at: 0.5, robot_stop: {robot: r3}}\n"
              "  - at: 1.0\n    formation: {separations: [{i: r1, j: r2, separation: 0.7}]}\n")
    short = [("duration: 45.0", "duration: 2.0")]
    plain = formsim.run(write_world(tmp_path, KINEMATIC, "plain.yaml", short), out=tmp_path / "plain")
    marked = formsim.run(write_world(tmp_path, KINEMATIC, "ev.yaml", short, append=events), out=tmp_path / "ev")
    plain_dir = plain.plot(tmp_path / "plain_plots", dpi=50)
    marked_dir = marked.plot(tmp_path / "ev_plots", dpi=50)
    assert not os.path.exists(os.path.join(plain_dir, "recovery.png"))
    assert os.path.getsize(os.path.join(marked_dir, "recovery.png")) > 1000
    for png in ("separations.png", "path_errors.png"):
        a, b = os.path.join(plain_dir, png), os.path.join(marked_dir, png)
        # A line across a plot of ~200 px height at dpi 50: tens of pixels of its colour at least.
        assert _colour_pixels(a, fault) == 0 and _colour_pixels(a, change) == 0, png
        assert _colour_pixels(b, fault) >= 20 and _colour_pixels(b, change) >= 20, png


def test_progress_callback(tmp_path):
    seen = []
    formsim.run(str(KINEMATIC), out=tmp_path / "p", progress=seen.append)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen) and len(seen) >= 100


def test_world_overrides_rejected_for_world_objects(paper_world, tmp_path):
    with pytest.raises(ValueError):
        formsim.run(paper_world, out=tmp_path / "x", overrides={"seed": 2})
