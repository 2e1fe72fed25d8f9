#!/usr/bin/env python3
"""The CI perf tier's report (perf/run-ci.sh): figures from the Google Benchmark JSON files and
the land mine runs, each also as a ratio to the machine's floor measured in the same tier, into
perf/ci/latest.json; then a table against perf/ci/baseline.json. Exit 1 when a normalised figure
is slower than its baseline by more than the threshold (it names the figure); exit 0 otherwise,
every change printed."""
import argparse
import datetime
import json
import math
import os
import re
import subprocess
import sys

# The figure of merit of each benchmark family: the first counter found, else the real time.
MERIT = ["ns_per_element_cycle", "ns_per_particle_cycle", "ns_per_particle", "ns_per_slave",
         "s_per_snapshot", "ns_per_element", "ns_per_madd"]


def clean(name):
    """A benchmark's name without the parts the tier itself sets (min_time, real_time)."""
    name = re.sub(r"/min_time:[0-9.]+", "", name)
    name = re.sub(r"/real_time$", "", name)
    return name


def threads_of(name):
    m = re.search(r"threads:(\d+)", name)
    t = int(m.group(1)) if m else 1
    return max(t, 1)  # threads:0 is the serial backend: one thread


def read_benchmarks(raw):
    """Per benchmark, the best (smallest) of its repetitions: on a shared machine interference
    only ever adds time, so the minimum is the steadiest estimate of what the code costs."""
    figures = {}
    for f in sorted(os.listdir(raw)):
        if not f.endswith(".json"):
            continue
        with open(os.path.join(raw, f)) as fh:
            data = json.load(fh)
        for b in data.get("benchmarks", []):
            if b.get("run_type") != "iteration":
                continue
            name = clean(b["run_name"])
            unit, value = "ms", b["real_time"]
            for c in MERIT:
                if c in b:
                    unit, value = c, b[c]
                    break
            old = figures.get(name)
            if old is None or value < old["value"]:
                figures[name] = {"value": value, "unit": unit, "threads": threads_of(name)}
    return figures


def read_runs(raw, prefix, name):
    """The best ms per cycle of the `ejecta run` folders raw/<prefix>_*; threads are the
    cores the run used (ranks x threads), the floor it is divided by."""
    per_cycle = []
    threads = 1
    for d in sorted(os.listdir(raw)):
        p = os.path.join(raw, d, "summary.json")
        if d.startswith(prefix + "_") and os.path.exists(p):
            with open(p) as fh:
                s = json.load(fh)
            per_cycle.append(1e3 * s["loop_time_s"] / max(s["cycles"], 1))
            threads = int(s.get("threads", 1)) * int(s.get("ranks", 1))
    if not per_cycle:
        return {}
    return {name: {"value": min(per_cycle), "unit": "ms_per_cycle", "threads": threads}}


def floors(figures):
    """Per thread count, the floor each figure is divided by: the arithmetic loop's ns per
    multiply-add (it follows the machine's clock and core type). The triad is measured and
    reported but not divided by: on the shared VM of the noise study it added spread (median
    spread 0.62 with it alone, 0.47 with the geometric mean of both, 0.35 with the arithmetic
    loop alone, 0.35 raw; perf/RESULTS.md)."""
    out = {}
    for t in (1, 2):
        ari = figures.get(f"BM_MachineCompute/threads:{t}")
        if ari:
            out[t] = ari["value"]
    return out


def machine():
    info = {"cores": os.cpu_count()}
    try:
        with open("/proc/cpuinfo") as fh:
            text = fh.read()
        m = re.search(r"model name\s*:\s*(.*)", text)
        info["cpu"] = m.group(1).strip() if m else "unknown"
        m = re.search(r"flags\s*:\s*(.*)", text)
        flags = set(m.group(1).split()) if m else set()
        info["flags"] = sorted(flags & {"sse4_2", "avx", "avx2", "fma", "avx512f", "avx512vl"})
    except OSError:
        info["cpu"] = "unknown"
    try:
        info["commit"] = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"],
                                        capture_output=True, text=True).stdout.strip()
    except OSError:
        info["commit"] = "unknown"
    info["date"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return info


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raw", required=True)
    ap.add_argument("--baseline", required=True)
    ap.add_argument("--latest", required=True)
    ap.add_argument("--threshold", type=float, default=None,
                    help="normalised slowdown that fails the tier (default: the baseline's)")
    ap.add_argument("--update-baseline", action="store_true")
    a = ap.parse_args()

    figures = read_benchmarks(a.raw)
    figures.update(read_runs(a.raw, "landmine", "landmine/small_flat_plate/30us"))
    figures.update(read_runs(a.raw, "mpi2", "mpi/2ranks/scaling_cube_48/100cycles"))
    fl = floors(figures)
    if not fl:
        print("perf tier: the machine floor benchmarks did not run", file=sys.stderr)
        return 2
    for name, f in figures.items():
        f["ratio"] = f["value"] / fl.get(f["threads"], fl[min(fl)])
    latest = {"machine": machine(), "floor": {str(t): v for t, v in fl.items()},
              "figures": figures}
    with open(a.latest, "w") as fh:
        json.dump(latest, fh, indent=2, sort_keys=True)

    base = {}
    if os.path.exists(a.baseline):
        with open(a.baseline) as fh:
            base = json.load(fh)
    threshold = a.threshold or base.get("threshold", 1.5)
    print(f"perf tier on {latest['machine'].get('cpu')}, {latest['machine']['cores']} cores, "
          f"commit {latest['machine'].get('commit')}; floor (ns) "
          + ", ".join(f"{t} thread(s) {v:.3f}" for t, v in sorted(fl.items())))
    print(f"{'figure':62s} {'value':>12s} {'unit':22s} {'ratio':>9s} {'baseline':>9s} {'change':>8s}")
    slower = []
    for name in sorted(figures):
        f = figures[name]
        b = base.get("figures", {}).get(name)
        change = f["ratio"] / b["ratio"] if b else None
        mark = ""
        if change is not None and change > threshold:
            slower.append((name, change))
            mark = "  SLOWER"
        print(f"{name:62s} {f['value']:12.4g} {f['unit']:22s} {f['ratio']:9.4g} "
              f"{(b['ratio'] if b else float('nan')):9.4g} "
              f"{(change if change is not None else float('nan')):8.3f}{mark}")
    missing = sorted(set(base.get("figures", {})) - set(figures))
    for name in missing:
        print(f"{name:62s} missing from this run (in the baseline)")
    if a.update_baseline:
        latest["threshold"] = threshold
        with open(a.baseline, "w") as fh:
            json.dump(latest, fh, indent=2, sort_keys=True)
        print(f"baseline written: {a.baseline} (note the update in perf/RESULTS.md)")
        return 0
    if not base:
        print(f"no baseline at {a.baseline}: nothing compared (run with --update-baseline)")
        return 0
    if slower:
        for name, change in slower:
            print(f"perf tier FAILED: {name} is {change:.2f}x slower than the baseline after "
                  f"normalisation (threshold {threshold}x)")
        return 1
    print(f"perf tier passed: no normalised figure slower than {threshold}x its baseline")
    return 0


if __name__ == "__main__":
    sys.exit(main())
