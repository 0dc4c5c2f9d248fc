#!/usr/bin/env python3
"""Numbers behind each claim of the paper (R1-R7 of shared/reference/paper-results.md), from a sweep.

  python3 analysis/scripts/paper_claims.py --sweep runs/sweep-r10

Reads every paper_mu*_kc*_r* folder (observables.csv, fit.json) and prints, per claim, the
measured quantities as Markdown. docs/reproduction.md quotes this output; rerun it on new runs.
"""
import argparse
import pathlib
import statistics
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "plot"))
from sweep_runs import estimator, find_runs, read_rows, widest_phase  # noqa: E402


def load(folder):
    """Finished runs by (mu, kc): their rows and directory."""
    return {(r["mu"], r["kc"]): {"rows": read_rows(r["dir"] / "observables.csv"), "dir": r["dir"]}
            for r in find_runs(folder)}


def at(rows, nu, col):
    """Linear interpolation of column `col` at volume fraction nu along the rows' order."""
    pts = sorted((float(r["nu"]), float(r[col])) for r in rows)
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if x0 <= nu <= x1 and x1 > x0:
            return y0 + (y1 - y0) * (nu - x0) / (x1 - x0)
    return float("nan")


def phi(run, name):
    e = estimator(run, name)
    return (e["phi_J"], e.get("sigma_with_window") or e["sigma"]) if e else None


def fmt_phi(p):
    return f"{p[0]:.4f} ± {p[1]:.4f}" if p else "failed"


def breakpoint(rows, col, lo=0.5, hi=0.7):
    """nu of the best two-segment linear fit of col(nu) on [lo, hi]: where its slope changes."""
    pts = sorted((float(r["nu"]), float(r[col])) for r in rows if lo <= float(r["nu"]) <= hi)
    best = (float("inf"), None)
    for k in range(5, len(pts) - 5):
        rss = 0.0
        for seg in (pts[:k + 1], pts[k:]):
            xs, ys = [p[0] for p in seg], [p[1] for p in seg]
            mx, my = statistics.fmean(xs), statistics.fmean(ys)
            sxx = sum((x - mx) ** 2 for x in xs)
            b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx else 0.0
            rss += sum((y - my - b * (x - mx)) ** 2 for x, y in zip(xs, ys))
        best = min(best, (rss, pts[k][0]))
    return best[1]


def slope(xs, ys):
    pairs = [(x, y) for x, y in zip(xs, ys) if y == y and y != 0.0]  # C4* = 0: no particle has 4
    if len(pairs) < 2:
        return float("nan")
    xs, ys = [p[0] for p in pairs], [p[1] for p in pairs]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sweep", required=True)
    runs = load(ap.parse_args().sweep)
    kcs = {mu: sorted(kc for m, kc in runs if m == mu) for mu in (0.0, 0.5)}

    for mu, claim in ((0.0, "R1"), (0.5, "R2")):
        print(f"### {claim}: phi_J, mu = {mu:g} (compression branch)\n")
        print("| kc/k | pressure fit | coordination fit (C4*) | joint fit |")
        print("|---|---|---|---|")
        vals = []
        for kc in kcs[mu]:
            r = runs[(mu, kc)]
            p = phi(r, "pressure")
            if p:
                vals.append((kc, p[0]))
            print(f"| {kc:g} | {fmt_phi(p)} | {fmt_phi(phi(r, 'coordination'))} | {fmt_phi(phi(r, 'joint'))} |")
        if len(vals) >= 2:
            ph = [v for _, v in vals]
            print(f"\npressure fit: mean {statistics.fmean(ph):.4f}, range {min(ph):.4f}-{max(ph):.4f} "
                  f"(spread {max(ph) - min(ph):.4f}), slope d phi_J / d(kc/k) = {slope([k for k, _ in vals], ph):.2e}\n")

    r = runs.get((0.5, 20.0))
    if r:
        comp, dec = widest_phase(r["rows"], "compress"), widest_phase(r["rows"], "decompress")
        print("### R3: mu = 0.5, kc/k = 20, compression: where the fractions change slope\n")
        for col in ("f4", "f3", "f5", "c4_star"):
            print(f"- {col}: slope break at nu = {breakpoint(comp, col):.4f} (two-segment fit on 0.50-0.70)")
        print("\n### R4: the same sample on decompression (nu 0.82 -> 0.50)\n")
        print("| fraction | at nu = 0.80 | at nu = 0.52 | change, decompression | change, compression (0.52 -> 0.80) |")
        print("|---|---|---|---|---|")
        for col in ("f0", "f1", "f2", "f3", "f4", "f5", "f6plus"):
            d80, d52 = at(dec, 0.80, col), at(dec, 0.52, col)
            c80, c52 = at(comp, 0.80, col), at(comp, 0.52, col)
            print(f"| {col} | {d80:.3f} | {d52:.3f} | {d52 - d80:+.3f} | {c80 - c52:+.3f} |")
        print()

    for mu, claim in ((0.0, "R5"), (0.5, "R6")):
        if not kcs[mu]:
            continue
        print(f"### {claim}: mu = {mu:g}, compression: P* and C4* across kc/k\n")
        print("| nu | P* (kc/k = " + ", ".join(f"{k:g}" for k in kcs[mu]) + ") | rel. spread | C4* (same order) | C4* slope per unit kc/k |")
        print("|---|---|---|---|---|")
        for nu in (0.52, 0.55, 0.60, 0.65, 0.70, 0.80):
            ps = [at(widest_phase(runs[(mu, k)]["rows"], "compress"), nu, "p_star") for k in kcs[mu]]
            cs = [at(widest_phase(runs[(mu, k)]["rows"], "compress"), nu, "c4_star") for k in kcs[mu]]
            mean = statistics.fmean(ps) if ps else float("nan")
            spread = (max(ps) - min(ps)) / abs(mean) if ps and mean else float("nan")
            print(f"| {nu:.2f} | " + ", ".join(f"{p:.2e}" for p in ps) + f" | {spread:.2f} | "
                  + ", ".join(f"{c:.2f}" for c in cs) + f" | {slope(kcs[mu], cs):+.3f} |")
        print()
    if kcs[0.0] and kcs[0.5]:
        print("C4* frictional minus frictionless, same kc/k (compression):\n")
        for nu in (0.60, 0.70, 0.80):
            diffs = [at(widest_phase(runs[(0.5, k)]["rows"], "compress"), nu, "c4_star")
                     - at(widest_phase(runs[(0.0, k)]["rows"], "compress"), nu, "c4_star")
                     for k in kcs[0.5] if (0.0, k) in runs]
            print(f"- nu = {nu:.2f}: " + ", ".join(f"{d:+.2f}" for d in diffs))
        print()

    print("### R7: clusters from the initial overlaps: end of the relaxation at nu = 0.5\n")
    print("| mu | kc/k | C | f0 (no contact) | particles with >= 1 contact |")
    print("|---|---|---|---|---|")
    for (mu, kc), r in sorted(runs.items()):
        relax = [row for row in r["rows"] if row["phase_kind"] == "relax"]
        if relax:
            last = relax[-1]
            print(f"| {mu:g} | {kc:g} | {float(last['c']):.3f} | {float(last['f0']):.3f} | {1 - float(last['f0']):.3f} |")


if __name__ == "__main__":
    main()
