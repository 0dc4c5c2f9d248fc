#!/usr/bin/env bash
# compare_builds.sh ROUNDS FILTER BENCH_BINARY... : bench_force_loop of several builds, alternated
# round by round and pinned to CPU 1 (host noise moves whole minutes by 10-30 %: alternating puts
# every build in every spell), then the median and minimum ns per particle-step per case.
# Example: tests/benchmarks/compare_builds.sh 3 'BM_Step/N:(5000|200000)/friction:1/plastic:1/sorted:1' \
#            /tmp/old/bench_force_loop build/tests/benchmarks/bench_force_loop
# MIN_TIME (seconds per case, default 1) sets --benchmark_min_time; CPU (default 1) the CPU it pins
# to (the two vCPUs here differ in speed by up to 1.4 x, and which one is slower changes).
set -euo pipefail
[ $# -ge 3 ] || { sed -n 2,7p "$0"; exit 2; }
rounds=$1 filter=$2
shift 2
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for _ in $(seq "$rounds"); do
  for b in "$@"; do
    taskset -c "${CPU:-1}" "$b" --benchmark_filter="$filter" --benchmark_min_time="${MIN_TIME:-1}" 2>/dev/null |
      awk -v b="$b" '/^BM_/ {for (i = 1; i <= NF; i++) if ($i ~ /^per_particle_step=/) {split($i, a, "="); sub("ns", "", a[2]); print b, $1, a[2]}}' >> "$out"
  done
done
python3 - "$out" <<'PY'
import collections, statistics, sys
d = collections.defaultdict(list)
for line in open(sys.argv[1]):
    b, case, v = line.split()
    d[(case, b)].append(float(v))
for (case, b), v in sorted(d.items()):
    print(f"{case:55s} {b:40s} median {statistics.median(v):7.1f} min {min(v):7.1f} ns ({len(v)} runs)")
PY
