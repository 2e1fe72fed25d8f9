#!/usr/bin/env python3
"""Speed against error on the small land mine bed (issue 16).

Runs inputs/landmine/small_flat_plate.toml (a quarter model) at several resolutions, with
NQ = 1 and NQ = 2, hybrid against all-SPH and all-FEM, and reports for each run the full
model's plate impulse at 100 us, its error against the finest hybrid NQ = 1 run, the energy
ratio, the wall time and the core-seconds (wall time x threads). Every run uses the same
settings apart from the resolution and the method's own ones:
  - core cells c (the charge is 8 mm high, so 8 / c elements through it), the bed's outer
    cells 2 c, the plate's cells 1.25 c in plane and 2.5 mm / (4 / c) through its 5 mm;
  - NQ = 2 with the contact damping the method uses for it (10 %, NQ = 1: 20 %);
  - sph.dead = {expansion = 1000}: gas that vents into vacuum becomes dead point masses (without
    it the 2 mm bed stops at 43 us, docs/user/landmine.md section 6b).

Writes <out>/results.json, <out>/speed_vs_error.md (the table) and <out>/speed_vs_error.png.
Runs that exist (summary.json present) are read, not rerun, so the study can be resumed.

  python3 perf/speed_vs_error.py --out perf/speed_vs_error            # the whole matrix
  python3 perf/speed_vs_error.py --out /tmp/sve --cases h1_4,h1_2     # some cases
  python3 perf/speed_vs_error.py --out /tmp/sve --cases a1_4 --reference-impulse 3.3178 \
      --also perf/speed_vs_error/after_d75/results.json      # with an earlier study's rows
  python3 perf/speed_vs_error.py --out /tmp/sve6 --cases h2_2.67,h2_2,sph_2.67,fem_2.67,sph_2,fem_2 \
      --reference-impulse 3.3178 \
      --also perf/speed_vs_error/after_d75/results.json,perf/speed_vs_error/after_d76/results.json
"""
import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DECK = os.path.join(ROOT, "inputs", "landmine", "small_flat_plate.toml")


def case(name, method, nq, core_mm, h="cslh8"):
    return {"name": name, "method": method, "nq": nq, "core_mm": core_mm, "h": h}


# Core cell sizes that divide the charge (16 x 8 mm) and the core (16 x 24 mm).
CASES = [
    case("h1_4", "hybrid", 1, 4.0),
    case("h1_2.67", "hybrid", 1, 8.0 / 3.0),
    case("h1_2", "hybrid", 1, 2.0),
    case("h1_1.6", "hybrid", 1, 1.6),
    case("h2_4", "hybrid", 2, 4.0),
    case("sph_4", "sph", 1, 4.0),
    case("fem_4", "fem", 1, 4.0),
    case("h2_2.67", "hybrid", 2, 8.0 / 3.0),
    case("h2_2", "hybrid", 2, 2.0),
    case("sph_2.67", "sph", 1, 8.0 / 3.0),
    case("fem_2.67", "fem", 1, 8.0 / 3.0),
    case("sph_2", "sph", 1, 2.0),
    case("fem_2", "fem", 1, 2.0),
    # The charge's h = "auto" at CSLH 1.2 in place of CSLH 8 (D-76).
    case("a1_4", "hybrid", 1, 4.0, "auto"),
    case("a1_2.67", "hybrid", 1, 8.0 / 3.0, "auto"),
    case("a1_2", "hybrid", 1, 2.0, "auto"),
    case("a1_1.6", "hybrid", 1, 1.6, "auto"),
]  # cheapest first within a kind, so a study cut short has the coarse points
REFERENCE = "h1_1.6"  # the finest hybrid NQ = 1 run


def overrides(c):
    core = c["core_mm"]
    n = 4.0 / core
    s = [
        f'mesh.1.core_size="{core:.15g} mm"',
        f'mesh.1.max_size="{2 * core:.15g} mm"',
        f"mesh.0.cells=[{round(16 * n)}, {round(16 * n)}, {round(2 * n)}]",
        "sph.dead={expansion=1000}",
        f'run.method="{c["method"]}"',
    ]
    if c["nq"] != 1:
        s += [
            f"part.soil.conversion={{nq = {c['nq']}, principal_strain = 0.25}}",
            f'part.charge.conversion={{nq = {c["nq"]}, failure_time = "10.5 us"}}',
            "contact.ejecta_on_plate.damping=10",
        ]
    if c.get("h") == "auto":
        s += ['part.charge.conversion.h="auto"', "part.charge.sph.cslh=1.2"]
    return s


def run(c, binary, out, threads):
    d = os.path.join(out, c["name"])
    summary = os.path.join(d, "summary.json")
    if not os.path.exists(summary):
        cmd = [binary, "run", DECK, "--out", d, "--quiet", "--threads", str(threads)]
        for s in overrides(c):
            cmd += ["--set", s]
        print(" ".join(cmd), flush=True)
        t0 = time.time()
        p = subprocess.run(cmd, capture_output=True, text=True)
        print(f"  {c['name']}: exit {p.returncode} after {time.time() - t0:.0f} s", flush=True)
        if not os.path.exists(summary):
            return {**c, "status": f"no summary (exit {p.returncode})", "stderr": p.stderr[-400:]}
    with open(summary) as f:
        m = json.load(f)
    factor = m["symmetry"]["full_model_factor"]
    imp = m["contacts"]["ejecta_on_plate"]["impulse_Ns"][2] * factor
    e = m["energies_J"]
    return {
        **c,
        "status": m["status"],
        "end_time_s": m["end_time_s"],
        "impulse_Ns": imp,
        "energy_balance_error": m["energy_balance_error"],
        "plain_contact_energy_J": m["contacts"].get("particles_on_plain_soil", {}).get("energy_J"),
        "wall_s": m["wall_time_s"],
        "threads": m["threads"],
        "core_s": m["wall_time_s"] * m["threads"],
        "elements": m["counts"]["elements"],
        "particles": m["counts"]["particles"],
        "cycles": m["cycles"],
        "commit": m.get("commit"),
        "total_energy_J": e.get("total") if isinstance(e, dict) else None,
    }


def table(rows, ref):
    lines = [
        "| case | method | NQ | core cell (mm) | elements | particles | status | impulse (N s) | "
        "error vs " + REFERENCE + " | energy error | wall (s) | core-s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if "impulse_Ns" not in r:
            lines.append(f"| {r['name']} | {r['method']} | {r['nq']} | {r['core_mm']:.3g} | | | "
                         f"{r['status']} | | | | | |")
            continue
        err = (r["impulse_Ns"] / ref - 1.0) * 100.0 if ref else float("nan")
        lines.append(
            f"| {r['name']} | {r['method']} | {r['nq']} | {r['core_mm']:.3g} | {r['elements']} | "
            f"{r['particles']} | {r['status']} (t = {r['end_time_s'] * 1e6:.1f} us) | "
            f"{r['impulse_Ns']:.4f} | {err:+.1f} % | {r['energy_balance_error']:.2e} | "
            f"{r['wall_s']:.0f} | {r['core_s']:.0f} |")
    return "\n".join(lines)


def plot(rows, ref, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no PNG", file=sys.stderr)
        return
    fig, ax = plt.subplots(figsize=(7, 4.5))
    styles = {("hybrid", 1, "cslh8"): ("o-", "hybrid NQ = 1"),
              ("hybrid", 2, "cslh8"): ("s-", "hybrid NQ = 2"),
              ("hybrid", 1, "auto"): ("D-", 'hybrid NQ = 1, charge h = "auto"'),
              ("sph", 1, "cslh8"): ("^--", "all-SPH"), ("fem", 1, "cslh8"): ("v:", "all-FEM")}
    for key, (style, label) in styles.items():
        pts = [r for r in rows if (r["method"], r["nq"], r.get("h", "cslh8")) == key
               and "impulse_Ns" in r
               and r["status"] == "completed" and r["name"] != REFERENCE]
        if not pts:
            continue
        pts.sort(key=lambda r: r["core_s"])
        ax.plot([r["core_s"] for r in pts], [abs(r["impulse_Ns"] / ref - 1) * 100 for r in pts],
                style, label=label)
        for r in pts:
            ax.annotate(f"{r['core_mm']:.3g} mm", (r["core_s"], abs(r["impulse_Ns"] / ref - 1) * 100),
                        fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axhline(5.0, color="grey", lw=0.8, ls="--")
    ax.set_xscale("log")
    ax.set_xlabel("cost (core-seconds, 2-core machine)")
    ax.set_ylabel(f"|impulse error| against {REFERENCE} (%)")
    ax.set_title("Small land mine bed, 100 us: speed against error")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print("wrote", path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "bin", "ejecta"))
    ap.add_argument("--out", default=os.path.join(ROOT, "perf", "speed_vs_error"))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--cases", default="", help="comma-separated case names (default: all)")
    ap.add_argument("--reference-impulse", type=float, default=None,
                    help="the reference's impulse (N s) when its run is not among the cases")
    ap.add_argument("--also", default="",
                    help="earlier studies' results.json (comma-separated) whose runs join the "
                         "table and plot")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    wanted = set(a.cases.split(",")) if a.cases else None
    rows = [run(c, a.bin, a.out, a.threads) for c in CASES if not wanted or c["name"] in wanted]
    for also in filter(None, a.also.split(",")):
        with open(also) as f:
            mine = {r["name"] for r in rows}
            rows += [r for r in json.load(f)["runs"] if r["name"] not in mine]
    ref_row = next((r for r in rows if r["name"] == REFERENCE and "impulse_Ns" in r), None)
    ref = ref_row["impulse_Ns"] if ref_row else a.reference_impulse
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump({"reference": REFERENCE, "reference_impulse_Ns": ref, "runs": rows}, f, indent=1)
    t = table(rows, ref)
    with open(os.path.join(a.out, "speed_vs_error.md"), "w") as f:
        f.write(t + "\n")
    print(t)
    if ref:
        plot(rows, ref, os.path.join(a.out, "speed_vs_error.png"))


if __name__ == "__main__":
    main()
