#!/usr/bin/env python3
"""Swarm-scale benchmark (issue 14): start-up at N = 100/1000/3000 on the unicycle plant, the full loop
(Bullet + EKF + Nash DMPC + trace) of worlds/swarm_100.yaml and swarm_1000.yaml with 1 and 2 threads, and
the size of their trace files. Prints a Markdown table of figures read from each run's run.json, with the
load average beside them (BENCHMARKS.md). Usage: bench/swarm/swarm_bench.py --formsim build/src/apps/formsim
[--skip-1000] [--duration S]."""
import argparse, json, os, pathlib, re, subprocess, sys, tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]


def run(formsim, world, out, threads):
    t = subprocess.run([formsim, "run", str(world), "--out", str(out), "--threads", str(threads), "--progress", "off"],
                       capture_output=True, text=True)
    if t.returncode not in (0, 3):
        sys.exit(f"{world}: exit {t.returncode}\n{t.stderr[-2000:]}")
    return json.loads((out / "run.json").read_text())


def world_text(n, plant, duration):
    text = (ROOT / "worlds" / "swarm_1000.yaml").read_text()
    text = text.replace("count: 1000", f"count: {n}").replace("../models", str(ROOT / "models"))
    text = re.sub(r"^duration: .*$", f"duration: {duration}", text, flags=re.M)
    if plant == "unicycle":
        text = text.replace("physics:", "plant: unicycle\nphysics:", 1)
    return text


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--formsim", required=True)
    ap.add_argument("--skip-1000", action="store_true", help="leave out the 1000-robot Bullet loop")
    ap.add_argument("--duration", type=float, default=2.0, help="simulated seconds of the loop runs")
    a = ap.parse_args()
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="swarm_bench_"))
    print(f"load average before: {os.getloadavg()}")
    print("| what | N | threads | setup [s] | loop RTF | end-to-end RTF | speedup vs 1 thread | peak RSS / robot [MB] | trace.csv [MB] |")
    print("|---|---|---|---|---|---|---|---|---|")
    rows = [("start-up, unicycle (one control period)", n, "unicycle", 0.15, [1]) for n in (100, 300, 1000, 3000)]
    rows += [("full loop, Bullet + EKF + Nash + trace 10 Hz", 100, "bullet", a.duration, [1, 2])]
    if not a.skip_1000:
        rows += [("full loop, Bullet + EKF + Nash + trace 10 Hz", 1000, "bullet", a.duration, [1, 2])]
    for what, n, plant, duration, threads in rows:
        w = tmp / f"w_{plant}_{n}.yaml"
        w.write_text(world_text(n, plant, duration))
        one_thread_rtf = None
        for th in threads:
            out = tmp / f"o_{plant}_{n}_{th}"
            r = run(a.formsim, w, out, th)
            trace = (out / "trace.csv").stat().st_size / 1e6
            if th == 1:
                one_thread_rtf = r["real_time_factor"]
            # --threads drives the per-robot stages and the physics shards: the loop's 2-thread speedup (issue 14).
            speedup = f"{r['real_time_factor'] / one_thread_rtf:.2f}" if one_thread_rtf and th > 1 else ""
            print(f"| {what} | {n} | {th} | {r['setup_time_s']:.2f} | {r['real_time_factor']:.3g} | "
                  f"{r['real_time_factor_end_to_end']:.3g} | {speedup} | {r['peak_rss_per_robot_bytes'] / 1e6:.3f} | {trace:.2f} |",
                  flush=True)
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
