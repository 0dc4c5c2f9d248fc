#!/bin/sh
# Benchmark: `micromacro voronoi` against voro++'s radical tessellation on the shared 5000-sphere
# dense packing (radii uniform in [0.5, 1.5], LAMMPS squeeze nu 0.3 -> ~0.66, see dense_packing.in).
# Prints the largest per-particle relative volume difference, face-count mismatches, and the CPU
# (user+sys, from wait4) and wall times of both programs: medians of RUNS alternating runs, and
# their ratio.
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

# Timing: each program is started by Python and reaped with os.wait4, whose rusage gives the
# child's user + sys CPU time to the microsecond (/usr/bin/time prints 10 ms steps, a sixth of
# voro++'s whole run). Order within a round: micromacro (auto), voro++, micromacro --method images.
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
/usr/bin/python3 - "$RUNS" "$BUILD/micromacro" "$@" <<'PY'
import os, subprocess, sys, time
runs, mm, box = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
programs = {
    "mm": ([mm, "voronoi", "dense5000.txt", "--out", "cells.csv"], "mm.log"),
    "voro": (["voro++", "-p", "-r", "-c", "%i %v %s"] + box + ["voro_input.txt"], os.devnull),
    "img": ([mm, "voronoi", "dense5000.txt", "--out", "cells_images.csv", "--method", "images"], "img.log"),
}
out = {name: open(f"times_{name}.txt", "w") for name in programs}
for _ in range(runs):
    for name, (cmd, log) in programs.items():
        with open(log, "w") as f:
            t0 = time.perf_counter()
            child = subprocess.Popen(cmd, stdout=f)
            _, status, ru = os.wait4(child.pid, 0)
            wall = time.perf_counter() - t0
        if status != 0: sys.exit(f"{cmd[0]} failed (status {status})")
        out[name].write(f"{ru.ru_utime:.6f} {ru.ru_stime:.6f} {wall:.6f}\n")
PY
cat mm.log img.log
/usr/bin/python3 - <<'PY'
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
print(f"median of {n} alternating runs (end to end: read, compute, write), cpu = user+sys (wait4 rusage):")
print(f"  voro++                               cpu {cv:.3f} s wall {wv:.3f} s")
print(f"  micromacro (auto: periodic 1-sheeted) cpu {cm:.3f} s wall {wm:.3f} s  ratio cpu {cm / cv:.2f} wall {wm / wv:.2f}")
print(f"  micromacro --method images           cpu {ci:.3f} s wall {wi:.3f} s  ratio cpu {ci / cv:.2f} wall {wi / wv:.2f}")
PY
