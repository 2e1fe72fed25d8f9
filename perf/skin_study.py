#!/usr/bin/env python3
"""The SPH Verlet skin against cost and memory (issue 19: "a skin chosen by measured cost").

Runs each deck at several `[sph] skin` values (a fraction of the smallest initial h; the
default is 0.4) and reports per value: the loop time (the best of --repeat runs, 2 threads),
the list builds, the listed neighbours per particle and the bytes per particle `ejecta check`
reports. A smaller skin lists fewer candidates (the list holds those within 2h + skin) but
rebuilds more often. The skin moves the search grid's cell size, so results differ between
skins in the last bits (the pair order changes), never beyond that: every pair in support is
listed at any skin.

  python3 perf/skin_study.py --out /tmp/skin            # the default decks and skins
  python3 perf/skin_study.py --out /tmp/skin --skins 0.2,0.4 --repeat 5
"""
import argparse
import json
import os
import re
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DECKS = [
    "inputs/verification/sph_impact.toml",
    "perf/decks/ellipsoid_lattice.toml",
    "inputs/landmine/small_flat_plate.toml",
]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "bin", "ejecta"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--skins", default="0.1,0.2,0.3,0.4,0.6")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for deck in DECKS:
        for skin in [float(s) for s in a.skins.split(",")]:
            sets = ["--set", f"sph.skin={skin}"]
            check = subprocess.run([a.bin, "check", os.path.join(ROOT, deck)] + sets,
                                   capture_output=True, text=True)
            m = re.search(r"([0-9.]+) B per particle", check.stdout)
            best = None
            for r in range(a.repeat):
                d = os.path.join(a.out, f"{os.path.basename(deck)[:-5]}_{skin}_{r}")
                subprocess.run([a.bin, "run", os.path.join(ROOT, deck), "--out", d, "--quiet",
                                "--threads", str(a.threads)] + sets, check=True,
                               capture_output=True)
                with open(os.path.join(d, "summary.json")) as f:
                    s = json.load(f)
                if best is None or s["loop_time_s"] < best["loop_time_s"]:
                    best = s
            n = best["neighbours"]
            rows.append({"deck": deck, "skin": skin, "loop_s": best["loop_time_s"],
                         "cycles": best["cycles"], "builds": n["list_builds"],
                         "listed_per_particle": n["per_particle"],
                         "bytes_per_particle": float(m.group(1)) if m else None,
                         "state_hash": best["state_hash"], "commit": best.get("commit")})
            print(rows[-1], flush=True)
    with open(os.path.join(a.out, "skin_study.json"), "w") as f:
        json.dump(rows, f, indent=1)
    lines = ["| deck | skin | loop (s, best of %d) | cycles | list builds | listed per particle | "
             "B per particle |" % a.repeat, "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {os.path.basename(r['deck'])} | {r['skin']:g} | {r['loop_s']:.2f} | "
                     f"{r['cycles']} | {r['builds']} | {r['listed_per_particle']:.1f} | "
                     f"{r['bytes_per_particle']:.0f} |")
    with open(os.path.join(a.out, "skin_study.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
