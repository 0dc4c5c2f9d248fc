#!/usr/bin/env bash
# The main job of README.md: installs what is missing, builds, and runs the demo into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/install-deps.sh
bash .ci/build.sh
build="${MM_BUILD_DIR:-build}"
mkdir -p out
# Fig. 1 of the paper: the hysteretic adhesive law along a load/unload/reload path.
"$build/micromacro" contact-curve --scene data/scenes/fig1-contact.toml --radii 1.0,1.0 \
  --overlaps data/contact-paths/fig1-path.csv --out out/contact-curve.csv
# A scaled paper scene (N = 1000, 20x the paper's rate, frictional, kc/k = 20), then its figures.
"$build/micromacro" run data/scenes/quick.toml --out out/quick --overwrite
/usr/bin/python3 analysis/plot/mm_plot.py run-curves out/quick/observables.csv out/quick/
# The jamming density of its compression branch, every estimator with its uncertainty.
"$build/micromacro" jam out/quick/observables.csv --out out/quick/fit.json
echo "main job done: figures in out/ (contact-curve.png, quick/pressure.png, quick/coordination.png, quick/fractions.png)"
