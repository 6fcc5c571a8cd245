#!/usr/bin/env python3
"""The report of a formsim sweep folder (called by `formsim report DIR`; usable alone).

Reads DIR/sweep.json, DIR/jobs.jsonl, each run's runs/<id>/{run.json,summary.json} and exits/<id>.json; writes,
each atomically (temporary file + rename), into DIR/report/:
  runs.csv   one row per manifest run: index, id, cell, every overridden key, status, exit code, message,
             seed, the metrics (flattened summary.json, see sweeps/README.md "Report columns"), and last the
             timing columns wall_time_s and real_time_factor (which differ between machines and runs).
  cells.csv  one row per (cell, metric): the cell's axis values without the seed, runs, complete,
             converged_fraction, then n, mean, std, ci95_low, ci95_high (Student t), median, min, max over
             the cell's complete runs (timing columns excluded).
  report.md  counts, failures, the headline table, the plots (plots/*.png: each metric against each
             axis with 95 % CI bands, a box plot per cell) and a table of the runs, each linked to its replay
             page runs/<id>/view.html when it has one (`formsim report` writes them first: docs/viewer.md).
Rerunning on the same runs gives the same bytes. Exit code 2 if DIR is not a sweep folder.
Dependencies: Debian python3-scipy, python3-matplotlib (no pandas needed).
"""
import argparse
import csv
import io
import json
import math
import os
import sys

TIMING_COLUMNS = ["wall_time_s", "real_time_factor", "time_per_step_us"]
LOG_SCALE_RATIO = 20.0  # a metric's means spanning more than this factor are plotted on a log axis
DEFAULT_METRICS = ["formation_rms_max", "settle_time_max", "y_e_rms_max"]
# Aggregates over edges / robots, named as the `expect:` metrics of worlds/README.md: the same worst value the
# runner judges an expectation on (run.json expectations[].measured; tests/python/test_run.py checks that
# they agree), but settle_time_max, which is empty (not "never") when an edge never settles.
AGGREGATES = [
    ("formation_rms_max", "edges", ("formation_error_m", "rms_last_10s")),
    ("formation_max", "edges", ("formation_error_m", "max_last_10s")),
    ("formation_run_max", "edges", ("formation_error_m", "max_run")),
    ("settle_time_max", "edges", ("formation_error_m", "settle_time_s")),
    ("y_e_rms_max", "robots", ("y_e_m", "rms_last_10s")),
    ("alpha_e_rms_max", "robots", ("alpha_e_rad", "rms_last_10s")),
    ("estimation_error_rms_max", "robots", ("estimation_error_rms_m",)),
    ("saturated_ticks_max", "robots", ("saturated_ticks",)),
]
# Leaves that are not results: labels, and figures of the machine (wall-clock timings: timing columns).
SKIPPED_SUMMARY_KEYS = {"format_version", "status", "world", "plant", "rule", "real_time_factor", "wall_time_s",
                        "time_per_step_us", "time_per_step_mean_us"}
UNITS = {"formation_rms_max": "m", "formation_max": "m", "formation_run_max": "m", "settle_time_max": "s",
         "y_e_rms_max": "m", "alpha_e_rms_max": "rad", "estimation_error_rms_max": "m", "saturated_ticks_max": "ticks",
         "not_converged_steps_max": "steps", "collisions_max": "events", "min_separation_m": "m", "min_clearance_m": "m",
         "recovery_time_max": "s", "recovery_peak_max": "m"}
# The per-event metrics (worlds with events; docs/events.md): the worst over the events.
EVENT_METRICS = ["recovery_time_max", "recovery_peak_max"]


class BadInput(Exception):
    pass


def write_atomically(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".partial"
    with open(tmp, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    os.replace(tmp, path)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def fmt(v):
    """CSV text of a value: shortest round-trip floats, integers as such, None as empty."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        if math.isnan(v):
            return ""
        return repr(v)  # inf: a std or CI that overflowed
    return str(v)


def flatten(prefix, obj, out):
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k in SKIPPED_SUMMARY_KEYS:
                continue
            flatten(prefix + "." + k if prefix else k, v, out)
    elif isinstance(obj, (int, float, str, bool)) or obj is None:
        out[prefix] = obj
    # lists of scalars (and anything else) are not metrics


def summary_metrics(summary):
    """The flattened scalar metrics of one summary.json (column names in sweeps/README.md)."""
    m = {}
    for name, section, path in AGGREGATES:
        values, missing = [], False
        for item in summary.get(section, []):
            if item.get("active") is False and name != "formation_run_max":
                continue  # an edge an event removed is not judged on the final window (as the runner)
            v = item
            for p in path:
                v = v.get(p) if isinstance(v, dict) else None
            if v is None and path[-1] == "settle_time_s" and isinstance(item.get(path[0]), dict):
                missing = True  # an edge that never settles: no settle time for the run
            elif isinstance(v, (int, float)):
                values.append(float(v))
        if values or missing:
            m[name] = None if missing else max(values)
    controller = summary.get("controller")
    if isinstance(controller, dict) and isinstance(controller.get("not_converged_steps"), (int, float)):
        m["not_converged_steps_max"] = float(controller["not_converged_steps"])
    # Contacts and distances (every run since issue 21), named as their expect: metrics.
    contacts, distances = summary.get("contacts"), summary.get("distances")
    if isinstance(contacts, dict) and isinstance(contacts.get("events"), (int, float)):
        m["collisions_max"] = float(contacts["events"])
    if isinstance(distances, dict):
        for k in ("min_separation_m", "min_clearance_m"):
            if isinstance(distances.get(k), (int, float)):
                m[k] = float(distances[k])
    if "verdict" in summary:
        m["converged"] = 1 if summary["verdict"].get("status") == "converged" else 0
    # Worlds with events (docs/events.md): the worst recovery over the events, as the expect: metrics
    # recovery_time_max (empty when an event's formation never settles again) and recovery_peak_max; per event
    # event.<name or index>.recovery.* and recovered (1/0).
    recoveries = [e for e in summary.get("events", []) if isinstance(e, dict) and isinstance(e.get("recovery"), dict)]
    if recoveries:
        times = [e["recovery"].get("settle_time_s") for e in recoveries]
        m["recovery_time_max"] = None if any(t is None for t in times) else max(float(t) for t in times)
        m["recovery_peak_max"] = max(float(e["recovery"].get("peak_m", 0.0)) for e in recoveries)
    for e in summary.get("events", []):
        if not isinstance(e, dict):
            continue
        key = "event.%s" % (e.get("name") or e.get("index"))
        if isinstance(e.get("recovery"), dict):
            flatten(key + ".recovery", e["recovery"], m)
            m[key + ".recovered"] = 0 if e["recovery"].get("settle_time_s") is None else 1
    links = summary.get("links", [])
    for field in ("sent", "delivered", "dropped", "late"):
        if links:
            m["messages_" + field] = sum(int(l.get(field, 0)) for l in links)
    for k, v in summary.items():
        if k == "edges":
            for e in v:
                flatten("edge.%s-%s" % (e.get("i"), e.get("j")), {x: y for x, y in e.items() if x not in ("i", "j")}, m)
        elif k == "links":
            for l in v:
                flatten("link.%s-%s" % (l.get("from"), l.get("to")), {x: y for x, y in l.items() if x not in ("from", "to")}, m)
        elif k == "robots":
            for r in v:
                flatten("robot.%s" % r.get("name"), {x: y for x, y in r.items() if x != "name"}, m)
        elif k in ("events", "phases"):
            continue  # above: the recovery figures per event
        elif k not in SKIPPED_SUMMARY_KEYS:
            flatten(k, v, m)
    return m


def load_sweep(d):
    info = read_json(os.path.join(d, "sweep.json"))
    if not info or "axes" not in info:
        raise BadInput("%s: error: not a sweep folder (no sweep.json); run 'formsim sweep' first" % os.path.join(d, "sweep.json"))
    runs = []
    manifest = os.path.join(d, "jobs.jsonl")
    try:
        with open(manifest) as f:
            for n, line in enumerate(f, 1):
                try:
                    job = json.loads(line)
                    if not isinstance(job, dict):
                        raise ValueError("not a JSON object")
                    for key, kind in MANIFEST_KEYS:
                        if not isinstance(job.get(key), kind) or isinstance(job.get(key), bool):
                            raise ValueError("'%s' is missing or not a %s" % (key, kind.__name__))
                except ValueError as e:
                    raise BadInput("%s:%d:1: error: bad manifest line: %s" % (manifest, n, e))
                job["_line"] = n
                runs.append(job)
    except UnicodeDecodeError as e:
        raise BadInput("%s: error: not UTF-8 text (byte %d)" % (manifest, e.start))
    except OSError as e:
        raise BadInput("%s: error: %s" % (manifest, e.strerror))
    check_manifest(manifest, info, runs)
    info["_dir"] = d
    return info, runs


MANIFEST_KEYS = [("index", int), ("id", str), ("cell", str), ("world", str), ("out", str), ("seed", int),
                 ("world_hash", str), ("axes", dict), ("overrides", dict)]


def check_manifest(manifest, info, runs):
    """The rule of study::ReadSweepDir: every index 0..N-1 once, every id once, N = sweep.json's runs."""
    first = {}
    for job in runs:
        for key in ("index", "id"):
            seen = first.setdefault((key, job[key]), job["_line"])
            if seen != job["_line"]:
                raise BadInput("%s:%d:1: error: run %s %s is listed twice (first at line %d): the manifest is damaged; "
                               "rerun 'formsim sweep' to write it again" % (manifest, job["_line"], key, job[key], seen))
    expected = info.get("runs")
    if not isinstance(expected, int) or isinstance(expected, bool):
        expected = len(runs)
    have = {job["index"] for job in runs}
    missing = [i for i in range(expected) if i not in have]
    extra = sorted(i for i in have if not 0 <= i < expected)
    if missing or extra or len(runs) != expected:
        what = ("index %s missing" % ", ".join(map(str, missing[:10]))) if missing else (
            "index %s beyond the sweep's runs" % ", ".join(map(str, extra[:10])))
        raise BadInput("%s: error: sweep.json says %d runs; the manifest lists %d (%s): the manifest is damaged; "
                       "rerun 'formsim sweep' to write it again" % (manifest, expected, len(runs), what))


EXIT_COMPLETE, EXIT_EXPECTATION, EXIT_SIGINT, EXIT_SIGTERM = 0, 3, 130, 143


def read_object(path):
    """(the JSON object at path, None) or (None, why not)."""
    name = os.path.basename(path)
    try:
        with open(path, encoding="utf-8") as f:
            j = json.load(f)
    except FileNotFoundError:
        return None, name + " is missing"
    except (OSError, ValueError) as e:
        return None, "%s does not parse: %s" % (name, e)
    if not isinstance(j, dict):
        return None, name + " is not a JSON object"
    return j, None


def check_run_files(rd):
    """What is wrong with a complete run's files, or None: the rule of study::CheckRunFiles (sweeps/README.md,
    "Run states")."""
    run, why = read_object(os.path.join(rd, "run.json"))
    if run is None:
        return why
    if run.get("format_version") != 1 or isinstance(run.get("format_version"), bool):
        return "run.json's format_version is not 1"
    if run.get("status") != "complete":
        return 'run.json\'s status is not "complete"'
    summary, why = read_object(os.path.join(rd, "summary.json"))
    if summary is None:
        return why
    if summary.get("status") != "complete":
        return 'summary.json\'s status is not "complete"'
    for key in ("robots", "edges"):
        if not isinstance(summary.get(key), list):
            return "summary.json's '%s' is not a list" % key
        if not all(isinstance(item, dict) for item in summary[key]):
            return "summary.json's '%s' holds an entry that is not an object" % key
    for key in ("controller", "verdict"):
        if key in summary and summary[key] is not None and not isinstance(summary[key], dict):
            return "summary.json's '%s' is not an object" % key
    files = run.get("files")
    if isinstance(files, dict) and isinstance(files.get("formation"), str) and files["formation"]:
        if not os.path.exists(os.path.join(rd, files["formation"])):
            return files["formation"] + " is missing"
    try:
        with open(os.path.join(rd, "trace.csv"), encoding="utf-8", errors="replace") as f:
            header = f.readline()
    except OSError:
        return "trace.csv is missing"
    if not header.startswith("tick,t,robot"):
        return "trace.csv has no header"
    return None


def run_state(d, job):
    """(state, exit code, message) by the rule of study::CheckRun (sweeps/README.md, "Run states"), which
    `formsim sweep` uses for what it keeps and what it reports."""
    rd = os.path.join(d, job["out"])
    run, _ = read_object(os.path.join(rd, "run.json"))
    ex, _ = read_object(os.path.join(d, "exits", job["id"] + ".json"))
    error = run.get("error") if run is not None and isinstance(run.get("error"), str) else ""

    def complete_or_damaged():
        bad = check_run_files(rd)
        if bad:
            return "damaged", bad
        return ("complete" if run.get("world_hash_fnv1a64") == job["world_hash"] else "stale"), ""

    code = ex.get("exit_code") if ex is not None else None
    if isinstance(code, int) and not isinstance(code, bool):
        message = ex.get("message") if isinstance(ex.get("message"), str) else ""
        if ex.get("state") == "interrupted" or code in (EXIT_SIGINT, EXIT_SIGTERM):
            return "interrupted", code, message or error
        if code in (EXIT_COMPLETE, EXIT_EXPECTATION):
            if run is None:
                return "damaged", code, "run.json is missing or does not parse"
            state, why = complete_or_damaged()
            return state, code, why
        if not message:
            message = error or ("killed by signal %d" % (code - 128) if code > 128 else "exit code %d" % code)
        return "failed", code, message
    if run is None:
        return "missing", None, ""
    status = run.get("status")
    if status == "complete":
        state, why = complete_or_damaged()
        return state, None, why
    if status == "failed":
        return "failed", None, error
    if status in ("running", "interrupted"):
        return status, None, ""
    return "damaged", None, "run.json's status is not one of complete, failed, interrupted, running"


def run_row(d, job):
    rd = os.path.join(d, job["out"])
    status, code, message = run_state(d, job)
    row = {"index": job["index"], "id": job["id"], "cell": job["cell"]}
    page = os.path.join(rd, "view.html")
    row["_view"] = os.path.relpath(page, os.path.join(d, "report")) if os.path.exists(page) else None
    row.update(job["axes"])
    for k, v in job["overrides"].items():
        row.setdefault(k, v)
    metrics = {}
    if status == "complete":
        run, _ = read_object(os.path.join(rd, "run.json"))
        summary, _ = read_object(os.path.join(rd, "summary.json"))
        try:
            metrics = summary_metrics(summary)
            metrics["wall_time_s"] = run.get("wall_time_s")
            metrics["real_time_factor"] = run.get("real_time_factor")
            metrics["time_per_step_us"] = (summary.get("controller") or {}).get("time_per_step_us")
        except (AttributeError, TypeError, ValueError, KeyError) as e:  # a section of the wrong shape
            status, message, metrics = "damaged", "summary.json has an unexpected structure (%s)" % e, {}
        for k, v in list(metrics.items()):
            if isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isfinite(v):
                metrics[k] = None
    row.update({"status": status, "exit_code": code, "message": message, "run_seed": job["seed"]})
    return row, metrics


def t_quantile(n):
    # Student t's 0.975 quantile with n - 1 degrees of freedom. scipy.special's stdtrit gives the same
    # doubles as scipy.stats.t.ppf (checked for n = 2..199) and imports in ~0.1 s instead of ~0.45 s.
    from scipy.special import stdtrit
    return float(stdtrit(n - 1, 0.975))


# Beyond this magnitude a metric's square overflows a double: stats() works on scaled values.
OVERFLOW_SAFE = 1e150


def stats(values):
    v = sorted(values)
    n = len(v)
    if n == 0:
        return {"n": 0}
    scale = max(abs(v[0]), abs(v[-1]))
    if scale <= OVERFLOW_SAFE:
        mean = math.fsum(v) / n
        s = {"n": n, "mean": mean, "median": (v[(n - 1) // 2] + v[n // 2]) / 2, "min": v[0], "max": v[-1]}
        if n > 1:
            std = math.sqrt(math.fsum((x - mean) ** 2 for x in v) / (n - 1))
            half = t_quantile(n) * std / math.sqrt(n)
            s.update({"std": std, "ci95_low": mean - half, "ci95_high": mean + half})
        return s
    # Metrics near the largest double (a blown-up run that completed): on values scaled to at most 1, so that
    # the mean exists and a std too large for a double is inf rather than an OverflowError.
    u = [x / scale for x in v]
    mean_u = math.fsum(u) / n
    s = {"n": n, "mean": mean_u * scale, "median": v[(n - 1) // 2] / 2 + v[n // 2] / 2, "min": v[0], "max": v[-1]}
    if n > 1:
        std_u = math.sqrt(math.fsum((x - mean_u) * (x - mean_u) for x in u) / (n - 1))
        std = std_u * scale if std_u < sys.float_info.max / scale else math.inf
        half = t_quantile(n) * std / math.sqrt(n)
        mean = s["mean"]
        s.update({"std": std, "ci95_low": mean - half, "ci95_high": mean + half})
    return s


def is_number(x):
    try:
        float(x)
        return True
    except (TypeError, ValueError):
        return False


def numeric(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def csv_text(header, rows):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([fmt(r.get(h)) for h in header])
    return buf.getvalue()


def build_tables(info, jobs, d):
    axes = list(info["axes"])
    cell_axes = [a for a in axes if a != "seed"]
    rows, metric_names = [], []
    seen = set()
    for job in jobs:
        row, metrics = run_row(d, job)
        for k in metrics:
            if k not in seen and k not in TIMING_COLUMNS:
                seen.add(k)
                metric_names.append(k)
        row.update(metrics)
        rows.append(row)
    override_keys = []
    for job in jobs:
        for k in (["world"] if "world" in job["axes"] else []) + list(job["overrides"]):
            if k not in override_keys:
                override_keys.append(k)
    runs_header = ["index", "id", "cell"] + override_keys + ["status", "exit_code", "message", "run_seed"] + metric_names + TIMING_COLUMNS
    cells, order = {}, []
    for r in rows:
        if r["cell"] not in cells:
            cells[r["cell"]] = []
            order.append(r["cell"])
        cells[r["cell"]].append(r)
    cell_rows = []
    for c in order:
        members = cells[c]
        done = [r for r in members if r["status"] == "complete"]
        conv = [r["converged"] for r in done if r.get("converged") is not None]
        base = {"cell": c, "runs": len(members), "complete": len(done),
                "converged_fraction": (sum(conv) / len(conv)) if conv else None}
        for a in cell_axes:
            base[a] = members[0].get(a)
        for m in metric_names:
            vals = [float(r[m]) for r in done if numeric(r.get(m))]
            cr = dict(base)
            cr["metric"] = m
            cr.update(stats(vals))
            cell_rows.append(cr)
    cells_header = ["cell"] + cell_axes + ["runs", "complete", "converged_fraction", "metric", "n", "mean", "std",
                                            "ci95_low", "ci95_high", "median", "min", "max"]
    return rows, runs_header, cell_rows, cells_header, metric_names, cell_axes


def axis_order(values):
    vals = list(dict.fromkeys(values))
    if all(is_number(v) for v in vals):
        return sorted(vals, key=float), True
    return vals, False


def short(axis, value):
    """A value as plots show it: a world by its file's stem."""
    if axis == "world":
        return os.path.splitext(os.path.basename(str(value)))[0]
    return str(value)


def save_fig(fig, path):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    write_atomically(path, buf.getvalue())


def plot_metric_vs_axis(plt, rows, metric, axis, cell_axes, path):
    done = [r for r in rows if r["status"] == "complete" and numeric(r.get(metric))]
    if not done:
        return False
    others = [a for a in cell_axes if a != axis]
    combos = list(dict.fromkeys(tuple(r.get(a) for a in others) for r in done))
    if len(combos) > 8:
        others = ["controller.type"] if "controller.type" in others else []
        combos = list(dict.fromkeys(tuple(r.get(a) for a in others) for r in done))
    xs, is_num = axis_order([r.get(axis) for r in done])
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    means = []
    for k, combo in enumerate(combos):
        pts = []
        for i, x in enumerate(xs):
            vals = [float(r[metric]) for r in done if r.get(axis) == x and tuple(r.get(a) for a in others) == combo]
            if vals:
                pts.append((float(x) if is_num else i, stats(vals)))
        if not pts:
            continue
        label = ", ".join("%s=%s" % (a, short(a, v)) for a, v in zip(others, combo)) or "all runs"
        px = [p[0] for p in pts]
        py = [p[1]["mean"] for p in pts]
        means += py
        lo = [p[1].get("ci95_low", p[1]["mean"]) for p in pts]
        hi = [p[1].get("ci95_high", p[1]["mean"]) for p in pts]
        if is_num:  # a band over a numeric axis
            line, = ax.plot(px, py, marker="o", label=label)
            ax.fill_between(px, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
        else:  # categories: error bars, each line a little apart
            shift = (k - (len(combos) - 1) / 2) * 0.08
            ax.errorbar([x + shift for x in px], py, yerr=[[m - l for m, l in zip(py, lo)], [h - m for m, h in zip(py, hi)]],
                        marker="o", capsize=3, linestyle="none", label=label)
    if means and min(means) > 0 and max(means) / min(means) > LOG_SCALE_RATIO:
        ax.set_yscale("log")  # lines a decade apart would flatten the small ones
        ax.set_ylim(bottom=min(means) / 3)  # a CI reaching below zero is cut at the axis
    if not is_num:
        ax.set_xticks(range(len(xs)))
        ax.set_xticklabels([short(axis, x) for x in xs], rotation=20, ha="right")
    ax.set_xlabel(axis)
    unit = UNITS.get(metric)
    ax.set_ylabel(metric + (" [%s]" % unit if unit else ""))
    ax.set_title("%s vs %s (mean, 95 %% CI over seeds)" % (metric, axis), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_fig(fig, path)
    plt.close(fig)
    return True


def cell_label(r, cell_axes):
    return ", ".join("%s=%s" % (a.split(".")[-1], short(a, r.get(a))) for a in cell_axes) or "all runs"


def plot_box(plt, rows, metric, cell_axes, path):
    groups = {}
    for r in rows:
        if r["status"] == "complete" and numeric(r.get(metric)):
            groups.setdefault(r["cell"], (cell_label(r, cell_axes), []))[1].append(float(r[metric]))
    if not groups:
        return False
    labels = [g[0] for g in groups.values()]
    data = [g[1] for g in groups.values()]
    fig, ax = plt.subplots(figsize=(7.0, 0.8 + 0.32 * len(data)))
    ax.boxplot(data, vert=False, labels=labels)
    unit = UNITS.get(metric)
    ax.set_xlabel(metric + (" [%s]" % unit if unit else ""))
    ax.tick_params(axis="y", labelsize=7)
    ax.set_title("%s per cell (over seeds)" % metric, fontsize=10)
    ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    save_fig(fig, path)
    plt.close(fig)
    return True


def g(v):
    return "" if v is None else ("%.4g" % v if isinstance(v, float) else str(v))


def expectations_md(d):
    """The sweep file's expect: as formsim judged it (expectations.json, written before this script runs)."""
    path = os.path.join(d, "expectations.json") if d else None
    if not path or not os.path.exists(path):
        return []
    j = read_json(path)
    items = j.get("expectations", [])
    failed = [e for e in items if not e.get("passed")]
    out = ["## Expectations", "",
           "The sweep file's `expect:`, judged on each cell's runs: %d of %d held%s." %
           (len(items) - len(failed), len(items), "" if not failed else " - **%d failed**" % len(failed)), "",
           "| cell | metric | statistic | bound | measured | runs | held |", "|---|---|---|---|---|---|---|"]
    for e in items:
        bound = ("<= " if e.get("bound") == "at most" else ">= ") + g(e.get("limit"))
        m = e.get("measured")
        out.append("| %s | %s | %s | %s | %s | %s/%s | %s |" % (
            e.get("label", ""), e.get("metric", ""), e.get("statistic") or "fraction", bound,
            g(m) if m is not None else "not judged", g(e.get("judged")), g(e.get("runs")), "yes" if e.get("passed") else "**no**"))
    for e in failed:
        out.append("")
        out.append("- " + e.get("message", "").replace("|", "\\|"))
    out.append("")
    return out


def report_md(info, rows, cell_rows, cell_axes, metrics, plots):
    counts = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    out = ["# Sweep report: %s" % info.get("name", ""), "",
           "Sweep file `%s`, %d runs: %s." % (info.get("sweep_file", ""), len(rows),
                                              ", ".join("%d %s" % (counts[k], k) for k in sorted(counts))),
           "Axes: %s. Tables: `runs.csv` (one row per run), `cells.csv` (per cell and metric: mean, std, 95 %% CI "
           "(Student t), median, min, max over the cell's complete runs)." % ", ".join("`%s`" % a for a in info["axes"]), ""]
    bad = [r for r in rows if r["status"] != "complete"]
    if bad:
        out += ["## Runs not complete", "", "| id | status | exit code | message |", "|---|---|---|---|"]
        out += ["| %s | %s | %s | %s |" % (r["id"], r["status"], g(r.get("exit_code")), (r.get("message") or "").replace("|", "\\|"))
                for r in bad]
        out.append("")
    out += expectations_md(info.get("_dir"))
    out += ["## Cells", "", "Mean [95 % CI] over the complete runs of each cell; converged: the fraction whose verdict is "
            "converged.", ""]
    head = cell_axes + ["runs", "converged"] + metrics
    out += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    by_cell = {}
    for cr in cell_rows:
        by_cell.setdefault(cr["cell"], {})[cr["metric"]] = cr
    for cell, ms in by_cell.items():
        any_row = next(iter(ms.values()))
        cols = [short(a, any_row.get(a)) for a in cell_axes] + ["%d/%d" % (any_row["complete"], any_row["runs"]),
                                                            g(any_row.get("converged_fraction"))]
        for m in metrics:
            s = ms.get(m, {})
            if not s.get("n"):
                cols.append("")
            elif "ci95_low" in s:
                cols.append("%s [%s, %s]" % (g(s["mean"]), g(s["ci95_low"]), g(s["ci95_high"])))
            else:
                cols.append(g(s["mean"]))
        out.append("| " + " | ".join(cols) + " |")
    out.append("")
    if plots:
        out += ["## Plots", ""]
        out += ["![%s](%s)" % (title, p) for title, p in plots]
        out.append("")
    out += ["## Runs", "", "Each run with its replay page (`formsim view`: the top view with a time slider, linked to "
            "plots of its errors; one HTML file that opens from the file system).", ""]
    head = ["id"] + cell_axes + ["status"] + metrics + ["replay"]
    out += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cols = [r["id"]] + [short(a, r.get(a)) for a in cell_axes] + [r["status"]]
        cols += [g(r.get(m)) if numeric(r.get(m)) else "" for m in metrics]
        cols.append("[view](%s)" % r["_view"].replace(os.sep, "/") if r.get("_view") else "")
        out.append("| " + " | ".join(cols) + " |")
    out.append("")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--metric", action="append", help="a runs.csv column to plot (repeatable)")
    ap.add_argument("--no-plots", action="store_true")
    a = ap.parse_args()
    try:
        info, jobs = load_sweep(a.dir)
    except BadInput as e:
        print(e, file=sys.stderr)
        return 2
    try:
        return report(a, info, jobs)
    except OSError as e:  # a read-only or full folder: said as such, never a traceback
        print("sweep_report: error: cannot write %s: %s" % (e.filename or os.path.join(a.dir, "report"), e.strerror),
              file=sys.stderr)
        return 1


def report(a, info, jobs):
    rows, runs_header, cell_rows, cells_header, metric_names, cell_axes = build_tables(info, jobs, a.dir)
    rep = os.path.join(a.dir, "report")
    write_atomically(os.path.join(rep, "runs.csv"), csv_text(runs_header, rows))
    write_atomically(os.path.join(rep, "cells.csv"), csv_text(cells_header, cell_rows))
    metrics = [m for m in (a.metric or DEFAULT_METRICS) if m in metric_names or a.metric]
    for m in metrics:
        if m not in metric_names and m not in ("converged",):
            print("sweep_report: warning: no run has the metric %r" % m, file=sys.stderr)
    plots = []
    if not a.no_plots:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        plt.rcParams.update({"svg.hashsalt": "formsim", "path.simplify": False})
        plot_axes = [x for x in cell_axes if len(set(str(r.get(x)) for r in rows)) > 1]
        def attempt(title, name, draw):
            try:
                if draw(os.path.join(rep, name)):
                    plots.append((title, name))
            except OSError:
                raise
            except (ValueError, OverflowError, ArithmeticError) as e:  # values matplotlib cannot place (1e308)
                plt.close("all")
                print("sweep_report: warning: no plot %s: %s" % (name, e), file=sys.stderr)
        for m in metrics:
            for ax_name in plot_axes:
                name = "plots/%s_vs_%s.png" % (m, ax_name.replace("[", "_").replace("]", "").replace(".", "_"))
                attempt("%s vs %s" % (m, ax_name), name,
                        lambda p, m=m, ax_name=ax_name: plot_metric_vs_axis(plt, rows, m, ax_name, cell_axes, p))
            attempt("%s per cell" % m, "plots/%s_box.png" % m, lambda p, m=m: plot_box(plt, rows, m, cell_axes, p))
    write_atomically(os.path.join(rep, "report.md"), report_md(info, rows, cell_rows, cell_axes, metrics, plots) + "\n")
    print("sweep_report: %d runs, %d cells -> %s" % (len(rows), len(set(r["cell"] for r in rows)), rep), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
