#!/usr/bin/env bash
# Runs cgdem bench (1 and 2 threads) and the peer engines of ../shared/peers in
# the same session, and prints particle-steps/s and the ratios (medians).
# Usage: bench/compare_peers.sh [REPEATS]   (needs ../shared/peers/setup.sh run once)
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=${1:-3}
peers=$(mktemp -d)/peers
cp -r ../shared/peers "$peers"
chmod -R u+w "$peers"
( cd "$peers" && ./bench.py pack >/dev/null )
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
sample=$(mktemp -d)/sample
./build/cgdem pack --out "$sample" >/dev/null 2>&1
declare -A rate
for t in 1 2; do
  rate[cgdem-$t]=$(for r in $(seq "$repeats"); do
    ./build/cgdem bench --sample "$sample" --threads "$t" --steps 2000 --repeat 1 | awk '/^particle_steps_per_second/ {print $2}'
  done | median)
done
for cfg in lammps-1rank lammps-2rank liggghts-1rank; do
  ( cd "$peers" && ./bench.py "$cfg" --repeat "$repeats" >/dev/null 2>&1 ) || true
  rate[$cfg]=$(/usr/bin/python3 -c "import json,sys; d=json.load(open('$peers/results/$cfg.json')); print(d['median']['particle_steps_per_s'])" 2>/dev/null || echo "")
done
printf "%-16s %s\n" config particle_steps_per_second
for k in cgdem-1 cgdem-2 lammps-1rank lammps-2rank liggghts-1rank; do printf "%-16s %s\n" "$k" "${rate[$k]}"; done
/usr/bin/python3 - "${rate[cgdem-1]}" "${rate[cgdem-2]}" "${rate[lammps-1rank]:-0}" <<'PY'
import sys
c1, c2, l1 = (float(x or 0) for x in sys.argv[1:4])
print(f"cgdem 2 threads / 1 thread: {c2 / c1:.2f}")
if l1: print(f"cgdem 1 thread / lammps 1 rank: {c1 / l1:.2f}")
PY
