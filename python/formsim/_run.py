"""read_run(dir): a formsim run directory (docs/run-directory.md) as Python objects - trace and formation
tables (pandas DataFrames when pandas is installed, NumPy structured arrays otherwise), summary and run
metadata (dicts), and render()/plot() through the formsim command."""
import json
import os
import subprocess
import sys

try:  # pandas is optional: without it the tables are NumPy structured arrays
    import pandas as _pd
except ImportError:  # pragma: no cover - Debian's python3-pandas is installed by tools/install-deps.sh
    _pd = None


def _cli():
    """The formsim command: $FORMSIM_CLI, else the one this package was built or installed with."""
    env = os.environ.get("FORMSIM_CLI")
    if env:
        return env
    from . import _paths
    return _paths.CLI


def _find(run_dir, name):
    path = os.path.join(run_dir, name)
    if os.path.exists(path):
        return path
    if os.path.exists(path + ".partial"):  # an interrupted or failed run keeps what it recorded
        return path + ".partial"
    raise FileNotFoundError(f"{path}: no such file (is {run_dir} a formsim run directory?)")


def _read_table(path, use_pandas):
    if use_pandas and _pd is not None:
        # round_trip: every value exactly as written (the default fast parser may be 1 ulp off)
        return _pd.read_csv(path, float_precision="round_trip")
    import numpy as np
    return np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")


class Run:
    """A run directory read back. Tables and dicts load on first use.

    .trace      trace.csv: one row per robot per record tick (tick, t, robot, x, y, yaw, ..., est_x, ...,
                x_e, y_e, alpha_e, ...); SI units, radians
    .formation  formation.csv: one row per edge per record tick (tick, t, edge, i, j, s_ij, desired, error)
    .summary    summary.json (dict)      .run   run.json (dict)      .scene  scene.json (dict)
    .result     formsim.run's outcome (status, steps, verdict, ...) when made by formsim.run, else None
    .render(video=...)  and  .plot(out_dir)  call the formsim command (`formsim render` / `formsim plot`).
    """

    def __init__(self, path, use_pandas=True):
        self.path = os.fspath(path)
        if not os.path.isdir(self.path):
            raise FileNotFoundError(f"{self.path}: not a directory")
        self._use_pandas = use_pandas
        self._cache = {}
        self.result = None

    def _table(self, name):
        if name not in self._cache:
            self._cache[name] = _read_table(_find(self.path, name), self._use_pandas)
        return self._cache[name]

    def _json(self, name):
        if name not in self._cache:
            with open(_find(self.path, name), encoding="utf-8") as f:
                self._cache[name] = json.load(f)
        return self._cache[name]

    @property
    def trace(self):
        """trace.csv as a DataFrame (or NumPy structured array without pandas)."""
        return self._table("trace.csv")

    @property
    def formation(self):
        """formation.csv as a DataFrame (or NumPy structured array without pandas)."""
        return self._table("formation.csv")

    @property
    def summary(self):
        """summary.json as a dict."""
        return self._json("summary.json")

    @property
    def run(self):
        """run.json as a dict (status, world, controller, timing, warnings, ...)."""
        return self._json("run.json")

    @property
    def scene(self):
        """scene.json as a dict (the robots' shapes and paths the renderer draws)."""
        return self._json("scene.json")

    def render(self, video=None, frames=None, args=(), check=True):
        """Renders the run with `formsim render DIR` (OSMesa, ffmpeg): video="x.mp4" writes an MP4,
        frames="dir" PNG frames; args: further flags of `formsim render` (e.g. ["--width", "640"]).
        Returns the video path (or the frames folder)."""
        if video is None and frames is None:
            raise ValueError("render: give video='x.mp4' or frames='folder'")
        cmd = [_cli(), "render", self.path, "--progress", "off"]
        if video is not None:
            cmd += ["--video", os.fspath(video)]
        if frames is not None:
            cmd += ["--frames", os.fspath(frames)]
        subprocess.run(cmd + [str(a) for a in args], check=check)
        return os.fspath(video) if video is not None else os.fspath(frames)

    def plot(self, out_dir=None, dpi=None, check=True):
        """Writes the standard plots (path_errors.png, separations.png, trajectories.png,
        estimation_error.png) with `formsim plot DIR --out out_dir` (default DIR/plots), using this
        interpreter for matplotlib. Returns the folder."""
        out_dir = os.fspath(out_dir) if out_dir is not None else os.path.join(self.path, "plots")
        cmd = [_cli(), "plot", self.path, "--out", out_dir, "--python", sys.executable]
        if dpi is not None:
            cmd += ["--dpi", str(dpi)]
        subprocess.run(cmd, check=check)
        return out_dir

    def __repr__(self):
        return f"<formsim.Run {self.path}>"


def read_run(path, use_pandas=True):
    """Reads a run directory written by `formsim run` or formsim.run: returns a Run (.trace, .formation,
    .summary, .run, .render(), .plot()). use_pandas=False gives NumPy structured arrays."""
    return Run(path, use_pandas)


class TextProgress:
    """progress=True: prints 'run: NN %' on stderr as a run advances (every 10 %)."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.last = -1

    def __call__(self, fraction):
        pct = int(fraction * 100) // 10 * 10
        if pct != self.last:
            self.last = pct
            print(f"run: {pct} %", file=self.stream, flush=True)
