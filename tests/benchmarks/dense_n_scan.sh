#!/usr/bin/env bash
# Cost per particle-step against N on a dense polydisperse packing (issue 7: flat within 25 %
# from N = 1e3 to 1e6, and < 1 KB per particle at 1e6). A 1000-particle packing of the paper's
# law is squeezed to nu = 0.72 once (C ~ 6); each N is then n^3 copies of it (`[particles]
# replicate = n`): the same dense state per particle at every N, which a direct squeeze of 1e6
# particles would take hours to make. Each run steps the copies for STEPS steps at the paper's
# strain rate on one thread pinned to CPU (default 1), after WARM_UP untimed steps (default 100:
# the run's cold start is not timed, scan_scene.sh); the Ns are alternated round by round.
# Prints per N the median and minimum ns per particle-step (wall time of the steps, checkpoint
# writes taken out), contacts per particle, neighbour builds and peak RSS per particle.
# Usage: tests/benchmarks/dense_n_scan.sh [ROUNDS] [STEPS] [COPIES...]
#        (env BUILD_DIR: default build/; CPU: default 1; WARM_UP: default 100; STATE_DIR: where the packing is kept;
#        INTEGRATION: more [integration] lines for the scanned scenes, e.g.
#        INTEGRATION=$'skin = 0.1\ncandidate_skin = 0.5' for the two-level list)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"; root="$(cd "$here/../.." && pwd)"
build="$(cd "${BUILD_DIR:-$root/build}" && pwd)"
rounds="${1:-3}"; steps="${2:-1000}"; shift $(( $# >= 2 ? 2 : $# ))
copies=("$@"); [ ${#copies[@]} -gt 0 ] || copies=(1 2 3 5 10)
cpu="${CPU:-1}"; warm_up="${WARM_UP:-100}"
state="${STATE_DIR:-$root/runs/dense-1k}"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
source "$here/scan_scene.sh"

# The paper's contact law (Table 1), taken from its scene so the two cannot drift apart.
contact="$(awk '/^\[contact\]/ {on = 1; print; next} /^\[/ {on = 0} on && NF' "$root/data/scenes/paper.toml")"
grep -q "^kc_over_k" <<< "$contact"

if [ ! -f "$state/trajectory.h5" ]; then
  mkdir -p "$state"
  cat > "$state/make.toml" <<TOML
# 1000 particles of the paper's law squeezed to nu = 0.72, then relaxed: the unit of the scan.
[particles]
count = 1000
radius_min = 0.5
radius_max = 1.5
density = 2000.0
seed = 2017
initial_volume_fraction = 0.3

$contact

[integration]
dt = 0.0037

[[protocol]]
kind = "compress"
to = 0.72
duration = 400.0

[[protocol]]
kind = "relax"
duration = 40.0

[output]
observables_every = 10000
snapshots_every = 0
contacts = false
TOML
  echo "making the dense 1000-particle state in $state (about half a minute)"
  "$build/micromacro" run "$state/make.toml" --threads 1 --out "$state" --overwrite --quiet
fi

for n in "${copies[@]}"; do
  cat > "$work/n$n.toml" <<TOML
[particles]
from = "$state/trajectory.h5"
density = 2000.0
replicate = $n

$contact

[integration]
dt = 0.0037
${INTEGRATION:-}

$(scan_scene_tail "$warm_up" "$steps")
TOML
done

for r in $(seq "$rounds"); do
  for n in "${copies[@]}"; do
    /usr/bin/time -f "%M" -o "$work/rss_${n}_$r" taskset -c "$cpu" "$build/micromacro" run "$work/n$n.toml" \
      --threads 1 --out "$work/o_$n" --overwrite > "$work/log_${n}_$r" 2>&1
  done
done

/usr/bin/python3 - "$here" "$work" "$rounds" "$steps" "${copies[@]}" <<'PY'
import csv, re, statistics, sys
sys.path.insert(0, sys.argv[1])
from run_log import timed_phase_builds, timed_phase_seconds
work, rounds, steps, copies = sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5:]
print(f"{'N':>9} {'median ns':>10} {'min ns':>7}  per round{'':14} {'C':>5} {'builds':>6} {'RSS B/particle':>14}")
base = None
for n in copies:
    ns, rss = [], []
    for r in range(1, rounds + 1):
        log = open(f"{work}/log_{n}_{r}").read()
        wall, stepped = timed_phase_seconds(log)
        builds = timed_phase_builds(log)  # in the timed steps
        rss.append(int(open(f"{work}/rss_{n}_{r}").read().split()[-1]) * 1024)
        ns.append(wall)
    rows = list(csv.DictReader(open(f"{work}/o_{n}/observables.csv")))
    N = int(n) ** 3 * 1000
    per = [w / (N * stepped) * 1e9 for w in ns]
    med = statistics.median(per)
    base = base or med
    print(f"{N:>9} {med:10.1f} {min(per):7.1f}  {', '.join(f'{p:.1f}' for p in per):22} "
          f"{float(rows[-1]['c']):5.2f} {builds:>6} {max(rss) / N:14.0f}   x{med / base:.2f}")
PY
