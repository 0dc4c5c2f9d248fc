#!/usr/bin/env python3
"""Speed-accuracy trade of the time step and of the particle count (issue 7), measured.

(a) time step: dt/t_c in {1/10, 1/20, 1/50, 1/100, 1/200} on one sample (N = 1000, seed 2017,
    mu = 0.5, kc/k = 20, 20x the paper's strain rate; the paper's protocol without its
    decompression: compress to 0.5, relax, compress to 0.82), compared with the 1/200 run; plus a
    "round-off twin" of the 1/50 run (sort_every = 0: the same physics, other floating-point
    summation order) that shows how far two runs drift apart from round-off alone.
(b) particle count: N in {500, ..., 50000}, several seeds, mu = 0.5, kc/k = 0, 30x the paper's
    rate, the same three phases (phi_J comes from the second compression).

Scenes are the sweep's (data/scenes/sweep/) rewritten by paper_sweep.scaled_scene (durations and
output intervals / rate, the particle count), then here: the decompression dropped, the seed,
`dt_over_tc` instead of `dt` (observables_every rescaled to keep the same output interval in
time), snapshots only first and last, no per-contact data. Every run is
`nice -n 19 env OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive micromacro run ...`, one at a time;
its wall and CPU time (getrusage of the child) go to run.json, then `micromacro jam` fits phi_J.
Runs with a run.json are skipped (a run stopped midway resumes from its checkpoint), so the
script can be stopped and started again; --plot-only only reads what is there. Writes
docs/figures/trade_dt.png, trade_n.png and (with both studies) trade_tables.md, and prints the
tables. Cost here (one thread, 2026-12-14): (a) 40 runs, 870 s of CPU; (b) 31 runs, 1563 s
(the N = 50000 run alone 639 s).

  /usr/bin/python3 analysis/scripts/trade_study.py --out runs/trade
  /usr/bin/python3 analysis/scripts/trade_study.py --out runs/trade --study dt --plot-only
"""
import argparse
import csv
import json
import math
import os
import pathlib
import re
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import paper_sweep  # noqa: E402  (scaled_scene: the sweep's rescaling of durations and intervals)

root = paper_sweep.root
sweep_dir = root / "data" / "scenes" / "sweep"

PAPER_DT = 0.0037            # the sweep scenes' dt
PAPER_OBS_EVERY = 2000       # the sweep scenes' observables_every (steps of PAPER_DT)

DT_SCENE = sweep_dir / "paper_mu0.5_kc20.0.toml"
DT_RATE = 20.0
DT_COUNT = 1000
DT_SEED = 2017
DT_FRACTIONS = [10, 20, 50, 100, 200]        # dt = t_c / value
DT_REFERENCE = 200
DT_COST_REFERENCE = 50
# Round-off realisations of the one sample: the same scene with another `sort_every` (None: the
# default, 1000). The particles are renumbered at other steps, so the forces are summed in another
# order; the difference, round-off at first, grows (the dynamics is chaotic) into another path
# through the same protocol. Their scatter is the noise any single-run comparison carries.
REALISATIONS = [None, 0, 500, 250, 2000, 125, 750, 4000]

N_SCENE = sweep_dir / "paper_mu0.5_kc0.0.toml"
N_RATE = 30.0
N_PLAN = [(500, 8), (1000, 8), (2000, 8), (5000, 4), (20000, 2), (50000, 1)]   # (N, seeds)
N_SEED0 = 2017

# P*(nu) is compared on nu from phi_J(reference) + GRID_OFFSET to GRID_TOP (step GRID_STEP):
# right at phi_J P* -> 0 and a relative error has no meaning.
GRID_OFFSET = 0.01
GRID_TOP = 0.815
GRID_STEP = 0.0005
FAR_NU = 0.70   # the bulk of the curve, far above jamming


# ---------------------------------------------------------------- scenes
def contact_time(text: str) -> float:
    """t_c of the smallest pair, as the engine computes it (sim/scene/scene.cpp,
    smallest_contact_time): pi / sqrt(k/m_r - (gamma_n / (2 m_r))^2)."""
    def num(key):
        return float(re.search(rf"^{key}\s*=\s*([0-9.eE+-]+)", text, flags=re.M)[1])
    m = num("density") * 4.0 / 3.0 * math.pi * num("radius_min") ** 3
    m_r = 0.5 * m
    eta = num("gamma_n") / (2.0 * m_r)
    w2 = num("k") / m_r - eta * eta
    return math.pi / math.sqrt(w2 if w2 > 0 else num("k") / m_r)


def make_scene(base: pathlib.Path, rate: float, count: int, seed: int,
               dt_fraction=None, sort_every=None) -> str:
    text = paper_sweep.scaled_scene(base.read_text(), rate, count)
    # Drop the decompression: the last [[protocol]] block of the sweep scenes.
    blocks = text.split("[[protocol]]")
    if "decompress" not in blocks[-1].split("[output]")[0]:
        raise SystemExit(f"{base}: the last phase is not the decompression")
    tail = blocks[-1][blocks[-1].index("[output]"):]
    text = "[[protocol]]".join(blocks[:-1]).rstrip() + "\n\n" + tail
    text, n = re.subn(r"^seed\s*=\s*[0-9]+", f"seed = {seed}", text, flags=re.M)
    assert n == 1
    dt = PAPER_DT
    if dt_fraction is not None:
        dt = contact_time(text) / dt_fraction
        text, n = re.subn(r"^dt\s*=\s*[0-9.eE+-]+", f"dt_over_tc = {1.0 / dt_fraction!r}", text, flags=re.M)
        assert n == 1
    if sort_every is not None:
        text = text.replace("[integration]\n", f"[integration]\nsort_every = {sort_every}\n", 1)
    # The same output interval in time as the paper's scene at this rate.
    every = max(1, round(PAPER_OBS_EVERY * PAPER_DT / rate / dt))
    text = re.sub(r"^observables_every\s*=.*$", f"observables_every = {every}", text, flags=re.M)
    text = re.sub(r"^snapshots_every\s*=.*$", "snapshots_every = 0   # first and last only", text, flags=re.M)
    text = re.sub(r"^contacts\s*=.*$", "contacts = false", text, flags=re.M)
    return "# written by analysis/scripts/trade_study.py\n" + text


def dt_runs():
    """Every time step, in every round-off realisation (REALISATIONS: sort_every values)."""
    return [dict(name=f"dt{f}_r{i}", fraction=f, realisation=i,
                 scene=make_scene(DT_SCENE, DT_RATE, DT_COUNT, DT_SEED, f, sort_every=se))
            for f in DT_FRACTIONS for i, se in enumerate(REALISATIONS)]


def n_runs(max_n):
    out = []
    for count, seeds in N_PLAN:
        if count > max_n:
            continue
        for s in range(seeds):
            seed = N_SEED0 + s
            out.append(dict(name=f"n{count}_s{seed}", count=count, seed=seed,
                            scene=make_scene(N_SCENE, N_RATE, count, seed)))
    return out


# ---------------------------------------------------------------- running
def run_one(run, folder: pathlib.Path, binary: str, budget_left: float):
    """Runs one scene unless it has a run.json. Returns the CPU seconds spent now."""
    run_dir = folder / run["name"]
    info_file = run_dir / "run.json"
    if info_file.exists():
        print(f"{run['name']}: done already", flush=True)
        return 0.0
    if budget_left <= 0:
        print(f"{run['name']}: not run (CPU budget used up)", flush=True)
        return 0.0
    scene_file = folder / f"{run['name']}.toml"
    if scene_file.exists() and scene_file.read_text() != run["scene"]:
        raise SystemExit(f"{scene_file} differs from the scene this script writes now: remove {run_dir} "
                         "and the .toml to rerun")
    scene_file.write_text(run["scene"])
    run_dir.mkdir(parents=True, exist_ok=True)
    part_file = run_dir / "partial_times.json"   # wall/CPU of segments before a resume
    parts = json.loads(part_file.read_text()) if part_file.exists() else []
    resume = (run_dir / "checkpoint.mmck").exists() and (run_dir / "observables.csv").exists()
    cmd = ["nice", "-n", "19", "env", "OMP_NUM_THREADS=1", "OMP_WAIT_POLICY=passive", binary, "run",
           str(scene_file), "--out", str(run_dir), "--resume" if resume else "--overwrite", "--quiet"]
    print(f"{run['name']}: running{' (resumed)' if resume else ''} ...", flush=True)
    start = time.time()
    with open(run_dir / "stdout.txt", "a") as so, open(run_dir / "stderr.txt", "a") as se:
        proc = subprocess.Popen(cmd, stdout=so, stderr=se)
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        except KeyboardInterrupt:
            proc.terminate()   # the engine checkpoints on SIGTERM
            proc.wait()
            raise
    wall = time.time() - start
    cpu = usage.ru_utime + usage.ru_stime
    rc = os.waitstatus_to_exitcode(status)
    parts.append(dict(wall=wall, cpu=cpu, rc=rc, resumed=resume))
    part_file.write_text(json.dumps(parts, indent=1))
    info = dict(name=run["name"], rc=rc, wall_seconds=sum(p["wall"] for p in parts),
                cpu_seconds=sum(p["cpu"] for p in parts), segments=len(parts),
                max_rss_kb=usage.ru_maxrss, finished_at=time.strftime("%Y-%m-%d %H:%M:%S"))
    if rc == 0:
        fit = run_dir / "fit.json"
        subprocess.run(["nice", "-n", "19", binary, "jam", str(run_dir / "observables.csv"), "--out", str(fit)],
                       check=True, stdout=open(run_dir / "jam.txt", "w"), stderr=subprocess.STDOUT)
    else:
        info["error"] = (run_dir / "stderr.txt").read_text()[-2000:]
    info_file.write_text(json.dumps(info, indent=1))
    print(f"{run['name']}: rc {rc}, {wall:.0f} s wall, {cpu:.0f} s CPU", flush=True)
    return cpu


# ---------------------------------------------------------------- reading
def read_observables(path: pathlib.Path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    cols = {}
    for key in rows[0]:
        if key == "phase_kind":
            cols[key] = [r[key] for r in rows]
        else:
            cols[key] = [float(r[key]) for r in rows]
    return cols


def phi_j(fit_file: pathlib.Path, name="pressure"):
    """(phi_J, sigma_with_window) of one estimator of a fit.json, or (nan, nan)."""
    if not fit_file.exists():
        return math.nan, math.nan
    for e in json.loads(fit_file.read_text())["estimators"]:
        if e["name"] == name and e["status"] == "ok":
            return e["phi_J"], e["sigma_with_window"]
    return math.nan, math.nan


def load(folder, run):
    d = folder / run["name"]
    info = json.loads((d / "run.json").read_text()) if (d / "run.json").exists() else None
    return d, info


# ---------------------------------------------------------------- (a) time step
def read_dt_run(d: pathlib.Path, info):
    """What one time-step run gives: its compression through jamming (phase 2), the energy
    balance, phi_J."""
    r = dict(info=info, stable=False)
    if info["rc"] != 0:
        return r
    o = read_observables(d / "observables.csv")
    a = {k: np.asarray(v) for k, v in o.items() if k != "phase_kind"}
    r["stable"] = all(bool(np.all(np.isfinite(a[k]))) for k in a)
    ph = a["phase"]
    comp = ph == 2
    r["nu"], r["p_star"] = a["nu"][comp], a["p_star"][comp]
    # Energy balance, the integrator's error e_budget_error (closure W - dE_mech minus the
    # dissipation counted term by term):
    # - budget_phase2: gained over the compression through jamming (phase 2) / the work of
    #   deformation done in phase 2;
    # - budget_run: gained from the first row to the end / the dissipation (term by term) gained
    #   over the same span. The first row already carries an offset of the same size at every dt
    #   (-5.85e5 here, 1.5 % of the whole run's dissipation: the plastic dissipation of the random
    #   initial overlaps in the very first step, which the closure does not see), so it is taken
    #   from the first row on; budget_first_row is that offset / the run's dissipation.
    i0, i1 = np.flatnonzero(ph == 1)[-1], np.flatnonzero(comp)[-1]
    err, w, dsum = a["e_budget_error"], a["w_deformation"], a["e_dissipated_sum"]
    r["budget_phase2"] = (err[i1] - err[i0]) / (w[i1] - w[i0])
    r["budget_run"] = (err[-1] - err[0]) / (dsum[-1] - dsum[0])
    r["budget_first_row"] = err[0] / dsum[-1]
    r["steps"] = int(a["step"][-1])
    r["phi_J"], r["phi_J_sigma"] = phi_j(d / "fit.json", "pressure")
    r["phi_J_joint"], _ = phi_j(d / "fit.json", "joint")
    return r


def rel_stats(p, p_ref):
    rel = (p - p_ref) / p_ref
    return rel, float(np.sqrt(np.mean(rel ** 2))), float(np.max(np.abs(rel)))


def analyse_dt(folder: pathlib.Path):
    """Per time step: its realisations, their mean P*(nu) on a common grid, the errors."""
    by_dt = {f: [] for f in DT_FRACTIONS}
    for run in dt_runs():
        d, info = load(folder, run)
        if info is not None:
            r = read_dt_run(d, info)
            r["name"], r["realisation"] = run["name"], run["realisation"]
            by_dt[run["fraction"]].append(r)
    refs = [r for r in by_dt[DT_REFERENCE] if r["stable"]]
    ref0 = next((r for r in refs if r["realisation"] == 0), None)
    if ref0 is None:
        print("(a) the reference run is missing: nothing to compare")
        return by_dt, None, []
    lo = float(np.mean([r["phi_J"] for r in refs])) + GRID_OFFSET
    grid = np.arange(lo, GRID_TOP + 1e-12, GRID_STEP)
    far = grid >= FAR_NU
    for rs in by_dt.values():
        for r in rs:
            if r["stable"]:
                r["p_grid"] = np.interp(grid, r["nu"], r["p_star"])
    ref_mean = np.mean([r["p_grid"] for r in refs], axis=0)
    cost0 = [r["info"]["cpu_seconds"] for r in by_dt[DT_COST_REFERENCE]]
    wall0 = [r["info"]["wall_seconds"] for r in by_dt[DT_COST_REFERENCE]]
    phi_ref = float(np.mean([r["phi_J"] for r in refs]))
    rows = []
    for f in DT_FRACTIONS:
        rs = by_dt[f]
        if not rs:
            continue
        ok = [r for r in rs if r["stable"]]
        row = dict(fraction=f, runs=len(rs), stable=len(ok), steps=ok[0]["steps"] if ok else None,
                   cpu=float(np.mean([r["info"]["cpu_seconds"] for r in rs])),
                   wall=float(np.mean([r["info"]["wall_seconds"] for r in rs])),
                   rc=[r["info"]["rc"] for r in rs])
        if cost0:
            row["cpu_ratio"] = row["cpu"] / float(np.mean(cost0))
            row["wall_ratio"] = row["wall"] / float(np.mean(wall0))
        one = next((r for r in ok if r["realisation"] == 0), None)
        if one is not None:   # the literal comparison: one run against the one reference run
            _, row["one_rms"], row["one_max"] = rel_stats(one["p_grid"], ref0["p_grid"])
        if ok:
            pg = np.array([r["p_grid"] for r in ok])
            mean = pg.mean(axis=0)
            row["mean_curve"] = mean
            row["rel_mean"], row["mean_rms"], row["mean_max"] = rel_stats(mean, ref_mean)
            _, row["mean_rms_far"], _ = rel_stats(mean[far], ref_mean[far])
            if len(ok) > 1:   # the scatter of one run about the mean of its realisations
                row["sd_curve"] = pg.std(axis=0, ddof=1)
                sd = row["sd_curve"] / mean
                row["scatter_rms"] = float(np.sqrt(np.mean(sd ** 2)))
                row["scatter_rms_far"] = float(np.sqrt(np.mean(sd[far] ** 2)))
            for key in ("budget_phase2", "budget_run", "budget_first_row"):
                row[key] = float(np.mean([r[key] for r in ok]))
                row[key + "_sd"] = float(np.std([r[key] for r in ok], ddof=1)) if len(ok) > 1 else math.nan
            phis = [r["phi_J"] for r in ok]
            row["phi_J"] = float(np.mean(phis))
            row["phi_J_sd"] = float(np.std(phis, ddof=1)) if len(ok) > 1 else math.nan
            row["phi_J_shift"] = row["phi_J"] - phi_ref
            row["phi_J_joint"] = float(np.mean([r["phi_J_joint"] for r in ok]))
            row["phi_J_runs"] = phis
        rows.append(row)
    # The noise of a comparison of two mean curves: the rms over the grid of
    # sqrt(sd^2/n + sd_ref^2/n_ref) / <P*>_ref, what the 'mean' errors would be with no effect of dt
    # at all; and the standard error of the phi_J shift, sqrt(sd^2/n + sd_ref^2/n_ref).
    ref_row = next((r for r in rows if r["fraction"] == DT_REFERENCE), None)
    for row in rows:
        if ref_row is None or "sd_curve" not in row or "sd_curve" not in ref_row:
            continue
        noise = np.sqrt(row["sd_curve"] ** 2 / row["stable"] + ref_row["sd_curve"] ** 2 / ref_row["stable"]) / ref_mean
        row["mean_noise"] = float(np.sqrt(np.mean(noise ** 2)))
        row["mean_noise_far"] = float(np.sqrt(np.mean(noise[far] ** 2)))
        row["phi_J_shift_se"] = math.sqrt(row["phi_J_sd"] ** 2 / row["stable"]
                                          + ref_row["phi_J_sd"] ** 2 / ref_row["stable"])
    return by_dt, grid, rows


def fmt(v, spec):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def dt_table(rows, grid):
    n_real = len(REALISATIONS)
    head = (f"Time step study: one sample (N = {DT_COUNT}, seed {DT_SEED}, mu = 0.5, kc/k = 20), {DT_RATE:g}x the "
            f"paper's strain rate; compress to 0.5, relax, compress to 0.82; phase 2 (the compression through "
            f"jamming) analysed. Each dt in {n_real} round-off realisations (sort_every = "
            f"{', '.join('1000 (default)' if v is None else str(v) for v in REALISATIONS)}: the same physics "
            f"summed in another order). Reference: dt = t_c/{DT_REFERENCE}.\n"
            f"P* errors are (P* - P*_ref)/P*_ref on nu in [{grid[0]:.4f}, {grid[-1]:.4f}] (phi_J,ref + "
            f"{GRID_OFFSET} to {GRID_TOP}, step {GRID_STEP}): 'one run' is realisation 0 against realisation 0 "
            f"of the reference (what a single comparison gives); 'mean' is the mean curve of the "
            f"{n_real} realisations against the reference's mean curve, over the whole grid and over nu >= "
            f"{FAR_NU}; 'scatter' is the rms over the grid of the realisations' sd / mean (the noise of one "
            f"run). '(noise x)' beside a 'mean' error is the rms over the grid of sqrt(sd^2/n + sd_ref^2/n_ref) / "
            f"<P*>_ref: the error two mean curves would show with no effect of dt at all; an error well above "
            f"it is an effect of dt.\nBudget: e_budget_error gained in phase 2 / w_deformation gained in phase 2; and "
            f"e_budget_error gained from the first row to the end / e_dissipated_sum gained over the same "
            f"span (mean of the realisations). phi_J: `micromacro jam` pressure fit, mean +- sd over the "
            f"realisations; the shift to the reference +- its standard error sqrt(sd^2/n + sd_ref^2/n_ref). Cost: CPU time of one run (mean over the realisations; one thread, niced, "
            f"machine shared), ratio to dt = t_c/{DT_COST_REFERENCE}; wall time beside it.\n\n")
    lines = ["| dt/t_c | steps | stable | P* one run rms / max | P* mean rms / max | P* mean rms, nu >= "
             f"{FAR_NU} | scatter of one run (all / nu >= {FAR_NU}) | budget phase 2 | budget run | phi_J "
             "(pressure) | phi_J - ref | CPU s | CPU / 1/50 | wall s | wall / 1/50 |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        stable = f"{r['stable']}/{r['runs']}" + ("" if r["stable"] == r["runs"] else f" (rc {r['rc']})")
        if not r["stable"]:
            lines.append(f"| 1/{r['fraction']} | - | {stable} | - | - | - | - | - | - | - | - | {r['cpu']:.1f} | "
                         f"{fmt(r.get('cpu_ratio'), '.2f')} | {r['wall']:.1f} | {fmt(r.get('wall_ratio'), '.2f')} |")
            continue
        ref = r["fraction"] == DT_REFERENCE
        one = "(reference)" if ref else f"{fmt(r.get('one_rms'), '.3f')} / {fmt(r.get('one_max'), '.3f')}"
        mean = ("(reference)" if ref else f"{r['mean_rms']:.3f} / {r['mean_max']:.3f} "
                f"(noise {fmt(r.get('mean_noise'), '.3f')})")
        far = "(reference)" if ref else f"{r['mean_rms_far']:.4f} (noise {fmt(r.get('mean_noise_far'), '.4f')})"
        lines.append(
            f"| 1/{r['fraction']} | {r['steps']} | {stable} | {one} | {mean} | {far} | "
            f"{fmt(r.get('scatter_rms'), '.3f')} / {fmt(r.get('scatter_rms_far'), '.4f')} | "
            f"{r['budget_phase2']:+.2e} | {r['budget_run']:+.2e} | {r['phi_J']:.4f} +- {fmt(r['phi_J_sd'], '.4f')} | "
            f"{'-' if ref else format(r['phi_J_shift'], '+.4f') + ' +- ' + fmt(r.get('phi_J_shift_se'), '.4f')} | {r['cpu']:.1f} | {fmt(r.get('cpu_ratio'), '.2f')} | {r['wall']:.1f} | "
            f"{fmt(r.get('wall_ratio'), '.2f')} |")
    first = [r["budget_first_row"] for r in rows if r["stable"]]
    tail = (f"\nThe first row's e_budget_error (after step 1), left out of 'budget run' above: "
            f"{min(first):+.2e} to {max(first):+.2e} of the run's dissipation at every dt.\n") if first else ""
    per = ["", "phi_J of each realisation (pressure fit):", "", "| dt/t_c | " +
           " | ".join(f"r{i}" for i in range(n_real)) + " |", "|---" * (n_real + 1) + "|"]
    for r in rows:
        if r["stable"]:
            per.append(f"| 1/{r['fraction']} | " + " | ".join(f"{v:.4f}" for v in r["phi_J_runs"]) + " |")
    return head + "\n".join(lines) + "\n" + tail + "\n".join(per) + "\n"


def plot_dt(by_dt, grid, rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(16, 5.4))
    cmap = plt.get_cmap("viridis")
    color = {f: cmap(i / max(1, len(DT_FRACTIONS) - 1)) for i, f in enumerate(DT_FRACTIONS)}
    for f in DT_FRACTIONS:
        for r in by_dt[f]:
            if r["stable"]:
                ax[0].semilogy(r["nu"], np.maximum(r["p_star"], 1e-7), color=color[f], lw=0.7,
                               label=f"t_c/{f}" if r["realisation"] == 0 else None)
    ax[0].set(xlabel="nu", ylabel="P*", title=f"P*(nu) through jamming, every run (N = {DT_COUNT}, kc/k = 20)",
              xlim=(0.5, 0.82), ylim=(1e-6, None))
    ax[0].legend(fontsize=8)
    ref = next(r for r in rows if r["fraction"] == DT_REFERENCE)
    ref_mean = ref["mean_curve"]
    for f in DT_FRACTIONS:
        if f == DT_REFERENCE:
            continue
        for r in by_dt[f]:
            if r["stable"]:
                ax[1].plot(grid, (r["p_grid"] - ref_mean) / ref_mean, color=color[f], lw=0.4, alpha=0.5)
        row = next((x for x in rows if x["fraction"] == f and "rel_mean" in x), None)
        if row:
            ax[1].plot(grid, row["rel_mean"], color=color[f], lw=2, label=f"t_c/{f}: mean of {row['stable']}")
    for r in by_dt[DT_REFERENCE]:
        if r["stable"]:
            ax[1].plot(grid, (r["p_grid"] - ref_mean) / ref_mean, color="k", lw=0.4, alpha=0.5,
                       label=f"t_c/{DT_REFERENCE}: each run" if r["realisation"] == 0 else None)
    ax[1].axhline(0, color="k", lw=0.5)
    ax[1].set(xlabel="nu", ylabel="(P* - <P*>_ref) / <P*>_ref", ylim=(-0.4, 0.4),
              title=f"relative to the mean of the t_c/{DT_REFERENCE} runs (thin: single runs)")
    ax[1].legend(fontsize=7)
    good = [r for r in rows if r["stable"] and r["fraction"] != DT_REFERENCE]
    x = [1.0 / r["fraction"] for r in good]
    ax[2].loglog(x, [r["mean_rms"] for r in good], "o-", label="P* rms error of the mean curve")
    ax[2].loglog(x, [r["mean_rms_far"] for r in good], "s-", label=f"same, nu >= {FAR_NU}")
    ax[2].loglog(x, [r.get("mean_noise", math.nan) for r in good], "o:", color="C0", mfc="none",
                 label="its noise (no dt effect)")
    ax[2].loglog(x, [r.get("mean_noise_far", math.nan) for r in good], "s:", color="C1", mfc="none",
                 label=f"its noise, nu >= {FAR_NU}")
    allr = [r for r in rows if r["stable"]]
    ax[2].loglog([1.0 / r["fraction"] for r in allr], [r.get("scatter_rms", math.nan) for r in allr], "d--",
                 color="0.5", label="scatter of one run (sd/mean, rms)")
    ax[2].loglog([1.0 / r["fraction"] for r in allr], [abs(r["budget_phase2"]) for r in allr], "^-",
                 label="|budget error| / W, phase 2")
    ax[2].loglog([1.0 / r["fraction"] for r in allr], [abs(r["budget_run"]) for r in allr], "v-",
                 label="|budget error| / D, whole run")
    ax2 = ax[2].twinx()
    ax2.loglog([1.0 / r["fraction"] for r in rows], [r["cpu"] for r in rows], "k:", marker="x", label="CPU s per run")
    ax2.set_ylabel("CPU seconds per run")
    ax[2].set(xlabel="dt / t_c", ylabel="relative error", title="error and cost against dt")
    h1, l1 = ax[2].get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax[2].legend(h1 + h2, l1 + l2, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------- (b) particle count
def analyse_n(folder: pathlib.Path, max_n):
    per_run = []
    for run in n_runs(max_n):
        d, info = load(folder, run)
        if info is None:
            continue
        phi, sig = phi_j(d / "fit.json", "pressure") if info["rc"] == 0 else (math.nan, math.nan)
        joint, _ = phi_j(d / "fit.json", "joint") if info["rc"] == 0 else (math.nan, math.nan)
        steps = math.nan
        if info["rc"] == 0:
            with open(d / "observables.csv") as f:
                for last in f:
                    pass
            steps = int(float(last.split(",")[0]))
        per_run.append(dict(name=run["name"], count=run["count"], seed=run["seed"], rc=info["rc"], phi_J=phi,
                            sigma=sig, joint=joint, cpu=info["cpu_seconds"], wall=info["wall_seconds"],
                            steps=steps, rss_mb=info["max_rss_kb"] / 1024))
    rows = []
    for count, _ in N_PLAN:
        rs = [r for r in per_run if r["count"] == count and r["rc"] == 0]
        if not rs:
            continue
        phis = np.array([r["phi_J"] for r in rs])
        joints = np.array([r["joint"] for r in rs])
        ok = np.isfinite(phis)
        sd = float(np.std(phis[ok], ddof=1)) if ok.sum() > 1 else math.nan
        rows.append(dict(count=count, seeds=len(rs), fitted=int(ok.sum()), mean=float(np.mean(phis[ok])), sd=sd,
                         sem=sd / math.sqrt(ok.sum()) if ok.sum() > 1 else math.nan,
                         spread=float(np.ptp(phis[ok])) if ok.sum() > 1 else math.nan,
                         mean_joint=float(np.mean(joints[np.isfinite(joints)])) if np.isfinite(joints).any() else math.nan,
                         joint_ok=int(np.isfinite(joints).sum()),
                         mean_sigma=float(np.mean([r["sigma"] for r in rs if math.isfinite(r["sigma"])])),
                         cpu=float(np.mean([r["cpu"] for r in rs])), wall=float(np.mean([r["wall"] for r in rs])),
                         ns=float(np.mean([r["cpu"] / (r["steps"] * count) * 1e9 for r in rs])),
                         rss=float(np.max([r["rss_mb"] for r in rs]))))
    return per_run, rows


def n_table(per_run, rows):
    head = (f"Particle-count study: mu = 0.5, kc/k = 0, {N_RATE:g}x the paper's strain rate, dt = {PAPER_DT} "
            f"(t_c/50), compress to 0.5, relax, compress to 0.82; phi_J = `micromacro jam` pressure fit of the "
            f"second compression. Seeds {N_SEED0}, {N_SEED0 + 1}, ... Scatter: sample standard deviation over "
            f"seeds (sd), its standard error of the mean (sem = sd/sqrt(n)), and the full range. sigma: the mean "
            f"of the fits' own sigma_with_window (mostly their window spread). The joint fit (pressure and C4* "
            f"sharing phi_J) is listed where it succeeded. Cost: CPU time of one run (one thread, niced, shared machine), "
            f"wall time beside it, CPU ns per particle-step, peak RSS.\n\n")
    lines = ["| N | seeds | phi_J mean | sd | sem | range | mean fit sigma | phi_J (joint) mean | CPU s per run | "
             "wall s per run | ns per particle-step | peak RSS MB |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        f = (lambda v: "-" if not math.isfinite(v) else f"{v:.4f}")
        lines.append(f"| {r['count']} | {r['seeds']} | {r['mean']:.4f} | {f(r['sd'])} | {f(r['sem'])} | {f(r['spread'])} | "
                     f"{r['mean_sigma']:.4f} | {f(r['mean_joint'])} ({r['joint_ok']}/{r['seeds']} fitted) | {r['cpu']:.0f} | {r['wall']:.0f} | {r['ns']:.0f} | "
                     f"{r['rss']:.0f} |")
    runs = ["", "Per run:", "", "| run | N | seed | phi_J (pressure) | sigma | phi_J (joint) | steps | CPU s | wall s |",
            "|---|---|---|---|---|---|---|---|---|"]
    for r in per_run:
        runs.append(f"| {r['name']} | {r['count']} | {r['seed']} | {r['phi_J']:.4f} | {r['sigma']:.4f} | "
                    f"{fmt(r['joint'], '.4f') if math.isfinite(r['joint']) else 'failed'} | {r['steps']} | {r['cpu']:.0f} | {r['wall']:.0f} |"
                    if r["rc"] == 0 else f"| {r['name']} | {r['count']} | {r['seed']} | failed (rc {r['rc']}) | | | | "
                    f"{r['cpu']:.0f} | {r['wall']:.0f} |")
    return head + "\n".join(lines + runs) + "\n"


def plot_n(per_run, rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    ok = [r for r in per_run if r["rc"] == 0]
    ax[0].semilogx([r["count"] for r in ok], [r["phi_J"] for r in ok], "o", color="0.6", ms=4, label="one seed")
    ax[0].errorbar([r["count"] for r in rows], [r["mean"] for r in rows],
                   yerr=[r["sd"] if math.isfinite(r["sd"]) else 0 for r in rows], fmt="s-", capsize=4,
                   color="C0", label="mean +- sd over seeds")
    ns = [r["count"] for r in rows]
    ax[0].fill_between(ns, [r["mean"] - r["mean_sigma"] for r in rows], [r["mean"] + r["mean_sigma"] for r in rows],
                       color="C1", alpha=0.15, label="mean +- the fits' own sigma_with_window")
    ax[0].set(xlabel="N", ylabel="phi_J (pressure fit)", title=f"phi_J vs N (mu = 0.5, kc/k = 0, {N_RATE:g}x rate)")
    ax[0].legend(fontsize=8)
    ax[1].loglog([r["count"] for r in ok], [r["cpu"] for r in ok], "o", label="CPU s per run")
    ax[1].loglog([r["count"] for r in ok], [r["wall"] for r in ok], "x", label="wall s per run")
    ax[1].set(xlabel="N", ylabel="seconds", title="cost of one run (one thread)")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------- main
def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(root / "runs" / "trade"), help="folder of the runs")
    ap.add_argument("--study", choices=["dt", "n", "both"], default="both")
    ap.add_argument("--binary", default=str(root / "build" / "micromacro"))
    ap.add_argument("--max-n", type=int, default=50000, help="skip particle counts above this")
    ap.add_argument("--cpu-budget", type=float, default=3600.0,
                    help="stop starting new runs once this many CPU seconds were spent in this call")
    ap.add_argument("--plot-only", action="store_true", help="run nothing; plot and tabulate what is there")
    ap.add_argument("--figures", default=str(root / "docs" / "figures"))
    args = ap.parse_args()
    folder = pathlib.Path(args.out)
    figures = pathlib.Path(args.figures)
    figures.mkdir(parents=True, exist_ok=True)

    todo = []
    if args.study in ("dt", "both"):
        todo += [(folder / "dt", r) for r in dt_runs()]
    if args.study in ("n", "both"):
        todo += [(folder / "n", r) for r in n_runs(args.max_n)]
    if not args.plot_only:
        spent = 0.0
        for sub, run in todo:
            sub.mkdir(parents=True, exist_ok=True)
            spent += run_one(run, sub, args.binary, args.cpu_budget - spent)
        print(f"CPU spent on runs in this call: {spent:.0f} s", flush=True)

    tables = []
    if args.study in ("dt", "both"):
        by_dt, grid, rows = analyse_dt(folder / "dt")
        if rows:
            tables.append("## (a) Time step\n\n" + dt_table(rows, grid))
            plot_dt(by_dt, grid, rows, figures / "trade_dt.png")
    if args.study in ("n", "both"):
        per_run, rows = analyse_n(folder / "n", args.max_n)
        if rows:
            tables.append("## (b) Particle count\n\n" + n_table(per_run, rows))
            plot_n(per_run, rows, figures / "trade_n.png")
    text = ("# Speed-accuracy trade tables (written by analysis/scripts/trade_study.py)\n\n" + "\n".join(tables))
    if tables and args.study == "both":   # one study alone only prints its table
        (figures / "trade_tables.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
