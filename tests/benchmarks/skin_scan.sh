#!/usr/bin/env bash
# The Verlet skin against cost: runs one scene at several skins, alternated round by round (the
# machines are noisy: compare within a round), and prints each skin's median wall time, its
# neighbour builds and its last pressure (the skin changes results only by round-off: the list's
# contacts, and their order, are the same; the spatial sort, done at rebuilds, renumbers).
# Usage: tests/benchmarks/skin_scan.sh SCENE [ROUNDS] [SKINS...]   (BUILD_DIR env: default build/)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"; root="$(cd "$here/../.." && pwd)"
build="$(cd "${BUILD_DIR:-$root/build}" && pwd)"
scene="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"; rounds="${2:-3}"; shift $(( $# >= 2 ? 2 : 1 ))
skins=("$@"); [ ${#skins[@]} -gt 0 ] || skins=(0.1 0.15 0.2 0.3)
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
for s in "${skins[@]}"; do
  # same folder as the scene, so that its relative paths (particles.from) still hold
  copy="$(dirname "$scene")/.skin_scan_$s.toml"
  # the scene's own candidate_skin goes too: each skin gets the default candidates, skin + 0.4
  awk -v s="$s" '/^(candidate_)?skin *=/ {next} {print} /^\[integration\]/ {print "skin = " s}' "$scene" > "$copy"
done
trap 'rm -rf "$work"; for s in "${skins[@]}"; do rm -f "$(dirname "$scene")/.skin_scan_$s.toml"; done' EXIT
for r in $(seq "$rounds"); do
  for s in "${skins[@]}"; do
    /usr/bin/time -f "%e" -o "$work/t_${s}_$r" "$build/micromacro" run "$(dirname "$scene")/.skin_scan_$s.toml" \
      --threads 1 --out "$work/o_$s" --overwrite > "$work/log_${s}_$r" 2>&1
  done
done
/usr/bin/python3 - "$work" "$rounds" "${skins[@]}" <<'PY'
import csv, re, statistics, sys
work, rounds, skins = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
print(f"skin  median wall time (s, {rounds} rounds)  neighbour builds  last p")
for s in skins:
    times = [float(open(f"{work}/t_{s}_{r}").read()) for r in range(1, rounds + 1)]
    log = open(f"{work}/log_{s}_1").read()
    builds = re.search(r"(\d+) neighbour builds", log)
    rows = list(csv.DictReader(open(f"{work}/o_{s}/observables.csv")))
    print(f"{s:5} {statistics.median(times):8.2f}  ({', '.join(f'{t:.2f}' for t in times)})  "
          f"{builds.group(1) if builds else '?':>6}  {float(rows[-1]['p']):.6g}")
PY
