#!/usr/bin/env python3
"""Figures quoted in the docs, regenerated from what the program gives, so that they cannot go stale.

A Markdown file marks each generated passage:

    <!-- figures: NAME -->
    ...text this script writes...
    <!-- /figures -->

and this script either checks every marked passage against a fresh generation (the default: exit 1 with a
diff when one differs, so that a change which moves results and leaves the docs behind fails the suite), or
rewrites them (--write). Generators (NAME):

  paper_seed1         README: the paper's world and its kinematic twin, one run each at the world's seed
                      (needs --formsim)
  constrained_table   docs/controller.md: paper_constrained.yaml with its limits, without them, and under
                      centralized_mpc (needs --formsim)
  paper_seeds_summary README: sweeps/paper_seeds.yaml's distribution in one paragraph (needs --sweep)
  paper_seeds_table   docs/sweeps.md: the same as a table (needs --sweep)
  sweep_table SWEEP   a study's table, one row per cell (needs --sweep SWEEP=DIR; the columns of each shipped
                      study are in SWEEP_TABLES: expect: metrics from summary.json's `metrics`, or any other
                      scalar of summary.json by its dotted path)

Usage:
  doc_figures.py [--write] [--formsim BIN] [--sweep paper_seeds=DIR] [--only NAME]... FILE|DIR...
The release suite checks every block of README.md and docs/*.md: tests/regression (DocFigures.*, and
paper_seeds_test.sh for the sweep's blocks). Exit codes: 0 all match (or written), 1 a block differs,
2 bad input (an unknown block, a block without its end, a missing input).
"""
import argparse
import difflib
import json
import math
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BLOCK = re.compile(r"<!-- figures: ([a-z0-9_]+)(?: ([a-z0-9_]+))? -->\n(.*?)<!-- /figures -->", re.S)


class BadInput(Exception):
    pass


def mm(x):
    return "%.1f" % (x * 1000.0)


def sec(x):
    return "never" if x is None else "%.1f" % x


def run_world(formsim, world, out, *sets):
    cmd = [formsim, "--log-level", "error", "run", os.path.join(ROOT, world), "--out", out, "--progress", "off"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode not in (0, 3):  # 3: complete, an expectation missed (a variant of a world may miss them)
        raise BadInput("%s %s: exit %d: %s" % (world, " ".join(sets), r.returncode, r.stderr[-400:]))
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def edges(s):
    return [(e["i"], e["j"], e["formation_error_m"]) for e in s["edges"]]


def pair(values, fmt):
    return " / ".join(fmt(v) for v in values)


# ---- generators over fresh runs ----

def gen_paper_seed1(ctx):
    with tempfile.TemporaryDirectory() as tmp:
        s = run_world(ctx.formsim, "worlds/paper_three_robots.yaml", os.path.join(tmp, "p"))
        k = run_world(ctx.formsim, "worlds/paper_three_robots_kinematic.yaml", os.path.join(tmp, "k"))
    e, ek = edges(s), edges(k)
    c = s["controller"]
    sat = sum(r.get("saturated_ticks", 0) for r in s["robots"])
    return ("The world's own seed alone (`formsim run`, its summary.json): %s mm RMS on edges %s, settled at %s s; "
            "Nash rounds ≤ %d per step, ρ(G⁻¹T) = %.3f; %s. The same scenario on the paper's ideal model "
            "(`worlds/paper_three_robots_kinematic.yaml`) settles at %s s with %s mm.\n" % (
                pair([x[2]["rms_last_10s"] for x in e], mm), " / ".join("%s–%s" % (i[1:], j[1:]) for i, j, _ in e),
                pair([x[2]["settle_time_s"] for x in e], sec), c["iterations_max"], c["nash_dmpc"]["spectral_radius"],
                "no wheel saturation" if sat == 0 else "%d saturated wheel ticks" % sat,
                pair([x[2]["settle_time_s"] for x in ek], sec), pair([x[2]["rms_last_10s"] for x in ek], mm)))


def gen_constrained_table(ctx):
    variants = [("unconstrained + saturation", ["controller.constraints=null"]),
                ("constrained (shipped)", []),
                ("centralized_mpc, same limits", ["controller.type=centralized_mpc"])]
    rows = ["| | settle r1–r2 / r2–r3 | formation RMS | max abs(error), last 10 s | max abs(y_e), last 10 s | "
            "saturated ticks | steps with an active limit | Nash gap (mean) |",
            "|---|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        for n, (label, sets) in enumerate(variants):
            s = run_world(ctx.formsim, "worlds/paper_constrained.yaml", os.path.join(tmp, str(n)), *sets)
            e = edges(s)
            c = s["controller"]
            d = c.get("nash_dmpc") or c.get("centralized_mpc") or {}
            sat = sum(r.get("saturated_ticks", 0) for r in s["robots"])
            active = d.get("constrained_steps_active")
            gap = d.get("nash_gap_rel_mean")
            rows.append("| %s | %s s | %s mm | %s mm | %s mm | %s | %s | %s |" % (
                label, pair([x[2]["settle_time_s"] for x in e], sec), pair([x[2]["rms_last_10s"] for x in e], mm),
                pair([x[2]["max_last_10s"] for x in e], mm), mm(max(r["y_e_m"]["max_last_10s"] for r in s["robots"])),
                "**%d**" % sat, "–" if active is None else "%d" % active, "–" if gap is None else "%.2f %%" % (100 * gap)))
    return "\n".join(rows) + "\n"


# ---- generators over a sweep folder ----

def sweep_jobs(ctx, name):
    """Every manifest run of the sweep folder given as --sweep NAME=DIR: (manifest line, run.json, summary.json);
    a run that is not complete is bad input (the figures would be of part of the study)."""
    d = ctx.sweeps.get(name)
    if not d:
        raise BadInput("this block needs --sweep %s=DIR (a folder of `formsim sweep sweeps/%s.yaml`)" % (name, name))
    jobs = []
    with open(os.path.join(d, "jobs.jsonl")) as f:
        for line in f:
            j = json.loads(line)
            try:
                with open(os.path.join(d, j["out"], "run.json")) as g:
                    r = json.load(g)
                with open(os.path.join(d, j["out"], "summary.json")) as g:
                    s = json.load(g)
            except OSError:
                raise BadInput("%s: run %s is not complete" % (d, j["id"]))
            if r.get("status") != "complete":
                raise BadInput("%s: run %s is %s" % (d, j["id"], r.get("status")))
            jobs.append((j, r, s))
    return jobs


def sweep_runs(ctx, name):
    return [(r, s) for _, r, s in sweep_jobs(ctx, name)]


def median(v):
    v = sorted(v)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def ci95(v):
    from scipy import stats  # the report's own dependency (tools/sweep_report.py)
    n = len(v)
    m = sum(v) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1))
    h = stats.t.ppf(0.975, n - 1) * sd / math.sqrt(n)
    return m, m - h, m + h


def seeds_stats(ctx):
    runs = sweep_runs(ctx, "paper_seeds")
    names = [(e["i"], e["j"]) for e in runs[0][1]["edges"]]
    out = {"n": len(runs), "edges": []}
    for k, (i, j) in enumerate(names):
        rms = [s["edges"][k]["formation_error_m"]["rms_last_10s"] for _, s in runs]
        settle = [s["edges"][k]["formation_error_m"]["settle_time_s"] for _, s in runs]
        settled = [x for x in settle if x is not None]
        out["edges"].append({"name": "%s–%s" % (i, j), "short": "%s–%s" % (i[1:], j[1:]), "rms": rms, "settled": settled})
    out["converged"] = sum(1 for _, s in runs if s["verdict"]["status"] == "converged")
    out["passed"] = sum(1 for r, _ in runs if all(x.get("passed") for x in r.get("expectations", [])))
    out["y_e"] = [max(rb["y_e_m"]["rms_last_10s"] for rb in s["robots"]) for _, s in runs]
    return out


def spread(v, fmt):
    return "%s (%s–%s)" % (fmt(median(v)), fmt(min(v)), fmt(max(v)))


def gen_paper_seeds_summary(ctx):
    st = seeds_stats(ctx)
    e = st["edges"]
    parts = ["formation error |s_ij − s^R_ij| RMS over the last 10 s " +
             " and ".join("%s mm on edge %s" % (spread(x["rms"], mm), x["short"]) for x in e)]
    settles = []
    for x in e:
        if x["settled"]:
            settles.append("edge %s settles below 1 cm at %s s%s" % (
                x["short"], spread(x["settled"], sec),
                "" if len(x["settled"]) == st["n"] else " (in %d of %d runs)" % (len(x["settled"]), st["n"])))
        else:
            settles.append("edge %s never settles below 1 cm" % x["short"])
    parts.append("; ".join(settles))
    parts.append("%d of %d runs end `converged`" % (st["converged"], st["n"]))
    parts.append("|y_e| RMS of the worst robot %s mm" % spread(st["y_e"], mm))
    parts.append("%d of %d seeds meet the world's own `expect:`" % (st["passed"], st["n"]))
    return "; ".join(parts) + ".\n"


def gen_paper_seeds_table(ctx):
    st = seeds_stats(ctx)
    rows = ["| edge | RMS formation error, last 10 s [mm]: median (range) | mean [95 % CI] | settles below 1 cm [s]: median (range) |",
            "|---|---|---|---|"]
    for x in st["edges"]:
        m, lo, hi = ci95(x["rms"])
        settle = ("%s in %d of %d" % (spread(x["settled"], sec), len(x["settled"]), st["n"])) if x["settled"] else "never"
        rows.append("| %s | %s | %s [%s, %s] | %s |" % (x["name"], spread(x["rms"], mm), mm(m), mm(lo), mm(hi), settle))
    rows.append("")
    rows.append("%d of %d runs end `converged`; %d of %d meet the world's own `expect:`. The worst robot's |y_e| RMS "
                "over the last 10 s is %s mm." % (st["converged"], st["n"], st["passed"], st["n"], spread(st["y_e"], mm)))
    return "\n".join(rows) + "\n"


def world_stem(v):
    return "`%s`" % os.path.splitext(os.path.basename(v))[0]


# Each shipped study's table: the cell's label columns (axis key, heading, formatter) and its figure columns
# (heading, metric, statistic, scale, decimals); statistics over the cell's runs of summary.json's `metrics`.
SWEEP_TABLES = {
    "path_seeds": {
        "labels": [("world", "world", world_stem)],
        "columns": [("formation RMS [mm]", "formation_rms_max", "median_range", 1000, 2),
                    ("settle below 1 cm [s]", "settle_time_max", "median_range", 1, 1),
                    ("y_e RMS [mm]", "y_e_rms_max", "median_range", 1000, 2),
                    ("estimation RMS [mm]", "estimation_error_rms_max", "median_range", 1000, 2)]},
    "loss_latency": {
        "labels": [("comms.loss", "loss", str), ("comms.latency", "latency [ms]", lambda v: "%g" % (1000 * float(v)))],
        "columns": [("formation_rms_max [mm]: mean [95 % CI] (range)", "formation_rms_max", "mean_ci_range", 1000, 1),
                    ("settle_time_max [s]: mean (range), runs in which every edge settles", "settle_time_max", "settled", 1, 1)]},
    "controllers": {
        "labels": [("comms.loss", "links", lambda v: "ideal" if float(v) == 0 else "lossy"), ("world", "world", world_stem),
                   ("controller.type", "controller", str)],
        "columns": [("formation_rms_max [mm]: mean [95 % CI] (range)", "formation_rms_max", "mean_ci_range", 1000, 1),
                    ("settle_time_max [s]: mean (range), runs in which every edge settles", "settle_time_max", "settled", 1, 1)]},
    "obstacle_seeds": {
        "labels": [("world", "world", world_stem), ("safety.enabled", "safety layer", lambda v: "on" if v == "true" else "off")],
        "columns": [("runs with a collision (events)", "collisions_max", "runs_with", 1, 0),
                    ("min separation [mm]", "min_separation_m", "min", 1000, 0),
                    ("min clearance [mm]", "min_clearance_m", "min", 1000, 0),
                    ("formation RMS, last 10 s [mm]: median (range)", "formation_rms_max", "median_range", 1000, 1),
                    ("y_e RMS [mm]: median (range)", "y_e_rms_max", "median_range", 1000, 1),
                    ("safety active [%]: median (range)", "safety.active_fraction", "median_range", 100, 0)]},
    "safety_controllers": {
        "labels": [("world", "world", world_stem), ("controller.type", "controller", str),
                   ("safety.enabled", "safety layer", lambda v: "on" if v == "true" else "off")],
        "columns": [("runs with a collision (events)", "collisions_max", "runs_with", 1, 0),
                    ("min separation [mm]", "min_separation_m", "min", 1000, 0),
                    ("min clearance [mm]", "min_clearance_m", "min", 1000, 0),
                    ("formation RMS, last 10 s [mm]: median (range)", "formation_rms_max", "median_range", 1000, 1),
                    ("safety active [%]: median (range)", "safety.active_fraction", "median_range", 100, 0)]},
}


def sweep_cells(ctx, name):
    cells = {}
    for j, _, s in sweep_jobs(ctx, name):
        cells.setdefault(j["cell"], {"axes": j["axes"], "runs": []})["runs"].append(s)
    return list(cells.values())


MISSING = object()


def run_value(s, metric):
    """A run's figure: the expect: metric of that name from summary.json's `metrics` (None for "never"), else
    the scalar at that dotted path of summary.json (e.g. safety.active_fraction); MISSING when it has neither."""
    m = (s.get("metrics") or {}).get(metric)
    if m is not None:
        return None if m["value"] == "never" else m["value"]
    v = s
    for k in metric.split("."):
        if not isinstance(v, dict) or k not in v:
            return MISSING
        v = v[k]
    return v


def fmt_n(x, scale, decimals):
    return "%.*f" % (decimals, x * scale)


def gen_sweep_table(ctx, sweep):
    if sweep not in SWEEP_TABLES:
        raise BadInput("sweep_table: no table for '%s' (known: %s)" % (sweep, ", ".join(SWEEP_TABLES)))
    t = SWEEP_TABLES[sweep]
    head = [h for _, h, _ in t["labels"]] + ["converged"] + [c[0] for c in t["columns"]]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for cell in sweep_cells(ctx, sweep):
        runs = cell["runs"]
        n = len(runs)
        cols = [fmtr(str(cell["axes"][key])) for key, _, fmtr in t["labels"]]
        cols.append("%d/%d" % (sum(1 for s in runs if s["verdict"]["status"] == "converged"), n))
        for _, metric, stat, scale, dec in t["columns"]:
            vals = [v for v in (run_value(s, metric) for s in runs) if v is not MISSING]
            finite = [v for v in vals if v is not None]
            f = lambda x: fmt_n(x, scale, dec)
            if not vals or (not finite and stat in ("runs_with", "min")):  # nothing to measure: the safety layer's
                cols.append("–")  # figures of runs without it, the clearance in a world without obstacles
            elif stat == "runs_with":  # runs whose value is at least 1, of the cell's runs (the values' sum)
                cols.append("%d/%d (%s)" % (sum(1 for v in finite if v >= 1), n, f(sum(finite))))
            elif stat == "min":
                cols.append(f(min(finite)) if len(finite) == len(vals) else "%s, %d of %d" % (f(min(finite)), len(finite), len(vals)))
            elif stat == "median_range":
                cols.append("%s (%s–%s)" % (f(median(finite)), f(min(finite)), f(max(finite))) if len(finite) == len(vals) and vals
                            else "%s (%s–%s), %d of %d" % (f(median(finite)), f(min(finite)), f(max(finite)), len(finite), len(vals))
                            if finite else "never")
            elif stat == "mean_ci_range":
                m, lo, hi = ci95(finite)
                cols.append("%s [%s, %s] (%s–%s)" % (f(m), f(lo), f(hi), f(min(finite)), f(max(finite))))
            elif stat == "settled":
                if not finite:
                    cols.append("never")
                elif len(finite) == 1:
                    cols.append("%s, 1/%d" % (f(finite[0]), n))
                else:
                    cols.append("%s (%s–%s), %d/%d" % (f(sum(finite) / len(finite)), f(min(finite)), f(max(finite)), len(finite), n))
        rows.append("| " + " | ".join(cols) + " |")
    return "\n".join(rows) + "\n"


GENERATORS = {
    "paper_seed1": gen_paper_seed1,
    "constrained_table": gen_constrained_table,
    "paper_seeds_summary": gen_paper_seeds_summary,
    "paper_seeds_table": gen_paper_seeds_table,
    "sweep_table": gen_sweep_table,
}


class Context:
    def __init__(self, formsim, sweeps):
        self.formsim, self.sweeps = formsim, sweeps
        self.cache = {}

    def generate(self, name, arg):
        key = (name, arg)
        if key not in self.cache:
            if name in ("paper_seed1", "constrained_table") and not self.formsim:
                raise BadInput("block '%s' needs --formsim BIN" % name)
            if (name == "sweep_table") != (arg is not None):
                raise BadInput("block '%s' %s" % (name, "needs a study's name: sweep_table SWEEP" if name == "sweep_table" else "takes no argument"))
            self.cache[key] = GENERATORS[name](self, arg) if arg is not None else GENERATORS[name](self)
        return self.cache[key]


def process(path, ctx, only, write):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    opened = text.count("<!-- figures: ")
    blocks = list(BLOCK.finditer(text))
    if opened != len(blocks):
        raise BadInput("%s: %d '<!-- figures: NAME -->' openings but %d complete blocks (each needs '<!-- /figures -->')" % (
            path, opened, len(blocks)))
    differ, out, at = [], [], 0
    for m in blocks:
        name, arg, body = m.group(1), m.group(2), m.group(3)
        line = text.count("\n", 0, m.start()) + 1
        if name not in GENERATORS:
            raise BadInput("%s:%d: unknown figures block '%s' (known: %s)" % (path, line, name, ", ".join(GENERATORS)))
        label = name if arg is None else name + " " + arg
        out.append(text[at:m.start(3)])
        if only and name not in only and label not in only:
            out.append(body)
        else:
            try:
                want = ctx.generate(name, arg)
            except BadInput as e:
                raise BadInput("%s:%d: %s" % (path, line, e))
            if want != body:
                differ.append((label, line, body, want))
            out.append(want)
        at = m.end(3)
    out.append(text[at:])
    if write and differ:
        with open(path, "w", encoding="utf-8") as f:
            f.write("".join(out))
    return differ


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--write", action="store_true", help="rewrite the blocks that differ")
    ap.add_argument("--formsim", help="the formsim binary (blocks made from fresh runs)")
    ap.add_argument("--sweep", action="append", default=[], help="NAME=DIR: a sweep folder (blocks made from a study)")
    ap.add_argument("--only", action="append", help="only this block (repeatable; the others are left as they are)")
    a = ap.parse_args()
    try:
        sweeps = {}
        for s in a.sweep:
            if "=" not in s:
                raise BadInput("--sweep takes NAME=DIR, got %r" % s)
            k, v = s.split("=", 1)
            sweeps[k] = v
        for n in a.only or []:
            if n.split(" ")[0] not in GENERATORS or (n.startswith("sweep_table") and n.split(" ")[-1] not in SWEEP_TABLES):
                raise BadInput("--only: unknown block '%s' (known: %s)" % (n, ", ".join(GENERATORS)))
        ctx = Context(a.formsim, sweeps)
        files = []
        for p in a.files:  # a folder: its *.md
            files += sorted(os.path.join(p, n) for n in os.listdir(p) if n.endswith(".md")) if os.path.isdir(p) else [p]
        bad = 0
        for p in files:
            for name, line, have, want in process(p, ctx, set(a.only or []), a.write):
                bad += 1
                if a.write:
                    print("doc_figures: %s:%d: block '%s' rewritten" % (p, line, name), file=sys.stderr)
                else:
                    print("doc_figures: %s:%d: block '%s' differs from what the program gives "
                          "(tools/doc_figures.py --write regenerates it):" % (p, line, name), file=sys.stderr)
                    sys.stderr.writelines(difflib.unified_diff(have.splitlines(True), want.splitlines(True), "docs", "program"))
    except BadInput as e:
        print("doc_figures: error: %s" % e, file=sys.stderr)
        return 2
    if bad and not a.write:
        return 1
    print("doc_figures: %s" % ("%d block(s) rewritten" % bad if a.write else "every block matches"), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
