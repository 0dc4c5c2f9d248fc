#!/usr/bin/env python3
"""Figures of micromacro (Debian's python3-matplotlib; no other dependency).

Usage: mm_plot.py contact-curve CSV PNG K1 K2HAT KC
Each subcommand reads the CSV files micromacro writes and draws one PNG.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{path}: no data rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def contact_curve(csv_path, png_path, k1, k2hat, kc):
    """Paper Fig. 1: hysteretic force against overlap, with the k1 and -kc*delta limits."""
    d = read_columns(csv_path)
    delta, force = d["delta"], d["force"]
    k1, k2hat, kc = float(k1), float(k2hat), float(kc)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(delta, force, "-", color="C0", lw=1.6, label="hysteretic force $f^{hys}$")
    dmax = max(delta) if delta else 1.0
    ax.plot([0, dmax], [0, k1 * dmax], "--", color="C1", lw=1, label=r"loading $k_1\delta$")
    if kc > 0:
        ax.plot([0, dmax], [0, -kc * dmax], "--", color="C2", lw=1,
                label=r"adhesive limit $-k_c\delta$")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(r"overlap $\delta$")
    ax.set_ylabel(r"normal force $f^{hys}$")
    ax.set_title(rf"Linear hysteretic adhesive law ($k_1/\hat k_2$={k1 / k2hat:.3g}, $k_c/\hat k_2$={kc / k2hat:.3g})")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(png_path, dpi=130)


COMMANDS = {"contact-curve": contact_curve}

if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] not in COMMANDS:
        raise SystemExit(__doc__)
    COMMANDS[sys.argv[1]](*sys.argv[2:])
