#!/usr/bin/env python3
"""Plot the charge's internal energy across FEM -> SPH conversion from the CSV that
tests/validation/test_conversion_energy.cpp writes (test scratch dir, conversion_energy.csv).

Usage: python3 scripts/plot_conversion_energy.py CSV PNG
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

series = defaultdict(lambda: ([], []))
with open(sys.argv[1]) as f:
    for row in csv.DictReader(f):
        t, e = series[row["variant"]]
        t.append(1e6 * float(row["time_s"]))
        e.append(1e-3 * float(row["charge_internal_energy_J"]))

fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
for ax, nq in zip(axes, ("nq1", "nq2")):
    t, e = series["fem"]
    ax.plot(t, e, "k-", lw=2.2, label="all-FEM (reference)")
    for name, style in (("cslh1.2", "r-"), ("cslh8", "b-"), ("cslh10", "b--"),
                        ("cslh12", "b:"), ("current", "g-"), ("auto", "m-")):
        key = nq + "_" + name
        if key not in series:
            continue
        t, e = series[key]
        label = (f'h = "{name}" (CSLH 1.2)' if name in ("current", "auto")
                 else "CSLH " + name[4:])
        if name == "cslh1.2":
            label += " (fails)"
        ax.plot(t, e, style, lw=1.4, label=label)
    ax.axvline(10.5, color="0.6", lw=0.8)
    ax.set_xlim(8, 13.6)
    ax.set_ylim(0, 5.5)
    ax.set_title(f"C-4 in sand, conversion at 10.5 us (~8x volume), nq = {nq[-1]}")
    ax.set_xlabel("time (us)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
axes[0].set_ylabel("charge internal energy (kJ)")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
print(sys.argv[2])
