#!/usr/bin/env python3
"""Figures of micromacro (Debian's python3-matplotlib; no other dependency).

Usage: mm_plot.py contact-curve CSV PNG K1 K2HAT KC
       mm_plot.py run-curves OBSERVABLES_CSV OUT_PREFIX
Each subcommand reads the CSV files micromacro writes and draws its PNGs. A bad input stops
with one line naming the file, the line and the column, before any figure is replaced: the
figures are drawn first, written beside their names, and renamed together at the end.
"""
import csv
import math
import os
import sys

try:
    import matplotlib
except ImportError:
    raise SystemExit("micromacro plot needs Debian's python3-matplotlib (apt-get install python3-matplotlib)")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_rows(path, needed):
    """The CSV's rows as dicts, with every `needed` column present and numeric in every row."""
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            rows = list(reader)
            header = reader.fieldnames or []
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise SystemExit(f"{path}: cannot read it as CSV ({e})")
    if not rows:
        raise SystemExit(f"{path}: no data rows")
    missing = [c for c in needed if c not in header]
    if missing:
        raise SystemExit(f"{path}: no column {', '.join(missing)} (plot reads a run's observables.csv)")
    for line, r in enumerate(rows, start=2):
        for c in needed:
            if c == "phase_kind":
                continue
            try:
                r[c] = float(r[c])
            except (TypeError, ValueError):
                raise SystemExit(f"{path}:{line}: column {c}: {r[c]!r} is not a number")
    return rows


def read_columns(path, needed):
    rows = read_rows(path, needed)
    return {k: [r[k] for r in rows] for k in needed}


def save_together(figures):
    """Writes each (figure, path, dpi) beside its path, then renames them all: a failure before
    the renames leaves every earlier figure as it was."""
    parts = []
    try:
        for fig, path, dpi in figures:
            part = path + ".part.png"
            fig.savefig(part, dpi=dpi)
            parts.append((part, path))
    except Exception:
        for part, _ in parts:
            os.remove(part)
        raise
    for part, path in parts:
        os.replace(part, path)


def contact_curve(csv_path, png_path, k1, k2hat, kc):
    """Paper Fig. 1: hysteretic force against overlap, with the k1 and -kc*delta limits."""
    d = read_columns(csv_path, ["delta", "force"])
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
    save_together([(fig, png_path, 130)])


FRACTIONS = ["f0", "f1", "f2", "f3", "f4", "f5", "f6plus"]


def run_curves(csv_path, prefix):
    """From one run's observables.csv: P*(nu) (Fig. 3), C4*(nu) (Fig. 4), fractions (Fig. 2)."""
    rows = read_rows(csv_path, ["phase_kind", "nu", "p_star", "c", "c4_star"] + FRACTIONS)
    branches = {"compress": [r for r in rows if r["phase_kind"] == "compress"],
                "decompress": [r for r in rows if r["phase_kind"] == "decompress"]}
    if not any(math.isfinite(r["nu"]) and math.isfinite(r["p_star"]) for rs in branches.values() for r in rs):
        raise SystemExit(f"{csv_path}: no compress or decompress row with a finite nu and P*: nothing to plot")
    style = {"compress": "-", "decompress": "--"}
    figures = []

    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(10, 4.2))
    for kind, rs in branches.items():
        if rs:
            nu = [r["nu"] for r in rs]
            p = [r["p_star"] for r in rs]
            ax.plot(nu, p, style[kind], label=kind)
            zoom.plot(nu, p, style[kind], label=kind)
    ax.set_xlabel(r"volume fraction $\nu$")
    ax.set_ylabel(r"$P^* = P / k^*$")
    ax.set_title("pressure (paper Fig. 3)")
    ax.legend()
    zoom.set_xlim(0.5, 0.7)
    zoom.set_ylim(-0.002, 0.01)
    zoom.set_xlabel(r"volume fraction $\nu$")
    zoom.set_title("zoom into the jamming regime")
    fig.tight_layout()
    figures.append((fig, prefix + "pressure.png", 120))

    fig, ax = plt.subplots(figsize=(6, 4.2))
    rs = branches["compress"]
    ax.plot([r["nu"] for r in rs], [r["c4_star"] for r in rs], "-", label=r"$C_4^*$")
    ax.plot([r["nu"] for r in rs], [r["c"] for r in rs], ":", label=r"$C$")
    ax.set_xlabel(r"volume fraction $\nu$")
    ax.set_ylabel("coordination number")
    ax.set_title("coordination during compression (paper Fig. 4)")
    ax.legend()
    fig.tight_layout()
    figures.append((fig, prefix + "coordination.png", 120))

    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    names = FRACTIONS
    labels = ["C=0", "C=1", "C=2", "C=3", "C=4", "C=5", "C>=6"]
    for ax, kind in zip(axes, ["compress", "decompress"]):
        rs = branches[kind]
        for name, label in zip(names, labels):
            if rs:
                ax.plot([r["nu"] for r in rs], [r[name] for r in rs], label=label)
        ax.set_xlabel(r"volume fraction $\nu$")
        ax.set_title(f"fractions by contact count, {kind} (paper Fig. 2)")
    axes[0].set_ylabel("fraction of particles")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    figures.append((fig, prefix + "fractions.png", 120))
    save_together(figures)


COMMANDS = {"contact-curve": contact_curve, "run-curves": run_curves}

if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] not in COMMANDS:
        raise SystemExit(__doc__)
    try:
        COMMANDS[sys.argv[1]](*sys.argv[2:])
    except OSError as e:  # an output folder that is missing or not writable
        raise SystemExit(f"{e.filename}: cannot write ({e.strerror})")
