#!/usr/bin/env bash
# The main job of README.md: installs what is missing, builds, and runs the demo into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/install-deps.sh
bash .ci/build.sh
build="${MM_BUILD_DIR:-build}"
mkdir -p out
# The Python that install-deps.sh gave numpy/matplotlib/h5py (a pyenv or conda python3 earlier
# in PATH lacks them), as `micromacro plot` does.
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
# Fig. 1 of the paper: the hysteretic adhesive law along a load/unload/reload path.
"$build/micromacro" contact-curve --scene data/scenes/fig1-contact.toml --radii 1.0,1.0 \
  --overlaps data/contact-paths/fig1-path.csv --out out/contact-curve.csv
# A scaled paper sweep: N = 1000 at 20x the paper's strain rate, kc/k in {0, 20} x mu in {0, 0.5}
# (the paper's is N = 5000, six kc, 1x; docs/reproduction.md), each run fitted by `micromacro jam`.
rm -rf out/sweep out/figures && mkdir -p out/figures
"$py" analysis/scripts/paper_sweep.py --rate 20 --count 1000 --kc 0,20 --out out/sweep --binary "$build/micromacro"
# The paper's figures across the sweep (Figs. 2, 3, 4 and phi_J against kc/k) ...
"$py" analysis/plot/sweep_figures.py --sweep out/sweep --out out/figures | tee out/figures/fits.md
# ... and one run's own figures and fit summary.
run=out/sweep/paper_mu0.5_kc20.0_n1000_r20
"$build/micromacro" plot "$run/observables.csv"
"$build/micromacro" jam "$run/observables.csv" --out "$run/fit.json"
echo "main job done: figures in out/figures/ (fig2_fractions.png, fig3_pressure.png, fig4_coordination.png, phiJ_vs_kc.png) and $run/"
