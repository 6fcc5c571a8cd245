#!/usr/bin/python3
"""The physics-rate study's table and plot (docs/physics-rate.md) from a sweep folder of
sweeps/physics_rate.yaml:

  formsim sweep sweeps/physics_rate.yaml --out studies/physics_rate --jobs 2
  /usr/bin/python3 tools/physics_rate_study.py studies/physics_rate [--plot docs/images/physics_rate.png]

Per world and physics step (over the seeds that ran; the results are deterministic per seed):
  - runs complete / failed (run.json status; a failed run's error is printed);
  - formation_rms_max [mm]: the largest edge RMS over the last 10 s (summary.json), mean over seeds,
    and its largest change against the same seed at the finest step (|delta| vs finest);
  - settle_time_max [s]: the largest edge settle time, mean over the seeds in which every edge settles;
  - slip: the largest robot slip_rms and slip_max_abs (summary.json), mean over seeds;
  - cost: the loop's wall time per simulated second (run.json wall_time_s / sim_time_s), as a ratio to
    the 1/240 s runs of the same world in the same sweep (absolute times drift on a loaded machine);
  - for the scripted-circle world (sweeps/worlds/physics_rate_circle.yaml): per robot the radius of the
    circle fitted to its true x, y (trace.csv, after FIT_FROM_S) minus the ideal v / omega [mm].
Writes DIR/physics_rate/table.md, table.csv and (with matplotlib) the plot.
"""
import argparse
import csv
import json
import math
import os
import sys
from collections import defaultdict

import numpy as np

FIT_FROM_S = 3.0  # the spin-up from rest (torque-limited, wheels slipping) is over by then
REFERENCE_DT = 1.0 / 240.0
SLIDING_ROBOTS = {"low_grip_outer"}  # the scripted circle on low_grip's floor: it slides, its circle is not v/omega


def dt_label(dt):
    n = 1.0 / dt
    return f"1/{round(n)}" if abs(n - round(n)) < 1e-6 * n else f"{dt:g}"


def load_jobs(folder):
    with open(os.path.join(folder, "jobs.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def fit_circle(x, y):
    """Least-squares circle: the algebraic (Kasa) fit, refined by Gauss-Newton on the geometric distance."""
    a = np.column_stack([x, y, np.ones_like(x)])
    b = x * x + y * y
    c, *_ = np.linalg.lstsq(a, b, rcond=None)
    cx, cy = c[0] / 2, c[1] / 2
    r = math.sqrt(c[2] + cx * cx + cy * cy)
    for _ in range(20):
        dx, dy = x - cx, y - cy
        d = np.hypot(dx, dy)
        res = d - r
        j = np.column_stack([-dx / d, -dy / d, -np.ones_like(d)])
        step, *_ = np.linalg.lstsq(j, -res, rcond=None)
        cx, cy, r = cx + step[0], cy + step[1], r + step[2]
        if np.max(np.abs(step)) < 1e-12:
            break
    res = np.hypot(x - cx, y - cy) - r
    return cx, cy, r, float(np.sqrt(np.mean(res * res)))


def circle_radii(run_dir, world):
    """{robot name: (fitted radius - v/omega [m], fit residual RMS [m])} for the scripted robots."""
    names = [r["name"] for r in world["robots"]]
    ideal = {}
    for r in world["robots"]:
        seg = r["command"]["segments"][0]
        ideal[r["name"]] = seg["v"] / seg["omega"]
    xs, ys = defaultdict(list), defaultdict(list)
    with open(os.path.join(run_dir, "trace.csv"), newline="") as f:
        for row in csv.DictReader(f):
            if float(row["t"]) < FIT_FROM_S:
                continue
            i = int(row["robot"])
            xs[i].append(float(row["x"]))
            ys[i].append(float(row["y"]))
    out = {}
    for i, name in enumerate(names):
        _, _, r, rms = fit_circle(np.array(xs[i]), np.array(ys[i]))
        out[name] = (r - ideal[name], rms)
    return out


def circle_world(folder, job):
    """The scripted-circle world as the run saw it (its resolved world.yaml)."""
    import yaml  # only for this world; PyYAML is part of Debian's python3

    with open(os.path.join(folder, job["out"], "world.yaml")) as f:
        return yaml.safe_load(f)


def mean(v):
    v = [x for x in v if x is not None]
    return sum(v) / len(v) if v else None


def collect(folder):
    jobs = load_jobs(folder)
    runs = []
    for j in jobs:
        out = os.path.join(folder, j["out"]) if not os.path.isabs(j["out"]) else j["out"]
        run = read_json(os.path.join(out, "run.json")) or {}
        summ = read_json(os.path.join(out, "summary.json")) or {}
        dt = float(j["axes"]["physics.dt"])
        rec = {"world": os.path.splitext(os.path.basename(j["axes"]["world"]))[0], "dt": dt,
               "seed": j["seed"], "status": run.get("status", "missing"), "error": run.get("error"),
               "out": out}
        if run.get("status") == "complete":
            edges = summ.get("edges", [])
            if edges:
                rec["rms"] = max(e["formation_error_m"]["rms_last_10s"] for e in edges)
                st = [e["formation_error_m"]["settle_time_s"] for e in edges]
                rec["settle"] = None if any(s is None for s in st) else max(st)
            robots = summ.get("robots", [])
            rec["slip_rms"] = max((r.get("slip_rms") or 0.0) for r in robots) if robots else None
            rec["slip_max"] = max((r.get("slip_max_abs") or 0.0) for r in robots) if robots else None
            est = [r.get("estimation_error_rms_m") for r in robots if r.get("estimation_error_rms_m") is not None]
            rec["est_err"] = max(est) if est else None
            grip = [r for r in robots if r.get("name") not in SLIDING_ROBOTS]
            rec["grip_slip_rms"] = max((r.get("slip_rms") or 0.0) for r in grip) if grip else None
            rec["grip_slip_max"] = max((r.get("slip_max_abs") or 0.0) for r in grip) if grip else None
            rec["tipped"] = sum(1 for r in robots if r.get("tipped"))
            rec["cost"] = run["wall_time_s"] / run["sim_time_s"]
            if rec["world"] == "physics_rate_circle":
                rec["circle"] = circle_radii(out, circle_world(folder, j))
        runs.append(rec)
    return runs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder")
    ap.add_argument("--plot", help="PNG to write (default DIR/physics_rate/physics_rate.png)")
    args = ap.parse_args()
    runs = collect(args.folder)
    outdir = os.path.join(args.folder, "physics_rate")
    os.makedirs(outdir, exist_ok=True)

    worlds = list(dict.fromkeys(r["world"] for r in runs))
    dts = sorted({r["dt"] for r in runs}, reverse=True)
    by = defaultdict(list)
    for r in runs:
        by[(r["world"], r["dt"])].append(r)
    finest = min(dts)

    def ref_cost(world):
        return mean([r.get("cost") for r in by[(world, min(dts, key=lambda d: abs(d - REFERENCE_DT)))]])

    rows = []
    for w in worlds:
        ref_dt = min(dts, key=lambda d: abs(d - REFERENCE_DT))
        fine = {r["seed"]: r for r in by[(w, ref_dt)]}
        rc = ref_cost(w)
        for dt in dts:
            cell = by[(w, dt)]
            done = [r for r in cell if r["status"] == "complete"]
            failed = [r for r in cell if r["status"] != "complete"]
            row = {"world": w, "dt": dt_label(dt), "dt_s": dt, "runs": len(cell), "complete": len(done),
                   "failed": len(failed), "errors": "; ".join(sorted({str(r["error"] or r["status"]) for r in failed}))}
            rms = [r.get("rms") for r in done if r.get("rms") is not None]
            row["formation_rms_mm"] = 1e3 * mean(rms) if rms else None
            d = [abs(r["rms"] - fine[r["seed"]]["rms"]) for r in done
                 if r.get("rms") is not None and fine.get(r["seed"], {}).get("rms") is not None]
            row["rms_delta_vs_240_mm"] = 1e3 * max(d) if d else None
            st = [r["settle"] for r in done if "settle" in r]
            settled = [s for s in st if s is not None]
            row["settle_s"] = mean(settled) if settled else None
            row["settled"] = f"{len(settled)}/{len(st)}" if st else ""
            row["slip_rms"] = mean([r.get("slip_rms") for r in done])
            row["slip_max_abs"] = mean([r.get("slip_max") for r in done])
            e = [r.get("est_err") for r in done if r.get("est_err") is not None]
            row["est_err_mm"] = 1e3 * mean(e) if e else None
            row["grip_slip_rms"] = mean([r.get("grip_slip_rms") for r in done])
            row["grip_slip_max_abs"] = mean([r.get("grip_slip_max") for r in done])
            row["tipped"] = sum(r.get("tipped", 0) for r in done)
            c = mean([r.get("cost") for r in done])
            row["cost_ratio_vs_240"] = c / rc if c is not None and rc else None
            row["cost_s_per_s"] = c
            circ = [r["circle"] for r in done if "circle" in r]
            if circ:
                for name in circ[0]:
                    row[f"radius_err_mm.{name}"] = 1e3 * mean([x[name][0] for x in circ])
                    row[f"fit_rms_mm.{name}"] = 1e3 * mean([x[name][1] for x in circ])
            rows.append(row)

    cols = list(dict.fromkeys(k for r in rows for k in r))
    with open(os.path.join(outdir, "table.csv"), "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=cols)
        wr.writeheader()
        for r in rows:
            wr.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in cols})

    def f(v, fmt):
        return "–" if v is None else format(v, fmt)

    lines = ["| world | dt | complete | formation RMS [mm] | max abs Δ RMS vs 1/240, same seed [mm] | settle [s] (settled) | "
             "est. error RMS [mm] | slip RMS | slip max | cost ratio vs 1/240 |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["world"] == "physics_rate_circle":
            continue
        lines.append(f"| {r['world']} | {r['dt']} | {r['complete']}/{r['runs']} | {f(r['formation_rms_mm'], '.2f')} | "
                     f"{f(r['rms_delta_vs_240_mm'], '.2f')} | {f(r['settle_s'], '.1f')} ({r['settled']}) | "
                     f"{f(r['est_err_mm'], '.1f')} | "
                     f"{f(r['slip_rms'], '.4f')} | {f(r['slip_max_abs'], '.3f')} | {f(r['cost_ratio_vs_240'], '.2f')} |")
    circle_rows = [r for r in rows if r["world"] == "physics_rate_circle"]
    names = [k.split(".", 1)[1] for k in cols if k.startswith("radius_err_mm.")]
    if circle_rows:
        lines += ["", "Scripted circles: fitted radius − v/ω [mm] (fit residual RMS [mm]); slip of the worst robot; cost ratio", "",
                  "| dt | " + " | ".join(names) + " | slip RMS, gripping robots | slip max, gripping | cost ratio vs 1/240 |",
                  "|---|" + "---|" * (len(names) + 3)]
        for r in circle_rows:
            cells = [f"{f(r.get('radius_err_mm.' + n), '+.2f')} ({f(r.get('fit_rms_mm.' + n), '.2f')})" for n in names]
            lines.append(f"| {r['dt']} | " + " | ".join(cells) +
                         f" | {f(r['grip_slip_rms'], '.5f')} | {f(r['grip_slip_max_abs'], '.4f')} | {f(r['cost_ratio_vs_240'], '.2f')} |")
    failed = [r for r in runs if r["status"] != "complete"]
    if failed:
        lines += ["", "Runs not complete:"] + [f"- {r['world']} dt {dt_label(r['dt'])} seed {r['seed']}: {r['status']} {r['error'] or ''}" for r in failed]
    text = "\n".join(lines) + "\n"
    with open(os.path.join(outdir, "table.md"), "w") as fo:
        fo.write(text)
    sys.stdout.write(text)

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no plot", file=sys.stderr)
        return
    hz = [1.0 / d for d in dts]
    fig, ax = plt.subplots(2, 2, figsize=(10, 7))
    for n in [n for n in names if n not in SLIDING_ROBOTS]:
        ax[0, 0].plot(hz, [abs(r.get("radius_err_mm." + n) or float("nan")) for r in circle_rows], "o-", label=n)
    ax[0, 0].set_yscale("log")
    ax[0, 0].set_ylabel("|fitted radius − v/ω| [mm]")
    ax[0, 0].set_title("scripted circles (gripping robots)")
    ax[0, 0].legend(fontsize=7)
    for w in worlds:
        if w == "physics_rate_circle":
            continue
        wr_ = [r for r in rows if r["world"] == w]
        ax[0, 1].plot(hz, [r["formation_rms_mm"] if r["formation_rms_mm"] is not None else float("nan") for r in wr_], "o-", label=w)
        ax[1, 0].plot(hz, [r["slip_rms"] if r["slip_rms"] is not None else float("nan") for r in wr_], "o-", label=w)
    for w in worlds:
        wr_ = [r for r in rows if r["world"] == w]
        ax[1, 1].plot(hz, [r["cost_ratio_vs_240"] if r["cost_ratio_vs_240"] is not None else float("nan") for r in wr_], "o-", label=w)
    ax[0, 1].set_ylabel("formation RMS, last 10 s, worst edge [mm]")
    ax[0, 1].set_yscale("log")
    ax[1, 0].set_ylabel("slip RMS, worst robot")
    ax[1, 0].set_yscale("log")
    ax[1, 1].set_ylabel("cost per sim. second / at 240 Hz")
    for a in ax.flat:
        a.set_xscale("log")
        a.set_xlabel("physics rate 1/dt [Hz]")
        a.axvline(240, color="grey", lw=0.8, ls="--")
        a.grid(True, which="both", alpha=0.3)
    ax[0, 1].legend(fontsize=7)
    ax[1, 1].legend(fontsize=7)
    fig.suptitle("physics.dt study (sweeps/physics_rate.yaml), mean over seeds")
    fig.tight_layout()
    png = args.plot or os.path.join(outdir, "physics_rate.png")
    fig.savefig(png, dpi=80)
    print(f"plot: {png}")


if __name__ == "__main__":
    main()
