#!/usr/bin/env bash
# Full 52000-step comparison of the shared benchmark scene with LAMMPS (pair granular), and the
# speed ratio against LAMMPS gran/hooke/history, measured alternately: one pinned thread against
# one process, and 2 threads against 2 MPI ranks. Needs `lmp` (Debian lammps; mpirun for the ranks).
# Usage: tests/benchmarks/lammps_crosscheck.sh [BUILD_DIR] [REPEATS]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"; root="$(cd "$here/../.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"; repeats="${2:-3}"
shared="$root/../shared/peers/lammps"
work="$(mktemp -d)"; cd "$work"
cp "$root/tests/data/lammps-bench/init.data" .
sed "s#../../tests/data/lammps-bench/init.data#$work/init.data#; s/observables_every = 500/observables_every = 2000/" \
  "$root/data/scenes/lammps-bench.toml" > bench.toml
# The scene computes no energy budget, as LAMMPS does not; timed also with it, as our other scenes run.
sed "s/^energy_budget = false/energy_budget = true/" bench.toml > bench_budget.toml
grep -q "^energy_budget = true" bench_budget.toml
# The one-thread runs of both programs on the same (last) CPU: the vCPUs of these machines
# differ by up to 1.3 x, and an unpinned run lands on either (docs/performance.md, eighth round).
# Two threads are compared with the faster of two one-thread runs of the same round, one on
# each end CPU: against a slow vCPU alone they read up to 1.4 x too well (tenth round).
pin=() other=()
if command -v taskset > /dev/null; then pin=(taskset -c "$(($(nproc) - 1))"); other=(taskset -c 0); fi
# Two cores: LAMMPS on 2 MPI ranks (where mpirun is), beside the 2-thread run below.
cpus=2
mpi=(); if command -v mpirun > /dev/null; then mpi=(mpirun --allow-run-as-root -np "$cpus"); fi
# Where the host put the two vCPUs decides what two threads gain (1.7 x apart from 1.2 x on the
# same build: docs/performance.md, twenty-third round): the cost of a cache line moved between
# them, by bench_thread_border, before and after the runs.
border_line_ns() {
  local bench="$build/tests/benchmarks/bench_thread_border"
  [ -x "$bench" ] || { echo "?"; return; }
  OMP_NUM_THREADS=2 OMP_PROC_BIND=true "$bench" --benchmark_filter='BorderLinesEachStep/(0|75)/' \
    --benchmark_repetitions=3 --benchmark_report_aggregates_only=true --benchmark_format=json 2> /dev/null |
    /usr/bin/python3 -c '
import json, sys
runs = {r["run_name"]: r["real_time"] for r in json.load(sys.stdin)["benchmarks"] if r.get("aggregate_name") == "median"}
lines = [r for r in runs if "/75/" in r + "/"][0]
base = [r for r in runs if "/0/" in r + "/"][0]
print(f"{(runs[lines] - runs[base]) / (75 * 15):.1f}")'
}
border_before="$(border_line_ns)"
for r in $(seq "$repeats"); do
  /usr/bin/time -f "%e" -o lmp_granhooke_$r.time "${pin[@]}" lmp -in "$shared/bench_granhooke.in" -log lmp_granhooke_$r.log > /dev/null
  if [ ${#mpi[@]} -gt 0 ]; then
    # mpirun's own output kept aside, and shown if it fails (set -e would stop without a word)
    "${mpi[@]}" lmp -in "$shared/bench_granhooke.in" -log lmp_all_$r.log > mpirun_$r.out 2>&1 ||
      { cat mpirun_$r.out >&2; exit 1; }
  fi
  OMP_NUM_THREADS=1 /usr/bin/time -f "%e" -o mm1_$r.time "${pin[@]}" "$build/micromacro" run bench.toml --out mm1_$r --quiet > /dev/null
  OMP_NUM_THREADS=1 /usr/bin/time -f "%e" -o mmb_$r.time "${pin[@]}" "$build/micromacro" run bench_budget.toml --out mmb_$r --quiet > /dev/null
  OMP_NUM_THREADS=1 /usr/bin/time -f "%e" -o mm0_$r.time "${other[@]}" "$build/micromacro" run bench.toml --out mm0_$r --quiet > /dev/null
  OMP_NUM_THREADS=2 /usr/bin/time -f "%e" -o mm2_$r.time "$build/micromacro" run bench.toml --out mm2_$r --quiet > /dev/null
done
border_after="$(border_line_ns)"
lmp -in "$shared/bench.in" -log lmp_granular.log > /dev/null
/usr/bin/python3 - "$repeats" "$cpus" "$border_before" "$border_after" <<'PY'
import csv, os, statistics, sys, re
n, cpus = int(sys.argv[1]), int(sys.argv[2])
border = sys.argv[3:5]
def loop_times(path):  # LAMMPS "Loop time of X on 1 procs for N steps"
    return [float(m.group(1)) for m in re.finditer(r"Loop time of ([0-9.eE+-]+)", open(path).read())]
lmp = [sum(loop_times(f"lmp_granhooke_{r}.log")) for r in range(1, n + 1)]
mm1 = [float(open(f"mm1_{r}.time").read()) for r in range(1, n + 1)]
mm2 = [float(open(f"mm2_{r}.time").read()) for r in range(1, n + 1)]
mmb = [float(open(f"mmb_{r}.time").read()) for r in range(1, n + 1)]
mm0 = [float(open(f"mm0_{r}.time").read()) for r in range(1, n + 1)]
faster = [min(a, b) for a, b in zip(mm1, mm0)]
print(f"median wall time over {n} alternating runs (52000 steps, 5000 particles):")
print(f"  LAMMPS gran/hooke/history (loop time): {statistics.median(lmp):.1f} s")
print(f"  micromacro, 1 thread: {statistics.median(mm1):.1f} s  -> {statistics.median(lmp)/statistics.median(mm1):.2f} x LAMMPS")
print(f"  micromacro, 1 thread, with the energy budget: {statistics.median(mmb):.1f} s  -> {statistics.median(lmp)/statistics.median(mmb):.2f} x LAMMPS")
print("  per round, LAMMPS / 1 thread: " + ", ".join(f"{l/m:.2f}" for l, m in zip(lmp, mm1)))
print(f"  micromacro, 2 threads: {statistics.median(mm2):.1f} s -> {statistics.median(mm1)/statistics.median(mm2):.2f} x 1 thread on the LAMMPS CPU")
print(f"  a cache line moved between the vCPUs (bench_thread_border): {border[0]} ns before the runs, {border[1]} ns "
      "after (close ~2-4 ns, apart ~11-13 ns: two threads gain ~1.7 x or ~1.2 x)")
print(f"  one thread on the other CPU: {statistics.median(mm0):.1f} s; 2 threads against the faster one-thread run "
      "of each round: " + ", ".join(f"{f/t:.2f}" for f, t in zip(faster, mm2)) + " x")
if os.path.exists("lmp_all_1.log"):
    lmp_all = [sum(loop_times(f"lmp_all_{r}.log")) for r in range(1, n + 1)]
    print(f"  two cores: LAMMPS on {cpus} MPI ranks {statistics.median(lmp_all):.1f} s, micromacro on "
          f"{cpus} threads {statistics.median(mm2):.1f} s -> {statistics.median(lmp_all)/statistics.median(mm2):.2f} x "
          "(per round " + ", ".join(f"{l/m:.2f}" for l, m in zip(lmp_all, mm2)) + ")")
press = {}
txt = open("lmp_granular.log").read().splitlines()
table = False
for line in txt:
    if line.startswith("Step"): table = True; continue
    if line.startswith("Loop time"): table = False
    if table:
        f = line.split()
        if len(f) >= 4 and f[0].isdigit(): press[int(f[0])] = float(f[3])
rows = {int(r["step"]): float(r["p"]) for r in csv.DictReader(open("mm1_1/observables.csv"))}
print("step  LAMMPS(pair granular)  micromacro  relative")
for s in sorted(press):
    if s in rows and s > 0:
        print(f"{s:6d} {press[s]:14.6g} {rows[s]:12.6g} {rows[s]/press[s]-1:+.2e}")
PY
echo "work folder: $work"
