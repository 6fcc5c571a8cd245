#!/usr/bin/python3
"""Plots of a formsim run directory, like the paper's Figs. 5-9.

    /usr/bin/python3 tools/plot_run.py RUNDIR [--out DIR] [--dpi N]

Reads run.json, scene.json, trace.csv and formation.csv (docs/run-directory.md) and writes, each
atomically (NAME.partial, then renamed):
  path_errors.png        x_e, y_e, alpha_e of every robot against time
  separations.png        s_ij of every formation edge against time with its desired value, and the error
  trajectories.png       XY paths with start and end markers over the reference paths (and the base path)
  estimation_error.png   position and heading error of each robot's estimate against time
  recovery.png           (worlds with events) the formation error max |s_ij - s^R_ij| over the edges in force,
                         on a log axis with the 1 cm tolerance
Worlds with events (scene.json events[], docs/events.md): every time axis has a line at each event (red: a
fault, blue: a formation change) with its label.
Exit codes: 0 done, 2 bad input (missing file, other format version, missing column), 1 other failure.
Needs Debian's python3-matplotlib and python3-numpy.
"""
import argparse
import json
import math
import os
import sys

FORMAT_VERSION = 1
MAX_POINTS = 20000  # per plotted series; longer series are thinned evenly


class InputError(Exception):
    pass


def fail(path, msg):
    raise InputError(f"{path}: error: {msg}")


def find(run_dir, name, required=True):
    path = os.path.join(run_dir, name)
    if os.path.exists(path):
        return path
    if os.path.exists(path + ".partial"):
        print(f"{path}.partial: warning: the run did not finish; plotting what was recorded", file=sys.stderr)
        return path + ".partial"
    if required:
        fail(path, "missing")
    return None


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        fail(path, f"cannot read JSON: {e}")
    version = data.get("format_version")
    if version != FORMAT_VERSION:
        fail(path, f"format_version {version} is not supported (this formsim reads version {FORMAT_VERSION})")
    return data


def read_csv(path, np):
    try:
        with open(path, encoding="utf-8") as f:
            header = f.readline().strip().split(",")
        if header == [""]:
            fail(path, "empty file (no header row)")
        data = np.genfromtxt(path, delimiter=",", skip_header=1, dtype=float, filling_values=np.nan,
                             invalid_raise=True, ndmin=2)
    except ValueError as e:
        fail(path, f"malformed CSV: {e}")
    if data.size == 0:
        fail(path, "no rows")
    return {name: data[:, i] for i, name in enumerate(header)}


def need(table, path, *columns):
    for c in columns:
        if c not in table:
            fail(path, f"missing column '{c}'")


def thin(*arrays):
    n = len(arrays[0])
    step = max(1, math.ceil(n / MAX_POINTS))
    return [a[::step] for a in arrays]


def save(fig, out_dir, name, dpi):
    path = os.path.join(out_dir, name)
    partial = path + ".partial"
    fig.savefig(partial, format="png", dpi=dpi)
    os.replace(partial, path)
    print(f"wrote {path}")


def mark_events(axes, events, label=True):
    """A vertical line at each event of scene.json (red: a fault, blue: a formation change), its label on the
    first of `axes`."""
    for ax in axes:
        for e in events:
            ax.axvline(e["t"], color=(0.75, 0.12, 0.12) if e.get("fault", True) else (0.12, 0.32, 0.70),
                       linestyle="-.", linewidth=1.0, alpha=0.8, zorder=0.5)
    if label and events and axes:
        ax = axes[0]
        for e in events:
            ax.annotate(e.get("label", e.get("action", "")), xy=(e["t"], 1.0), xycoords=("data", "axes fraction"),
                        xytext=(2, -2), textcoords="offset points", rotation=90, va="top", ha="left", fontsize=8,
                        color=(0.75, 0.12, 0.12) if e.get("fault", True) else (0.12, 0.32, 0.70))


def with_gaps(np, t, *series):
    """NaN between samples more than 1.5 recording intervals apart (an edge out of the formation for a while),
    so that the plot does not join across the gap."""
    if len(t) < 3:
        return (t,) + series
    step = np.median(np.diff(t))
    cut = np.nonzero(np.diff(t) > 1.5 * step)[0]
    if not len(cut):
        return (t,) + series
    out = [np.insert(np.asarray(a, dtype=float), cut + 1, np.nan) for a in (t,) + series]
    return tuple(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--out", help="output directory (default RUN_DIR/plots)")
    ap.add_argument("--dpi", type=int, default=150)
    args = ap.parse_args()

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as e:
        print(f"plot_run.py: error: {e} (install the Debian packages python3-matplotlib python3-numpy "
              f"and run with /usr/bin/python3)", file=sys.stderr)
        return 2

    run_dir = args.run_dir
    if not os.path.isdir(run_dir):
        fail(run_dir, "no such run directory")
    run = read_json(find(run_dir, "run.json"))
    scene_path = find(run_dir, "scene.json")
    scene = read_json(scene_path)
    trace_path = find(run_dir, "trace.csv")
    trace = read_csv(trace_path, np)
    need(trace, trace_path, "t", "robot", "x", "y", "yaw")
    form_path = find(run_dir, "formation.csv", required=False) if scene.get("edges") else None
    form = read_csv(form_path, np) if form_path else None
    if form is not None:
        need(form, form_path, "t", "edge", "s_ij", "error")

    out_dir = args.out or os.path.join(run_dir, "plots")
    try:
        os.makedirs(out_dir, exist_ok=True)
        probe = os.path.join(out_dir, ".formsim-write-test")
        open(probe, "w").close()
        os.remove(probe)
    except OSError as e:
        fail(out_dir, f"cannot write plots here: {e.strerror}")

    plt.rcParams.update({
        "figure.figsize": (9.0, 6.2), "font.size": 10.5, "axes.titlesize": 12, "axes.titleweight": "bold",
        "axes.labelsize": 10.5, "axes.grid": True, "grid.alpha": 0.35, "grid.linestyle": "-",
        "axes.spines.top": False, "axes.spines.right": False, "legend.frameon": True, "legend.framealpha": 0.9,
        "legend.fontsize": 9.5, "lines.linewidth": 1.6, "figure.dpi": 100, "figure.constrained_layout.use": True,
    })
    robots = scene.get("robots", [])
    names = {r["id"]: r.get("name", f"r{r['id'] + 1}") for r in robots}
    colors = {r["id"]: tuple(r.get("color", (0.4, 0.4, 0.4))) for r in robots}
    ids = sorted(int(i) for i in np.unique(trace["robot"]))
    per = {}
    for k in ids:
        rows = trace["robot"] == k
        per[k] = {c: v[rows] for c, v in trace.items()}
    events = scene.get("events", [])
    world = os.path.basename(run.get("world_file", "")) or os.path.basename(os.path.abspath(run_dir))
    subtitle = f"{world}  ·  seed {run.get('seed', '?')}  ·  dt {run.get('dt_s', float('nan')):.4g} s"

    # 1. Path-following errors.
    if all(c in trace for c in ("x_e", "y_e", "alpha_e")):
        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(9.0, 7.2))
        labels = [("x_e", r"$x_e$ [m]"), ("y_e", r"$y_e$ [m]"), ("alpha_e", r"$\alpha_e$ [rad]")]
        for ax, (col, label) in zip(axes, labels):
            for k in ids:
                t, v = thin(per[k]["t"], per[k][col])
                ax.plot(t, v, color=colors.get(k), label=names.get(k, str(k)))
            ax.axhline(0.0, color="0.3", linewidth=0.8)
            ax.set_ylabel(label)
        mark_events(list(axes), events)
        axes[0].set_title("Path-following errors")
        axes[0].legend(loc="upper right", ncol=min(len(ids), 6))
        axes[-1].set_xlabel("time t [s]")
        fig.suptitle(subtitle, fontsize=9, color="0.35")
        fig.align_ylabels(axes)
        save(fig, out_dir, "path_errors.png", args.dpi)
        plt.close(fig)

    # 2. Arc separations of every edge.
    if form is not None:
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(9.0, 6.6), gridspec_kw={"height_ratios": [3, 2]})
        cmap = plt.get_cmap("tab10")
        edges = scene["edges"]
        for e, edge in enumerate(edges):
            rows = form["edge"] == e
            i, j = edge["i"], edge["j"]
            name = (f"$s_{{{i + 1}{j + 1}}}$" if i < 9 and j < 9 else f"$s_{{{i + 1},{j + 1}}}$")
            c = cmap(e % 10)
            if not np.any(rows):
                continue
            if events and "desired" in form:  # the desired separation may change with the events
                t, s, err, want = with_gaps(np, *thin(form["t"][rows], form["s_ij"][rows], form["error"][rows],
                                                      form["desired"][rows]))
                ax1.plot(t, want, color=c, linestyle="--", linewidth=1.1, alpha=0.8)
            else:
                t, s, err = thin(form["t"][rows], form["s_ij"][rows], form["error"][rows])
                ax1.axhline(edge.get("desired_m", float("nan")), color=c, linestyle="--", linewidth=1.1, alpha=0.8)
            ax1.plot(t, s, color=c, label=f"{name} ({names.get(i, i)}–{names.get(j, j)})")
            ax2.plot(t, err, color=c, label=name)
        ax1.plot([], [], color="0.3", linestyle="--", linewidth=1.1, label=r"desired $s^R_{ij}$")
        ax1.set_ylabel(r"arc separation $s_{ij}$ [m]")
        ax1.set_title("Formation: arc separations")
        ax1.legend(loc="best", ncol=2 if len(edges) > 3 else 1)
        ax2.axhline(0.0, color="0.3", linewidth=0.8)
        mark_events([ax1, ax2], events)
        ax2.set_ylabel(r"$s_{ij} - s^R_{ij}$ [m]")
        ax2.set_xlabel("time t [s]")
        fig.suptitle(subtitle, fontsize=9, color="0.35")
        fig.align_ylabels((ax1, ax2))
        save(fig, out_dir, "separations.png", args.dpi)
        plt.close(fig)

    # 2b. Recovery: the team's formation error through the events.
    if form is not None and events:
        ticks, inv = np.unique(form["tick"], return_inverse=True)
        worst = np.zeros(len(ticks))
        np.maximum.at(worst, inv, np.abs(form["error"]))
        t_of = np.zeros(len(ticks))
        t_of[inv] = form["t"]
        fig, ax = plt.subplots(figsize=(9.0, 4.2))
        t, w = thin(t_of, worst)
        ax.semilogy(t, np.maximum(w, 1e-6), color="0.15", label=r"max over edges $|s_{ij} - s^R_{ij}|$")
        ax.axhline(0.01, color=(0.16, 0.63, 0.30), linestyle="--", linewidth=1.0, label="settle tolerance 1 cm")
        mark_events([ax], events)
        ax.set_ylabel("formation error [m]")
        ax.set_xlabel("time t [s]")
        ax.set_title("Recovery from the events")
        ax.legend(loc="lower left")
        fig.suptitle(subtitle, fontsize=9, color="0.35")
        save(fig, out_dir, "recovery.png", args.dpi)
        plt.close(fig)

    # 3. XY trajectories.
    fig, ax = plt.subplots(figsize=(7.6, 7.2))
    for p in scene.get("paths", []):
        base = p.get("robot", -1) < 0  # the team's base path: thin, grey, dotted
        c = (0.45, 0.45, 0.45) if base else colors.get(p.get("robot"), (0.5, 0.5, 0.5))
        style = dict(linestyle=":" if base else "--", linewidth=0.9 if base else 1.1, color=c, alpha=0.8 if base else 0.55)
        if p.get("type") == "circle":
            ax.add_patch(plt.Circle(p["center"], p["radius"], fill=False, **style))
        elif p.get("type") == "polyline" and p.get("points"):
            pts = np.asarray(p["points"], dtype=float)
            if p.get("closed"):
                pts = np.vstack([pts, pts[:1]])
            ax.plot(pts[:, 0], pts[:, 1], **style)
    ax.plot([], [], color="0.4", linestyle="--", linewidth=1.1, label="reference paths")
    ax.plot([], [], color="0.45", linestyle=":", linewidth=0.9, label="base path")
    # Obstacles (scene.json's footprints): slate, under the trajectories.
    drawn = False
    for o in scene.get("obstacles", []):
        for sh in o.get("shapes", []):
            style = dict(facecolor=(0.42, 0.45, 0.50), edgecolor=(0.22, 0.24, 0.28), linewidth=0.8, alpha=0.85, zorder=1.5)
            if "radius_m" in sh:
                ax.add_patch(plt.Circle(sh["center"], sh["radius_m"], **style))
            elif sh.get("points"):
                ax.add_patch(plt.Polygon(np.asarray(sh["points"], dtype=float), closed=True, **style))
            drawn = True
    if drawn:
        ax.fill([], [], facecolor=(0.42, 0.45, 0.50), edgecolor=(0.22, 0.24, 0.28), label="obstacles")
    for k in ids:
        x, y = thin(per[k]["x"], per[k]["y"])
        c = colors.get(k)
        ax.plot(x, y, color=c, linewidth=1.4, label=names.get(k, str(k)))
        ax.plot(per[k]["x"][0], per[k]["y"][0], "o", markersize=8, markerfacecolor="white", markeredgecolor=c,
                markeredgewidth=2)
        ax.plot(per[k]["x"][-1], per[k]["y"][-1], "s", markersize=8, color=c, markeredgecolor="black",
                markeredgewidth=0.8)
    ax.plot([], [], "o", markersize=8, markerfacecolor="white", markeredgecolor="0.3", markeredgewidth=2, label="start")
    ax.plot([], [], "s", markersize=8, color="0.5", markeredgecolor="black", markeredgewidth=0.8, label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Trajectories")
    ax.legend(loc="upper right", fontsize=9, ncol=1 if len(ids) <= 8 else 2)
    fig.suptitle(subtitle, fontsize=9, color="0.35")
    save(fig, out_dir, "trajectories.png", args.dpi)
    plt.close(fig)

    # 4. Estimation error.
    if all(c in trace for c in ("est_x", "est_y", "est_yaw")) and not np.all(np.isnan(trace["est_x"])):
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(9.0, 5.8))
        for k in ids:
            d = per[k]
            pos = np.hypot(d["est_x"] - d["x"], d["est_y"] - d["y"])
            yaw = np.abs(np.angle(np.exp(1j * (d["est_yaw"] - d["yaw"]))))
            t, pos, yaw = thin(d["t"], pos, yaw)
            ax1.plot(t, pos, color=colors.get(k), label=names.get(k, str(k)))
            ax2.plot(t, yaw, color=colors.get(k), label=names.get(k, str(k)))
        ax1.set_ylabel(r"$\|\hat p - p\|$ [m]")
        ax2.set_ylabel(r"$|\hat\psi - \psi|$ [rad]")
        ax2.set_xlabel("time t [s]")
        mark_events([ax1, ax2], events)
        ax1.set_title("Estimation error (estimate − ground truth)")
        ax1.legend(loc="upper right", ncol=min(len(ids), 6))
        ax1.set_ylim(bottom=0)
        ax2.set_ylim(bottom=0)
        fig.suptitle(subtitle, fontsize=9, color="0.35")
        fig.align_ylabels((ax1, ax2))
        save(fig, out_dir, "estimation_error.png", args.dpi)
        plt.close(fig)
    else:
        print("no estimates in trace.csv: estimation_error.png not drawn", file=sys.stderr)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except InputError as e:
        print(e, file=sys.stderr)
        sys.exit(2)
