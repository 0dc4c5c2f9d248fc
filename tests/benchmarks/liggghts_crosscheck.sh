#!/usr/bin/env bash
# The shared benchmark scene in LIGGGHTS (../shared/peers/liggghts/bench.in: hooke/stiffness,
# tangential history, absolute damping) and in micromacro (data/scenes/lammps-bench.toml), from
# the same init.data: the speed ratio, measured alternately on the same pinned CPU, the whole
# machine's (LIGGGHTS on as many MPI ranks as CPUs, micromacro on as many threads), and the
# pressure and kinetic energy histories side by side. Needs `liggghts` (Debian liggghts).
# Usage: tests/benchmarks/liggghts_crosscheck.sh [BUILD_DIR] [REPEATS]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"; root="$(cd "$here/../.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"; repeats="${2:-3}"
shared="$root/../shared/peers/liggghts"
command -v liggghts > /dev/null || { echo "liggghts not found (apt-get install -y liggghts)" >&2; exit 1; }
work="$(mktemp -d)"; cd "$work"
cp "$root/tests/data/lammps-bench/init.data" .
sed "s#../../tests/data/lammps-bench/init.data#$work/init.data#; s/observables_every = 500/observables_every = 2000/" \
  "$root/data/scenes/lammps-bench.toml" > bench.toml
grep -q "observables_every = 2000" bench.toml
# LIGGGHTS 3.8 has no pressure of granular pairs in thermo: the physics run sums stress/atom
# (kinetic + pair, -P V per component) on the thermo steps, as docs/dump-formats.md does. The
# timed runs use the shared input as it is.
sed 's#^thermo_style .*#compute sa all stress/atom\ncompute ss all reduce sum c_sa[1] c_sa[2] c_sa[3]\nvariable press equal -(c_ss[1]+c_ss[2]+c_ss[3])/(3*vol)\nthermo_style custom step atoms ke vol v_press#' \
  "$shared/bench.in" > bench_pressure.in
grep -q "v_press" bench_pressure.in
cpus="$(nproc)"
pin=(); if command -v taskset > /dev/null; then pin=(taskset -c "$((cpus - 1))"); fi
mpi=(); if command -v mpirun > /dev/null; then mpi=(mpirun --allow-run-as-root -np "$cpus"); fi
for r in $(seq "$repeats"); do
  "${pin[@]}" liggghts -in "$shared/bench.in" -log liggghts_$r.log > /dev/null
  OMP_NUM_THREADS=1 /usr/bin/time -f "%e" -o mm_$r.time "${pin[@]}" "$build/micromacro" run bench.toml --out mm_$r --quiet > /dev/null
  if [ ${#mpi[@]} -gt 0 ]; then
    # mpirun's own output kept aside, and shown if it fails (set -e would stop without a word)
    "${mpi[@]}" liggghts -in "$shared/bench.in" -log liggghts_all_$r.log > mpirun_$r.out 2>&1 ||
      { cat mpirun_$r.out >&2; exit 1; }
    OMP_NUM_THREADS="$cpus" /usr/bin/time -f "%e" -o mm_all_$r.time "$build/micromacro" run bench.toml --out mm_all_$r --quiet > /dev/null
  fi
done
"${pin[@]}" liggghts -in bench_pressure.in -log liggghts_pressure.log > /dev/null
/usr/bin/python3 - "$repeats" "$cpus" <<'PY'
import csv, os, re, statistics, sys
n, cpus = int(sys.argv[1]), int(sys.argv[2])
def loop_time(path):  # "Loop time of X on 1 procs for N steps", one per run segment
    return sum(float(m.group(1)) for m in re.finditer(r"Loop time of ([0-9.eE+-]+)", open(path).read()))
lig = [loop_time(f"liggghts_{r}.log") for r in range(1, n + 1)]
mm = [float(open(f"mm_{r}.time").read()) for r in range(1, n + 1)]
print(f"median over {n} alternating runs (52000 steps, 5000 particles, one pinned CPU):")
print(f"  LIGGGHTS (loop time): {statistics.median(lig):.1f} s")
print(f"  micromacro, 1 thread (whole program): {statistics.median(mm):.1f} s  -> "
      f"{statistics.median(lig) / statistics.median(mm):.2f} x LIGGGHTS")
print("  per round, LIGGGHTS / micromacro: " + ", ".join(f"{a / b:.2f}" for a, b in zip(lig, mm)))
if os.path.exists("mm_all_1.time"):
    lig_all = [loop_time(f"liggghts_all_{r}.log") for r in range(1, n + 1)]
    mm_all = [float(open(f"mm_all_{r}.time").read()) for r in range(1, n + 1)]
    print(f"  the whole machine: LIGGGHTS on {cpus} MPI ranks {statistics.median(lig_all):.1f} s, micromacro on "
          f"{cpus} threads {statistics.median(mm_all):.1f} s -> {statistics.median(lig_all) / statistics.median(mm_all):.2f} x;"
          " per round " + ", ".join(f"{a / b:.2f}" for a, b in zip(lig_all, mm_all)))
thermo, table = {}, False
for line in open("liggghts_pressure.log"):
    if line.split()[:1] == ["Step"]: table = True; continue
    if line.startswith("Loop time"): table = False
    f = line.split()
    if table and len(f) == 5 and f[0].isdigit(): thermo[int(f[0])] = (float(f[2]), float(f[3]), float(f[4]))
rows = {int(r["step"]): r for r in csv.DictReader(open("mm_1/observables.csv"))}
print("  step   P LIGGGHTS   P micromacro  relative   E_kin LIGGGHTS  E_kin micromacro  relative   V relative")
for s in sorted(thermo):
    if s in rows and s > 0:
        ke, vol, p = thermo[s]
        r = rows[s]
        mp, mk, mv = float(r["p"]), float(r["e_kin"]), float(r["box_length"]) ** 3
        print(f"{s:6d} {p:12.6g} {mp:14.6g} {mp / p - 1:+9.2e} {ke:15.6g} {mk:17.6g} {mk / ke - 1:+9.2e} {mv / vol - 1:+10.1e}")
PY
echo "work folder: $work"
