#!/bin/sh
# Benchmark: `micromacro voronoi` against voro++'s radical tessellation on the shared 5000-sphere
# dense packing (radii uniform in [0.5, 1.5], LAMMPS squeeze nu 0.3 -> ~0.66, see dense_packing.in).
# Prints the largest per-particle relative volume difference, face-count mismatches, and the CPU
# (user+sys) and wall times of both programs: medians of RUNS alternating runs, and their ratio.
# Usage: voronoi_vs_voropp.sh BUILD_DIR [SHARED_DIR] [RUNS]   (work files in $WORK, default /tmp)
set -eu
BUILD=$(cd "$1" && pwd)
SHARED=${2:-/work/shared}
RUNS=${3:-7}
HERE=$(cd "$(dirname "$0")" && pwd)
WORK=${WORK:-/tmp}/mm_voronoi_bench
mkdir -p "$WORK" && cd "$WORK"
command -v voro++ > /dev/null || { echo "voro++ not on PATH (apt-get install voro++)"; exit 1; }

if [ ! -s dense5000.txt ]; then
  echo "making the 5000-sphere dense packing with LAMMPS (once, kept in $WORK)"
  lmp -var N 5000 -in "$SHARED/peers/lammps/make_init.in" > make_init.log
  lmp -var SHARED "$SHARED" -in "$HERE/dense_packing.in" > dense_packing.log
  "$HERE/dump_to_spheres.sh" dense.dump > dense5000.txt
fi
set -- $(head -1 dense5000.txt | cut -c7-)
tail -n +2 dense5000.txt > voro_input.txt   # id x y z r, as voro++ -r reads it

run_mm() { /usr/bin/time -f "%U %S %e" -o t_mm.txt "$BUILD/micromacro" voronoi dense5000.txt --out cells.csv > mm.log; }
run_img() { /usr/bin/time -f "%U %S %e" -o t_img.txt "$BUILD/micromacro" voronoi dense5000.txt --out cells_images.csv --method images > img.log; }
run_voro() { /usr/bin/time -f "%U %S %e" -o t_voro.txt voro++ -p -r -c "%i %v %s" "$@" voro_input.txt; }
: > times_mm.txt; : > times_voro.txt; : > times_img.txt
i=0
while [ $i -lt "$RUNS" ]; do
  run_mm; cat t_mm.txt >> times_mm.txt
  run_voro "$@"; cat t_voro.txt >> times_voro.txt
  run_img; cat t_img.txt >> times_img.txt
  i=$((i + 1))
done
cat mm.log img.log
python3 - <<'PY'
import csv, statistics
for name in ("cells.csv", "cells_images.csv"):
  mine = {int(r["id"]): r for r in csv.DictReader(open(name))}
  voro = {}
  for line in open("voro_input.txt.vol"):
      i, v, s = line.split()
      voro[int(i)] = (float(v), int(s))
  worst, faces = 0.0, 0
  for i, (v, s) in voro.items():
      worst = max(worst, abs(float(mine[i]["cell_volume"]) - v) / v)
      faces += int(mine[i]["neighbours"]) != s
  hidden = sum(1 for r in mine.values() if float(r["cell_volume"]) == 0.0)
  print(f"{name}: particles {len(mine)}, voro++ cells {len(voro)}, micromacro hidden {hidden}, "
        f"largest relative volume difference {worst:.2e} (voro++ prints 6 significant digits), "
        f"face-count mismatches {faces}")
a = {int(r["id"]): float(r["cell_volume"]) for r in csv.DictReader(open("cells.csv"))}
b = {int(r["id"]): float(r["cell_volume"]) for r in csv.DictReader(open("cells_images.csv"))}
print(f"periodic vs images: largest relative volume difference {max(abs(a[i] - b[i]) / a[i] for i in a):.2e}")
def med(path):
    rows = [list(map(float, l.split())) for l in open(path) if l.strip()]
    return statistics.median(r[0] + r[1] for r in rows), statistics.median(r[2] for r in rows), len(rows)
cm, wm, n = med("times_mm.txt")
cv, wv, _ = med("times_voro.txt")
ci, wi, _ = med("times_img.txt")
print(f"median of {n} alternating runs (end to end: read, compute, write), cpu = user+sys:")
print(f"  voro++                               cpu {cv:.3f} s wall {wv:.3f} s")
print(f"  micromacro (auto: periodic 1-sheeted) cpu {cm:.3f} s wall {wm:.3f} s  ratio cpu {cm / cv:.2f} wall {wm / wv:.2f}")
print(f"  micromacro --method images           cpu {ci:.3f} s wall {wi:.3f} s  ratio cpu {ci / cv:.2f} wall {wi / wv:.2f}")
PY
