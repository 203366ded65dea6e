#!/usr/bin/env bash
# Runs cgdem bench (1 and 2 threads) and the peer engines of ../shared/peers in
# the same session, interleaved round by round (this machine is shared and its
# speed drifts: a round holds one run of each), and prints the medians over the
# rounds of particle-steps/s and the ratios.
# Usage: bench/compare_peers.sh [ROUNDS] [PEERS...]  (default 3 rounds; lammps-1rank
#        lammps-2rank liggghts-1rank). Needs the peers installed (../shared/peers/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
shift || true
peer_cfgs=("$@")
[ ${#peer_cfgs[@]} -eq 0 ] && peer_cfgs=(lammps-1rank lammps-2rank liggghts-1rank)
peers=$(mktemp -d)/peers
cp -r ../shared/peers "$peers"
chmod -R u+w "$peers"
( cd "$peers" && ./bench.py pack >/dev/null )
sample=$(mktemp -d)/sample
./build/cgdem pack --out "$sample" >/dev/null 2>&1
log=$(mktemp)
for r in $(seq "$rounds"); do
  for t in 1 2; do
    v=$(./build/cgdem bench --sample "$sample" --threads "$t" --steps 2000 --repeat 1 | awk '/^particle_steps_per_second/ {print $2}')
    echo "cgdem-$t $v" >> "$log"
  done
  for cfg in "${peer_cfgs[@]}"; do
    ( cd "$peers" && ./bench.py "$cfg" --repeat 1 >/dev/null 2>&1 ) || true
    v=$(/usr/bin/python3 -c "import json; d=json.load(open('$peers/results/$cfg.json')); print(d['median']['particle_steps_per_s'])" 2>/dev/null || echo "")
    [ -n "$v" ] && echo "$cfg $v" >> "$log"
  done
done
/usr/bin/python3 - "$log" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    k, v = line.split()
    runs.setdefault(k, []).append(float(v))
med = {k: statistics.median(v) for k, v in runs.items()}
print(f"{'config':16s} {'median':>12s}  runs")
for k, v in runs.items():
    print(f"{k:16s} {med[k]:12.4g}  " + " ".join(f"{x:.3g}" for x in v))
print(f"cgdem 2 threads / 1 thread: {med['cgdem-2'] / med['cgdem-1']:.2f}")
peers1 = {k: m for k, m in med.items() if k.endswith('1rank')}
if peers1:
    best = max(peers1, key=peers1.get)
    print(f"cgdem 1 thread / fastest 1-core peer ({best}): {med['cgdem-1'] / peers1[best]:.2f}")
PY
