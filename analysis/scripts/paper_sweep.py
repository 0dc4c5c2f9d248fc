#!/usr/bin/env python3
"""Runs the paper's sweep (or part of it) at a chosen multiple of the paper's strain rate.

Each scene of data/scenes/sweep/ (or any scene given with --scene) is rewritten with every
phase duration divided by RATE and the output intervals scaled to keep the same number of
rows per unit of volume fraction, then run with `micromacro run`, then fitted with
`micromacro jam`. Runs that already finished (a fit.json exists) are skipped, so the script
can be stopped and started again; a run stopped midway continues from its checkpoint.

  python3 analysis/scripts/paper_sweep.py --rate 10 --out runs/sweep-r10
  python3 analysis/scripts/paper_sweep.py --rate 20 --count 1000 --kc 0,20 --out out/sweep
  python3 analysis/scripts/paper_sweep.py --rate 30 --scene data/scenes/sweep/paper_mu0.5_kc20.0.toml \
      --out runs/rate
  python3 analysis/scripts/paper_sweep.py --rate 10 --mu 0.5 --kc 0,20 --seeds 2017,2018,2019 \
      --out runs/seeds          # one run per seed: the sample-to-sample scatter of phi_J
"""
import argparse
import pathlib
import re
import subprocess
import sys
import time

root = pathlib.Path(__file__).resolve().parents[2]


def scaled_scene(text: str, rate: float, count=None, seed=None) -> str:
    """The scene with durations / rate, output intervals / rate (rounded, at least 1), and
    optionally another particle count and another seed of the random packing."""
    def scale_duration(m):
        return f"{m.group(1)}{float(m.group(2)) / rate!r}"

    def scale_every(m):
        return f"{m.group(1)}{max(1, round(int(m.group(2)) / rate))}"

    text = re.sub(r"^(duration\s*=\s*)([0-9.eE+-]+)", scale_duration, text, flags=re.M)
    text = re.sub(r"^((?:observables|snapshots)_every\s*=\s*)([0-9]+)", scale_every, text, flags=re.M)
    if count:
        text, n = re.subn(r"^count\s*=\s*[0-9]+", f"count = {count}", text, flags=re.M)
        if n != 1:
            raise SystemExit("the scene has no single `count = N` line to change")
    if seed is not None:
        text, n = re.subn(r"^seed\s*=\s*[0-9]+", f"seed = {seed}", text, flags=re.M)
        if n != 1:
            raise SystemExit("the scene has no single `seed = N` line to change")
    return f"# written by analysis/scripts/paper_sweep.py at {rate}x the paper's strain rate\n" + text


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rate", type=float, required=True, help="multiple of the paper's strain rate")
    ap.add_argument("--out", required=True, help="folder for one sub-folder per scene")
    ap.add_argument("--scene", action="append", help="scene file(s); default: data/scenes/sweep/*.toml")
    ap.add_argument("--count", type=int, help="particle count (default: the scene's)")
    ap.add_argument("--kc", help="only these kc/k, comma-separated (default: all)")
    ap.add_argument("--mu", help="only these mu, comma-separated (default: all)")
    ap.add_argument("--seeds", help="one run per seed of the random packing, comma-separated "
                    "(default: the scene's seed, one run)")
    ap.add_argument("--binary", default=str(root / "build" / "micromacro"))
    args = ap.parse_args()
    try:
        seeds = [int(x) for x in args.seeds.split(",")] if args.seeds else [None]
    except ValueError:
        raise SystemExit(f"--seeds {args.seeds}: expected integers separated by commas")

    scenes = [pathlib.Path(s) for s in args.scene] if args.scene else sorted(
        (root / "data" / "scenes" / "sweep").glob("paper_mu*.toml"))
    def wanted(scene):
        m = re.match(r"paper_mu([0-9.]+)_kc([0-9.]+)$", scene.stem)
        if not m:
            return True
        ok_mu = not args.mu or float(m[1]) in {float(x) for x in args.mu.split(",")}
        ok_kc = not args.kc or float(m[2]) in {float(x) for x in args.kc.split(",")}
        return ok_mu and ok_kc

    scenes = [s for s in scenes if wanted(s)]
    if not scenes:
        raise SystemExit("no scene left after --kc/--mu")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rate_tag = f"r{args.rate:g}"
    for scene, seed in ((sc, sd) for sc in scenes for sd in seeds):
        name = f"{scene.stem}_n{args.count}_{rate_tag}" if args.count else f"{scene.stem}_{rate_tag}"
        if seed is not None:
            name += f"_s{seed}"
        run_dir = out / name
        fit = run_dir / "fit.json"
        if fit.exists():
            print(f"{name}: done already", flush=True)
            continue
        scene_file = out / f"{name}.toml"
        scene_file.write_text(scaled_scene(scene.read_text(), args.rate, args.count, seed))
        start = time.time()
        # An interrupted run continues from its checkpoint (the rewritten scene has the same bytes).
        resume = (run_dir / "checkpoint.mmck").exists()
        subprocess.run([args.binary, "run", str(scene_file), "--out", str(run_dir),
                        "--resume" if resume else "--overwrite", "--quiet"], check=True)
        wall = time.time() - start
        subprocess.run([args.binary, "jam", str(run_dir / "observables.csv"), "--out", str(fit)], check=True)
        (run_dir / "wall_seconds.txt").write_text(f"{wall:.1f}\n")
        print(f"{name}: {wall:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
