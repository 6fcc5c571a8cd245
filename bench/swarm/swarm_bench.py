#!/usr/bin/env python3
"""Swarm-scale benchmark (issue 14): start-up at N = 100/1000/3000 on the unicycle plant, the full loop
(Bullet + EKF + Nash DMPC + trace) of worlds/swarm_100.yaml and swarm_1000.yaml with 1 and 2 threads, and
the size of their trace files. Prints a Markdown table of figures read from each run's run.json, with the
load average beside them (BENCHMARKS.md). Usage: bench/swarm/swarm_bench.py --formsim build/src/apps/formsim
[--skip-1000] [--duration S] [--repeats K].

A shared machine's speed drifts by 15 % and more from one minute to the next, so the loop runs are repeated K
times with 1 and 2 threads in alternating order, and the speed-up is the median over the repeats of each
adjacent pair's ratio (with its range). Each repeat also runs two 1-thread copies of the world at once, as two
processes: `ceiling` = 2 x the 1-thread loop time / their time, what two cores of this machine give this
workload (shared caches and memory, the host), the bound for the 2-thread speed-up. Per stage of the loop
(run.json stage_wall_time_s) the same median ratio shows which stages scale."""
import argparse, json, os, pathlib, re, statistics, subprocess, sys, tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]


def command(formsim, world, out, threads):
    return [formsim, "run", str(world), "--out", str(out), "--threads", str(threads), "--progress", "off"]


def finished(world, out, t):
    if t.returncode not in (0, 3):
        sys.exit(f"{world}: exit {t.returncode}\n{t.stderr[-2000:]}")
    return json.loads((out / "run.json").read_text())


def run(formsim, world, out, threads):
    return finished(world, out, subprocess.run(command(formsim, world, out, threads), capture_output=True, text=True))


def run_pair(formsim, world, out_a, out_b):
    """Two 1-thread runs at once (two processes); the run.json of each."""
    procs = [(o, subprocess.Popen(command(formsim, world, o, 1), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
             for o in (out_a, out_b)]
    results = []
    for o, p in procs:
        _, err = p.communicate()
        results.append(finished(world, o, subprocess.CompletedProcess(p.args, p.returncode, "", err)))
    return results


def median_range(values):
    return f"{statistics.median(values):.2f} ({min(values):.2f}-{max(values):.2f})"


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
    ap.add_argument("--repeats", type=int, default=3, help="alternating 1-/2-thread pairs per loop row (median)")
    a = ap.parse_args()
    if a.repeats < 1 or a.duration <= 0:
        ap.error("--repeats must be >= 1 and --duration > 0")
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="swarm_bench_"))
    print(f"load average before: {os.getloadavg()}")
    print("| what | N | threads | setup [s] | loop RTF | end-to-end RTF | speedup vs 1 thread | ceiling | peak RSS / robot [MB] | trace.csv [MB] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in (100, 300, 1000, 3000):
        w = tmp / f"w_unicycle_{n}.yaml"
        w.write_text(world_text(n, "unicycle", 0.15))
        r = run(a.formsim, w, tmp / f"o_unicycle_{n}", 1)
        print(f"| start-up, unicycle (one control period) | {n} | 1 | {r['setup_time_s']:.2f} | {r['real_time_factor']:.3g} | "
              f"{r['real_time_factor_end_to_end']:.3g} | | | {r['peak_rss_per_robot_bytes'] / 1e6:.3f} | |", flush=True)
    stage_rows = []
    for n in (100,) if a.skip_1000 else (100, 1000):
        what = "full loop, Bullet + EKF + Nash + trace 10 Hz"
        w = tmp / f"w_bullet_{n}.yaml"
        w.write_text(world_text(n, "bullet", a.duration))
        by_threads = {1: [], 2: []}
        speedups, ceilings = [], []
        for k in range(a.repeats):
            order = (1, 2) if k % 2 == 0 else (2, 1)  # alternate, so that a drift hits both alike
            got = {th: run(a.formsim, w, tmp / f"o_bullet_{n}_{th}_{k}", th) for th in order}
            for th in (1, 2):
                by_threads[th].append(got[th])
            speedups.append(got[2]["real_time_factor"] / got[1]["real_time_factor"])
            pair = run_pair(a.formsim, w, tmp / f"o_pair_{n}_a_{k}", tmp / f"o_pair_{n}_b_{k}")
            ceilings.append(2.0 * got[1]["wall_time_s"] / max(p["wall_time_s"] for p in pair))
        for th in (1, 2):
            runs = by_threads[th]
            r = runs[0]
            trace = (tmp / f"o_bullet_{n}_{th}_0" / "trace.csv").stat().st_size / 1e6
            rtf = statistics.median(x["real_time_factor"] for x in runs)
            e2e = statistics.median(x["real_time_factor_end_to_end"] for x in runs)
            setup = statistics.median(x["setup_time_s"] for x in runs)
            print(f"| {what} | {n} | {th} | {setup:.2f} | {rtf:.3g} | {e2e:.3g} | "
                  f"{median_range(speedups) if th == 2 else ''} | {median_range(ceilings) if th == 2 else ''} | "
                  f"{r['peak_rss_per_robot_bytes'] / 1e6:.3f} | {trace:.2f} |", flush=True)
        stages = by_threads[1][0]["stage_wall_time_s"].keys()
        for st in stages:
            one = [x["stage_wall_time_s"][st] for x in by_threads[1]]
            ratios = [a1 / a2 for a1, a2 in zip(one, (x["stage_wall_time_s"][st] for x in by_threads[2])) if a2 > 0]
            share = statistics.median(t / x["wall_time_s"] for t, x in zip(one, by_threads[1]))
            stage_rows.append(f"| {n} | {st} | {100 * share:.1f} % | {median_range(ratios) if ratios else '-'} |")
    print("\nLoop stages (run.json stage_wall_time_s): share of the 1-thread loop, and the 2-thread speed-up (median, range)\n")
    print("| N | stage | share (1 thread) | speedup |")
    print("|---|---|---|---|")
    print("\n".join(stage_rows))
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
