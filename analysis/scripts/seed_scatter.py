#!/usr/bin/env python3
"""The sample-to-sample scatter of phi_J over seeds, from a paper_sweep.py --seeds folder.

Reads every RUN/fit.json whose folder is named like paper_mu<mu>_kc<kc>[_n<N>]_r<rate>_s<seed>
(as `paper_sweep.py --seeds` names them) and prints, as Markdown:
  - per (mu, kc/k, rate, N) and estimator: the runs that succeeded, mean, sample sd, sem = sd /
    sqrt(n), range;
  - per (mu, rate, N) and estimator, each kc/k against the lowest one: the difference of the
    means with its sem (sqrt(sem_a^2 + sem_b^2)) and their ratio.
A run whose estimator failed is left out of that estimator (the count says how many remain).

  python3 analysis/scripts/paper_sweep.py --rate 10 --mu 0.5 --kc 0,20 --seeds 2017,2018,2019,2020 \\
      --out runs/seeds
  python3 analysis/scripts/seed_scatter.py runs/seeds
"""
import argparse
import json
import math
import pathlib
import re
import statistics
import sys

NAME = re.compile(r"paper_mu([0-9.]+)_kc([0-9.]+)(?:_n(\d+))?_r([0-9.]+)_s(\d+)$")
ESTIMATORS = ("onset", "pressure", "coordination", "joint")


def read_runs(folder: pathlib.Path):
    """{(mu, kc, rate, n): {estimator: [phi_J of each run that succeeded]}}, and the seeds."""
    groups, seeds = {}, {}
    for fit in sorted(folder.glob("*/fit.json")):
        m = NAME.match(fit.parent.name)
        if not m:
            continue
        key = (float(m[1]), float(m[2]), float(m[4]), int(m[3]) if m[3] else None)
        try:
            report = json.loads(fit.read_text())
        except (OSError, json.JSONDecodeError) as e:
            raise SystemExit(f"{fit}: {e}")
        values = groups.setdefault(key, {name: [] for name in ESTIMATORS})
        for est in report.get("estimators", []):
            if est.get("name") in values and est.get("status") == "ok" and est.get("phi_J") is not None:
                values[est["name"]].append(float(est["phi_J"]))
        seeds.setdefault(key, []).append(int(m[5]))
    return groups, seeds


def stats(v):
    if len(v) < 2:
        return None
    sd = statistics.stdev(v)
    return statistics.mean(v), sd, sd / math.sqrt(len(v)), min(v), max(v)


def label(key):
    mu, kc, rate, n = key
    return f"| {mu:g} | {kc:g} | {rate:g} | {n if n else 'scene'} |"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", help="the --out folder of paper_sweep.py --seeds")
    args = ap.parse_args()
    groups, seeds = read_runs(pathlib.Path(args.folder))
    if not groups:
        raise SystemExit(f"{args.folder}: no run folders named paper_mu*_kc*_r*_s<seed> with a fit.json")
    print("| mu | kc/k | rate | N | estimator | runs | mean phi_J | sd | sem | range |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for key in sorted(groups, key=lambda k: (k[0], k[2], k[3] or 0, k[1])):
        for name in ESTIMATORS:
            v = groups[key][name]
            s = stats(v)
            if s is None:
                print(f"{label(key)} {name} | {len(v)} of {len(seeds[key])} | - | - | - | - |")
                continue
            mean, sd, sem, lo, hi = s
            print(f"{label(key)} {name} | {len(v)} of {len(seeds[key])} | {mean:.4f} | {sd:.4f} | {sem:.4f} "
                  f"| {lo:.4f}-{hi:.4f} |")
    print()
    print("| mu | rate | N | estimator | kc/k against kc/k | difference of the means | sem | difference / sem |")
    print("|---|---|---|---|---|---|---|---|")
    families = {}
    for key in groups:
        families.setdefault((key[0], key[2], key[3]), []).append(key)
    for (mu, rate, n), keys in sorted(families.items(), key=lambda f: (f[0][0], f[0][1], f[0][2] or 0)):
        keys.sort(key=lambda k: k[1])
        base = keys[0]
        for other in keys[1:]:
            for name in ESTIMATORS:
                a, b = stats(groups[base][name]), stats(groups[other][name])
                if a is None or b is None:
                    continue
                diff, sem = b[0] - a[0], math.hypot(a[2], b[2])
                ratio = f"{diff / sem:+.1f}" if sem > 0 else "-"  # equal values in every run
                print(f"| {mu:g} | {rate:g} | {n if n else 'scene'} | {name} | {other[1]:g} against {base[1]:g} "
                      f"| {diff:+.4f} | {sem:.4f} | {ratio} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
