#!/usr/bin/python3
"""Every shipped formation controller on the paper's world, side by side (issue 9).

Runs each controller's world (the paper's robots, circles, chain and start poses; Bullet, EKF estimates,
seed 1, 45 s) over ideal links and over 20 % lossy links (comms: {latency: 0, loss: 0.2}; a centralized
controller exchanges no messages, so it has no lossy row), and prints one Markdown table from each run's
summary.json:

  formation RMS / settle   per edge (edges[].formation_error_m: rms_last_10s, settle_time_s)
  max |y_e|                max over robots of robots[].y_e_m.max_last_10s (ground truth) [m]
  wheel sat.               sum over robots of robots[].saturated_ticks (commands scaled at the motor limit)
  messages                 controller.messages_sent (one per neighbour edge per send)
  lost                     sum over links of links[].dropped (lossy runs)
  time/step                controller.time_per_step_us: median over control steps of the time inside the
                           controller's calls (all robots, all rounds) [us] - machine-dependent; compare
                           within one run of this script only (the load average is printed)

  tools/compare_controllers.py --formsim build/src/apps/formsim [--plugin LIB.so] [--out DIR]

--plugin adds the example plug-in (examples/controllers/, built e.g. as build/tests/integration/
libtest_plugin_follower.so) on the same world. Worlds are written with absolute model paths into --out
(default: a temporary folder); their `expect:` is dropped (the thresholds belong to the shipped worlds).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# (label, shipped world) - one per shipped formation controller, all on the paper's scenario.
CONTROLLERS = [
    ("nash_dmpc", "paper_three_robots"),
    ("centralized_mpc", "paper_centralized_mpc"),
    ("consensus", "paper_consensus"),
    ("leader_follower", "paper_leader_follower"),
]
LOSSY = "comms:\n  latency: 0.0\n  loss: 0.2\n"


def world_text(name, lossy, plugin=None):
    with open(os.path.join(ROOT, "worlds", name + ".yaml")) as f:
        s = f.read()
    s = s.replace("urdf: ../models/", "urdf: " + os.path.join(ROOT, "models") + "/")
    s = s[: s.index("\nexpect:") + 1] if "\nexpect:" in s else s
    s = re.sub(r"\ncomms:\n(  .*\n)+", "\n", s)  # the link settings are this script's
    if plugin:
        s = re.sub(r"\ncontroller:\n(  .*\n|\s*#.*\n)+", "\ncontroller:\n  type: plugin\n  period: 0.15\n  library: "
                   + plugin + "\n", s)
    if lossy:
        s = s.replace("\noutput:", "\n" + LOSSY + "output:")
    return s


def run(formsim, text, out):
    os.makedirs(out, exist_ok=True)
    world = os.path.join(out, "world.yaml")
    with open(world, "w") as f:
        f.write(text)
    subprocess.run([formsim, "run", world, "--out", os.path.join(out, "run")], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "run", "summary.json")) as f:
        return json.load(f)


def fmt_settle(e):
    t = e["formation_error_m"].get("settle_time_s")
    return "never" if t is None else f"{t:.2f}"


def row(label, links, s):
    edges = s["edges"]
    c = s["controller"]
    rms = " / ".join(f"{1e3 * e['formation_error_m']['rms_last_10s']:.1f}" for e in edges)
    settle = " / ".join(fmt_settle(e) for e in edges)
    y_e = max(r["y_e_m"]["max_last_10s"] for r in s["robots"])
    sat = sum(r["saturated_ticks"] for r in s["robots"])
    lost = sum(l["dropped"] for l in s.get("links", [])) if "links" in s else "–"
    return (f"| {label} | {links} | {s['verdict']['status']} | {rms} | {settle} | {1e3 * y_e:.1f} | {sat} | "
            f"{c['messages_sent']} | {lost} | {c['time_per_step_us']:.1f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--formsim", required=True)
    ap.add_argument("--plugin", help="the example plug-in's shared library (optional)")
    ap.add_argument("--out", help="keep the worlds and run directories here")
    a = ap.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="formsim-compare-")
    formsim = os.path.abspath(a.formsim)
    cases = list(CONTROLLERS)
    if a.plugin:
        cases.append(("plugin (examples/controllers)", "paper_three_robots"))
    print(f"load average before: {os.getloadavg()[0]:.1f} {os.getloadavg()[1]:.1f} {os.getloadavg()[2]:.1f}")
    lines = ["| controller | links | verdict | formation RMS r1–r2 / r2–r3 [mm] | settle [s] | max abs(y_e) [mm] "
             "| wheel sat. [ticks] | messages | lost | time/step [us] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for label, world in cases:
        plugin = os.path.abspath(a.plugin) if label.startswith("plugin") else None
        for lossy in (False, True):
            if lossy and label == "centralized_mpc":
                continue  # a centralized controller exchanges no messages: no links to lose them on
            s = run(formsim, world_text(world, lossy, plugin), os.path.join(out, f"{world}{'-plugin' if plugin else ''}"
                                                                            f"{'-lossy' if lossy else ''}"))
            lines.append(row(label, "20 % loss" if lossy else "ideal", s))
    print("\n".join(lines))
    print(f"load average after: {os.getloadavg()[0]:.1f} {os.getloadavg()[1]:.1f} {os.getloadavg()[2]:.1f}")
    print(f"runs in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
