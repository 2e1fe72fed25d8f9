#!/usr/bin/env python3
"""The perf tier's noise study: the spread of each figure over repeated tier runs on one machine,
raw and normalised by the machine floor, and the largest normalised slowdown a run showed
against the median run (what a threshold must stay above).
Usage: perf/ci/noise.py [--write-baseline PATH --threshold X] latest_1.json latest_2.json ...
With --write-baseline, the baseline is each figure's median over the runs (value and ratio),
which a later run is compared with, rather than any one run."""
import argparse
import json
import statistics
import sys


def spread(values):
    """(max - min) / median."""
    m = statistics.median(values)
    return (max(values) - min(values)) / m if m else float("nan")


def ratio(run, name):
    """The figure over the arithmetic loop's ns per multiply-add at its thread count (the
    tier's normalisation, perf/ci/report.py)."""
    f = run["figures"][name]
    t = f["threads"] if f["threads"] in (1, 2) else 1
    return f["value"] / run["figures"][f"BM_MachineCompute/threads:{t}"]["value"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--write-baseline")
    ap.add_argument("--threshold", type=float, default=1.5)
    a = ap.parse_args()
    runs = [json.load(open(p)) for p in a.runs]
    for r in runs:  # ratios recomputed with the tier's normalisation
        for n in r["figures"]:
            r["figures"][n]["ratio"] = ratio(r, n)
    names = sorted(set.intersection(*(set(r["figures"]) for r in runs)))
    print(f"{len(runs)} runs")
    print(f"{'figure':62s} {'raw spread':>10s} {'norm spread':>11s} {'worst norm/median':>18s}")
    raw_all, norm_all, worst_all = [], [], 1.0
    for n in names:
        raw = [r["figures"][n]["value"] for r in runs]
        norm = [r["figures"][n]["ratio"] for r in runs]
        worst = max(norm) / statistics.median(norm)
        worst_all = max(worst_all, worst)
        if not n.startswith("BM_Machine"):
            raw_all.append(spread(raw))
            norm_all.append(spread(norm))
        print(f"{n:62s} {spread(raw):10.3f} {spread(norm):11.3f} {worst:18.3f}")
    floors = {t: [float(r["floor"][t]) for r in runs] for t in runs[0]["floor"]}
    for t, v in sorted(floors.items()):
        print(f"floor, {t} thread(s): spread {spread(v):.3f}")
    # Other floors, for the choice: the triad alone, the geometric mean of both, the arithmetic
    # loop alone (the tier's).
    for label, part in (("triad only", "BM_MachineTriad"), ("arithmetic only", "BM_MachineCompute")):
        sp = []
        for n in names:
            if n.startswith("BM_Machine"):
                continue
            t = runs[0]["figures"][n]["threads"]
            key = f"{part}/threads:{t if t in (1, 2) else 1}"
            sp.append(spread([r["figures"][n]["value"] / r["figures"][key]["value"] for r in runs]))
        print(f"median spread normalised by the {label}: {statistics.median(sp):.3f}")
    print(f"median spread of the figures: raw {statistics.median(raw_all):.3f}, "
          f"normalised {statistics.median(norm_all):.3f}; largest normalised run/median "
          f"{worst_all:.3f}")
    if a.write_baseline:
        base = {"machine": runs[-1]["machine"], "threshold": a.threshold, "runs": len(runs),
                "figures": {}}
        for n in names:
            base["figures"][n] = {
                "value": statistics.median(r["figures"][n]["value"] for r in runs),
                "ratio": statistics.median(r["figures"][n]["ratio"] for r in runs),
                "unit": runs[0]["figures"][n]["unit"], "threads": runs[0]["figures"][n]["threads"]}
        with open(a.write_baseline, "w") as fh:
            json.dump(base, fh, indent=2, sort_keys=True)
        print(f"baseline written: {a.write_baseline} (medians of {len(runs)} runs)")


if __name__ == "__main__":
    main()
