#!/usr/bin/python3
"""tools/doc_figures.py's sweep_table on a small made-up sweep folder: the figures a table cell shows (runs
with a collision and the events' sum, the smallest distance, median and range, a summary.json scalar by its
dotted path, "–" where the runs have nothing to show) are computed from the runs, and a block that no
longer says what the runs give fails. Usage: doc_figures_sweep_table_test.py SOURCE_DIR"""
import json
import os
import subprocess
import sys
import tempfile

src = sys.argv[1]
tool = os.path.join(src, "tools", "doc_figures.py")


def summary(events, sep, clr, rms, active):
    s = {"verdict": {"status": "converged" if rms < 0.01 else "not_converged"},
         "metrics": {"collisions_max": {"value": events}, "min_separation_m": {"value": sep},
                     "min_clearance_m": {"value": clr}, "formation_rms_max": {"value": rms}}}
    if active is not None:
        s["safety"] = {"active_fraction": active}
    return s


# two cells of the study's table (world x controller x layer), two seeds each
runs = [("../worlds/obstacle_gate.yaml", "nash_dmpc", "true", 1, summary(0, 0.61, 0.14, 0.0012, 0.10)),
        ("../worlds/obstacle_gate.yaml", "nash_dmpc", "true", 2, summary(0, 0.59, 0.12, 0.0010, 0.12)),
        ("../worlds/obstacle_gate.yaml", "nash_dmpc", "false", 1, summary(3, 0.50, -0.004, 0.0011, None)),
        ("../worlds/obstacle_gate.yaml", "nash_dmpc", "false", 2, summary(0, 0.52, 0.002, 0.0301, None))]
with tempfile.TemporaryDirectory() as d:
    with open(os.path.join(d, "jobs.jsonl"), "w") as jobs:
        for k, (world, ctl, layer, seed, s) in enumerate(runs):
            out = "runs/r%d" % k
            os.makedirs(os.path.join(d, out))
            json.dump({"status": "complete"}, open(os.path.join(d, out, "run.json"), "w"))
            json.dump(s, open(os.path.join(d, out, "summary.json"), "w"))
            jobs.write(json.dumps({"index": k, "id": "r%d" % k, "cell": "c_%s" % layer, "out": out, "seed": seed,
                                   "axes": {"world": world, "controller.type": ctl, "safety.enabled": layer,
                                            "seed": str(seed)}}) + "\n")
    doc = os.path.join(d, "doc.md")
    with open(doc, "w") as f:
        f.write("x\n<!-- figures: sweep_table safety_controllers -->\n<!-- /figures -->\n")
    cmd = ["/usr/bin/python3", tool, "--sweep", "safety_controllers=" + d, doc]
    r = subprocess.run(cmd + ["--write"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    text = open(doc).read()
    rows = [l for l in text.splitlines() if l.startswith("| `obstacle_gate`")]
    want = ["| `obstacle_gate` | nash_dmpc | on | 2/2 | 0/2 (0) | 590 | 120 | 1.1 (1.0–1.2) | 11 (10–12) |",
            "| `obstacle_gate` | nash_dmpc | off | 1/2 | 1/2 (3) | 500 | -4 | 15.6 (1.1–30.1) | – |"]
    assert rows == want, "\n".join(rows)
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr  # the block just written matches
    open(doc, "w").write(text.replace("| 1/2 (3) |", "| 0/2 (0) |"))
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 1 and "block 'sweep_table safety_controllers' differs" in r.stderr, (r.returncode, r.stderr)
print("doc_figures_sweep_table_test: ok")
