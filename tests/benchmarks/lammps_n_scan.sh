#!/usr/bin/env bash
# The cost per particle-step against N for micromacro and LAMMPS gran/hooke/history side by side,
# on the same dense state (issue 7: flat within 25 % from N = 1e3 to 1e6, with LAMMPS as the
# referee of what the machine allows). LAMMPS makes a 1000-particle packing of the shared
# benchmark scene and squeezes it as bench_granhooke.in does (nu 0.3 -> ~0.66); each N is then
# n^3 copies of it, made by each program itself (LAMMPS `replicate`, micromacro `[particles]
# replicate`), velocities and spins zero, no contact history: the same start in both. Both step
# it at the paper's strain rate with the benchmark's law, one pinned thread or process, the
# programs and the Ns alternated round by round. Every N steps the same stretch of the protocol:
# WARM_UP untimed steps, then STEPS timed ones (LAMMPS: two `run`s; micromacro: two phases). The
# copies of the unit move as the unit does, so each N rebuilds its list as often, and no N is
# timed in a colder start than another. (Until the twenty-second round the scan ran
# max(300, 3e7 / N) steps from step 0: 30 000 at 1e3 against 300 at 1e6, and the restart's
# relaxation, which rebuilds the list every 18 steps in steps 0-300 and every 490 in 3000-30 000,
# fell on the large N only: docs/performance.md, twenty-second round.)
# Times: LAMMPS's loop time of its second run, micromacro's time of its second phase.
# Prints per N the median ns per particle-step of each, their ratio, the end pressures (the same
# physics: they should agree to a few per cent) and peak RSS per particle.
# With TWO_CORES=1 each round also runs LAMMPS on 2 MPI ranks and micromacro on 2 threads
# (unpinned), and prints what each program gains from the second core at every N.
# Usage: tests/benchmarks/lammps_n_scan.sh [ROUNDS] [COPIES...]   (default 3; 1 2 3 5 10)
#        env BUILD_DIR (default build/), CPU (default the last), WARM_UP (default 100),
#        STEPS (default 300), TWO_CORES
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"; root="$(cd "$here/../.." && pwd)"
build="$(cd "${BUILD_DIR:-$root/build}" && pwd)"
rounds="${1:-3}"; shift $(( $# >= 1 ? 1 : 0 ))
copies=("$@"); [ ${#copies[@]} -gt 0 ] || copies=(1 2 3 5 10)
cpu="${CPU:-$(($(nproc) - 1))}"; warm_up="${WARM_UP:-100}"; steps="${STEPS:-300}"
shared="$root/../shared/peers/lammps"
for f in make_init.in bench_granhooke.in; do
  [ -f "$shared/$f" ] || { echo "lammps_n_scan.sh: needs $shared/$f (../shared beside the repository)" >&2; exit 1; }
done
# The scan's LAMMPS input below copies bench_granhooke.in's law: stop before any run if it changed.
grep -q "pair_style      gran/hooke/history 150000 42990 0.6 0.12" "$shared/bench_granhooke.in" ||
  { echo "lammps_n_scan.sh: bench_granhooke.in's pair_style changed: update the scan's copy" >&2; exit 1; }
command -v lmp > /dev/null || { echo "lammps_n_scan.sh: needs lmp (apt-get install lammps)" >&2; exit 1; }
two="${TWO_CORES:-0}"
if [ "$two" = 1 ] && ! command -v mpirun > /dev/null; then echo "lammps_n_scan.sh: TWO_CORES=1 needs mpirun" >&2; exit 1; fi
work="$(mktemp -d)"; cd "$work"
source "$here/scan_scene.sh"

# The unit state: 1000 particles, the benchmark's preparation squeeze, written with full precision.
lmp -var N 1000 -in "$shared/make_init.in" -log none > make_init.out
cat > make_dense.in <<LMP
variable NSTEPS index 0
include  $shared/bench_granhooke.in
write_data dense.data nocoeff
LMP
lmp -in make_dense.in -log make_dense.log > /dev/null

# The benchmark's law, taken from its scene so that the two cannot drift apart.
contact="$(awk '/^\[contact\]/ {on = 1; print; next} /^\[/ {on = 0} on && NF' "$root/data/scenes/lammps-bench.toml")"
integration="$(awk '/^\[integration\]/ {on = 1; print; next} /^\[/ {on = 0} on && NF && !/^#/' "$root/data/scenes/lammps-bench.toml")"
grep -q "^kt_over_k" <<< "$contact"
lammps_warm_up="$( [ "$warm_up" -gt 0 ] && echo "run             $warm_up" || true)"
for n in "${copies[@]}"; do
  cat > "mm_$n.toml" <<TOML
[particles]
from = "$work/dense.data"
density = 2000.0
replicate = $n

$contact

$integration

$(scan_scene_tail "$warm_up" "$steps" "energy_budget = false")
TOML
  # bench_granhooke.in's settings and law, from the unit state replicated
  cat > "lmp_$n.in" <<LMP
units           lj
atom_style      sphere
atom_modify     map array sort 1000 2.0
dimension       3
boundary        p p p
comm_modify     vel yes
newton          off
read_data       dense.data
replicate       $n $n $n
velocity        all set 0.0 0.0 0.0
set             group all omega 0.0 0.0 0.0
neighbor        0.3 bin
neigh_modify    delay 0 every 1 check yes
pair_style      gran/hooke/history 150000 42990 0.6 0.12 0.5 1
pair_coeff      * *
fix             int all nve/sphere
fix             bg all viscous 150
timestep        0.0037
thermo          $steps
thermo_style    custom step atoms ke press vol
fix             comp all deform 1 x trate -3.8e-5 y trate -3.8e-5 z trate -3.8e-5 remap x
$lammps_warm_up
run             $steps
LMP
done
for r in $(seq "$rounds"); do
  for n in "${copies[@]}"; do
    /usr/bin/time -f "%M" -o "lmp_rss_${n}_$r" taskset -c "$cpu" lmp -in "lmp_$n.in" -log "lmp_${n}_$r.log" > /dev/null
    OMP_NUM_THREADS=1 /usr/bin/time -f "%M" -o "mm_rss_${n}_$r" taskset -c "$cpu" "$build/micromacro" run "mm_$n.toml" \
      --threads 1 --out "mm_o_$n" --overwrite > "mm_${n}_$r.log" 2>&1
    if [ "$two" = 1 ]; then
      mpirun --allow-run-as-root -np 2 lmp -in "lmp_$n.in" -log "lmp2_${n}_$r.log" > "mpirun_${n}_$r.out" 2>&1 ||
        { cat "mpirun_${n}_$r.out" >&2; exit 1; }
      OMP_NUM_THREADS=2 "$build/micromacro" run "mm_$n.toml" --threads 2 --out "mm2_o_$n" --overwrite > "mm2_${n}_$r.log" 2>&1
    fi
  done
done

/usr/bin/python3 - "$here" "$work" "$rounds" "${copies[@]}" <<'PY'
import csv, os, re, statistics, sys
sys.path.insert(0, sys.argv[1])
from run_log import timed_phase_seconds
work, rounds, copies = sys.argv[2], int(sys.argv[3]), sys.argv[4:]
def lammps(path):
    text = open(path).read()
    m = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", text)[-1]
    rows = [l.split() for l in text.splitlines()]
    def numbers(f):
        try: return [float(x) for x in f]
        except ValueError: return None
    table = [numbers(f) for f in rows if len(f) == 5 and f[0].isdigit()]
    press = [t[3] for t in table if t and t[0] > 0]  # thermo: step atoms ke press vol
    return float(m[0]), int(m[1]), int(m[2]), press[-1]  # of the last run: the timed one
def ours(path):  # the timed phase, without the checkpoint at its end: LAMMPS's loop time writes nothing
    return timed_phase_seconds(open(path).read())
print(f"{'N':>8} {'steps':>6} {'LAMMPS ns':>10} {'ours ns':>8} {'ratio':>6}  per round{'':10} "
      f"{'p LAMMPS':>10} {'p ours':>10} {'RSS B/particle L / ours':>24}")
base_l = base_m = None
for n in copies:
    lns, mns, rl, rm = [], [], [], []
    for r in range(1, rounds + 1):
        loop, steps, atoms, p_l = lammps(f"{work}/lmp_{n}_{r}.log")
        seconds, s2 = ours(f"{work}/mm_{n}_{r}.log")
        assert s2 == steps, (s2, steps)
        lns.append(loop / (atoms * steps) * 1e9)
        mns.append(seconds / (atoms * steps) * 1e9)
        rl.append(int(open(f"{work}/lmp_rss_{n}_{r}").read().split()[-1]) * 1024 / atoms)
        rm.append(int(open(f"{work}/mm_rss_{n}_{r}").read().split()[-1]) * 1024 / atoms)
    p_m = float(list(csv.DictReader(open(f"{work}/mm_o_{n}/observables.csv")))[-1]["p"])
    L, M = statistics.median(lns), statistics.median(mns)
    base_l, base_m = base_l or L, base_m or M
    print(f"{atoms:>8} {steps:>6} {L:10.1f} {M:8.1f} {L / M:6.2f}  "
          f"{', '.join(f'{a / b:.2f}' for a, b in zip(lns, mns)):18} {p_l:10.4g} {p_m:10.4g} "
          f"{max(rl):12.0f} / {max(rm):.0f}   growth LAMMPS x{L / base_l:.2f}, ours x{M / base_m:.2f}")
if os.path.exists(f"{work}/lmp2_{copies[0]}_1.log"):
    print(f"\ntwo cores: what the second core gives each program (medians, its 1-core run / its 2-core run)")
    print(f"{'N':>8} {'LAMMPS 2 ranks':>15} {'micromacro 2 threads':>21} {'2 cores: LAMMPS / micromacro':>29}")
    for n in copies:
        l1 = statistics.median(lammps(f"{work}/lmp_{n}_{r}.log")[0] for r in range(1, rounds + 1))
        l2 = statistics.median(lammps(f"{work}/lmp2_{n}_{r}.log")[0] for r in range(1, rounds + 1))
        m1 = statistics.median(ours(f"{work}/mm_{n}_{r}.log")[0] for r in range(1, rounds + 1))
        m2 = statistics.median(ours(f"{work}/mm2_{n}_{r}.log")[0] for r in range(1, rounds + 1))
        atoms = lammps(f"{work}/lmp_{n}_1.log")[2]
        print(f"{atoms:>8} {l1 / l2:14.2f}x {m1 / m2:20.2f}x {l2 / m2:28.2f}x")
PY
echo "work folder: $work"
