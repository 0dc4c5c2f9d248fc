#!/usr/bin/env python3
"""The paper's figures across a sweep of runs, and the strain-rate study (Debian's matplotlib).

  python3 analysis/plot/sweep_figures.py --sweep runs/sweep-r10 [--rate-dir runs/rate] --out docs/figures
  python3 analysis/plot/sweep_figures.py --rate-dir runs/rate --out docs/figures   # rate_effect.png only

--sweep holds one folder per run named paper_mu{MU}_kc{KC}[_n{N}]_r{RATE} (analysis/scripts/paper_sweep.py),
each with observables.csv and fit.json (micromacro jam). Draws:
  fig3_pressure.png      P*(nu) for every kc, mu = 0 and 0.5, compression solid, decompression dashed,
                         each with a zoom into the jamming regime (the paper's Fig. 3)
  fig4_coordination.png  C4*(nu), same layout (Fig. 4)
  fig2_fractions.png     fractions of particles by contact count, mu = 0.5, kc/k = 20 (Fig. 2)
  phiJ_vs_kc.png         fitted phi_J against kc/k, both friction values (the insets of Fig. 3)
  rate_effect.png        (with --rate-dir) phi_J and P*(nu) against the strain rate
and prints a Markdown table of every fit.
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sweep_runs import estimator, find_runs, read_rows, widest_phase  # noqa: E402

def branch(rows, kind, column):
    """(nu, value) of one branch, its widest phase."""
    rs = widest_phase(rows, kind)
    nan = float("nan")
    # C4* is undefined (written as 0) while no particle has 4 contacts: leave a gap, not a drop to 0.
    undefined = lambda r: column == "c4_star" and float(r.get("n4_fraction", 1)) == 0.0
    return [float(r["nu"]) for r in rs], [nan if undefined(r) else float(r[column]) for r in rs]


def colours(values):
    cmap = plt.get_cmap("viridis")
    vs = sorted(set(values))
    return {v: cmap(k / max(1, len(vs) - 1)) for k, v in enumerate(vs)}


def curve_figure(runs, column, ylabel, zoom, png, title, inset_at=(0.12, 0.45, 0.42, 0.5), legend="lower right"):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, mu in zip(axes, (0.0, 0.5)):
        sel = sorted((r for r in runs if r["mu"] == mu), key=lambda r: r["kc"])
        col = colours([r["kc"] for r in sel])
        inset = ax.inset_axes(list(inset_at)) if zoom else None
        for r in sel:
            rows = read_rows(r["dir"] / "observables.csv")
            for kind, style in (("compress", "-"), ("decompress", "--")):
                nu, v = branch(rows, kind, column)
                label = f"$k_c/k$={r['kc']:g}" if kind == "compress" else None
                ax.plot(nu, v, style, color=col[r["kc"]], lw=1.2, label=label)
                if inset is not None:
                    inset.plot(nu, v, style, color=col[r["kc"]], lw=1.0)
        if inset is not None:
            (x0, x1), (y0, y1) = zoom[mu]
            inset.set_xlim(x0, x1)
            inset.set_ylim(y0, y1)
            inset.tick_params(labelsize=7)
            inset.set_title("zoom: jamming regime", fontsize=7)
        ax.set_xlabel(r"volume fraction $\nu$")
        ax.set_ylabel(ylabel)
        ax.set_title(rf"$\mu$ = {mu:g}" + (f" ({title})" if title else ""))
        ax.legend(loc=legend, fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=130)
    plt.close(fig)


def fractions_figure(runs, png):
    sel = [r for r in runs if r["mu"] == 0.5 and r["kc"] == 20.0]
    if not sel:
        return
    rows = read_rows(sel[0]["dir"] / "observables.csv")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), sharey=True)
    for ax, kind, name in zip(axes, ("compress", "decompress"), ("(a) compression", "(b) decompression")):
        for k, col in enumerate(["f0", "f1", "f2", "f3", "f4", "f5", "f6plus"]):
            nu, v = branch(rows, kind, col)
            ax.plot(nu, v, "-", lw=1.2, label=f"C = {k}" if k < 6 else "C >= 6")
        ax.set_xlabel(r"volume fraction $\nu$")
        ax.set_title(rf"{name}, $\mu$ = 0.5, $k_c/k$ = 20")
    axes[0].set_ylabel("fraction of particles")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=130)
    plt.close(fig)


def phi_figure(runs, png):
    fig, ax = plt.subplots(figsize=(6.2, 4.4))
    for mu, marker in ((0.0, "o"), (0.5, "s")):
        for name, offset, fill in (("pressure", -0.15, "full"), ("joint", 0.15, "none")):
            pts = []
            for r in sorted((r for r in runs if r["mu"] == mu), key=lambda r: r["kc"]):
                e = estimator(r, name)
                if e:
                    pts.append((r["kc"], e["phi_J"], e.get("sigma_with_window") or e["sigma"]))
            if pts:
                ax.errorbar([p[0] + offset for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts],
                            fmt=marker, fillstyle=fill, capsize=3,
                            label=rf"$\mu$={mu:g}, {name} fit")
    ax.axhspan(0.56, 0.58, color="C1", alpha=0.12, label=r"paper, $\mu$=0.5: [0.56, 0.58]")
    ax.axhline(0.65, color="C0", lw=0.8, ls=":", label=r"paper, $\mu$=0: about 0.65")
    ax.set_xlabel(r"cohesion $k_c/k$")
    ax.set_ylabel(r"jamming density $\phi_J$ (compression)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=130)
    plt.close(fig)


def rate_figure(runs, png):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4))
    for (mu, kc), marker in (((0.0, 0.0), "o"), ((0.5, 20.0), "s")):
        sel = sorted((r for r in runs if r["mu"] == mu and r["kc"] == kc), key=lambda r: r["rate"])
        for name, fill in (("pressure", "full"), ("joint", "none")):
            pts = [(r["rate"], estimator(r, name)) for r in sel]
            pts = [(x, e) for x, e in pts if e]
            if pts:
                axes[0].errorbar([x for x, _ in pts], [e["phi_J"] for _, e in pts],
                                 yerr=[e.get("sigma_with_window") or e["sigma"] for _, e in pts],
                                 fmt=marker, fillstyle=fill, capsize=3, ls="-",
                                 label=rf"$\mu$={mu:g}, $k_c/k$={kc:g}, {name}")
        ax = axes[1 if mu == 0.0 else 2]
        col = colours([r["rate"] for r in sel])
        for r in sel:
            nu, p = branch(read_rows(r["dir"] / "observables.csv"), "compress", "p_star")
            ax.plot(nu, p, "-", color=col[r["rate"]], lw=1.1, label=f"{r['rate']:g}x paper rate")
        ax.set_xlim(0.52, 0.72)
        ax.set_ylim(0, 0.012 if mu == 0.0 else 0.02)
        ax.set_xlabel(r"$\nu$")
        ax.set_ylabel(r"$P^*$ (compression)")
        ax.set_title(rf"$\mu$={mu:g}, $k_c/k$={kc:g}")
        ax.legend(fontsize=7)
    axes[0].set_xscale("log")
    axes[0].set_xlabel("strain rate / paper's rate")
    axes[0].set_ylabel(r"$\phi_J$ (compression)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=130)
    plt.close(fig)


def table(runs):
    print("| mu | kc/k | rate | onset | pressure fit | coordination fit | joint fit | wall s |")
    print("|---|---|---|---|---|---|---|---|")
    for r in sorted(runs, key=lambda r: (r["mu"], r["kc"], r["rate"])):
        cells = []
        for name in ("onset", "pressure", "coordination", "joint"):
            e = estimator(r, name)
            cells.append(f"{e['phi_J']:.4f} ± {e.get('sigma_with_window') or e['sigma']:.4f}" if e else "failed")
        wall = r["dir"] / "wall_seconds.txt"
        w = wall.read_text().strip() if wall.exists() else ""
        print(f"| {r['mu']:g} | {r['kc']:g} | {r['rate']:g} | " + " | ".join(cells) + f" | {w} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sweep", help="the sweep's runs (without it, only the rate study is drawn)")
    ap.add_argument("--rate-dir")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if not a.sweep and not a.rate_dir:
        raise SystemExit("give --sweep, --rate-dir or both")
    runs = find_runs(a.sweep) if a.sweep else []
    if a.sweep and not runs:
        raise SystemExit(f"{a.sweep}: no runs (folders paper_mu*_kc*_r* with observables.csv)")
    if a.rate_dir:
        # the sweep's corner samples count as rate points unless the rate folder has the same run
        rate_runs = find_runs(a.rate_dir)
        have = {(r["mu"], r["kc"], r["rate"]) for r in rate_runs}
        rate_runs += [r for r in runs if (r["mu"], r["kc"]) in ((0.0, 0.0), (0.5, 20.0))
                      and (r["mu"], r["kc"], r["rate"]) not in have]
        if not rate_runs:
            raise SystemExit(f"{a.rate_dir}: no runs (folders paper_mu*_kc*_r* with observables.csv)")
        rate_figure(rate_runs, out / "rate_effect.png")
        print("## rate")
        table(rate_runs)
    if not runs:
        return
    zoom_p = {0.0: ((0.60, 0.70), (0.0, 0.01)), 0.5: ((0.54, 0.64), (0.0, 0.01))}
    zoom_c = {0.0: ((0.60, 0.70), (3.5, 7.0)), 0.5: ((0.54, 0.64), (3.5, 6.0))}
    curve_figure(runs, "p_star", r"$P^*$", zoom_p, out / "fig3_pressure.png", "")
    curve_figure(runs, "c4_star", r"$C_4^*$", zoom_c, out / "fig4_coordination.png", "",
                 inset_at=(0.5, 0.08, 0.47, 0.45), legend="upper left")
    fractions_figure(runs, out / "fig2_fractions.png")
    phi_figure(runs, out / "phiJ_vs_kc.png")
    print("## sweep")
    table(runs)


if __name__ == "__main__":
    main()
