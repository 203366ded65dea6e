#!/usr/bin/env bash
# Runs cgdem bench (1 and 2 threads) and the peer engines of ../shared/peers in
# the same session, interleaved round by round (this machine is shared and its
# speed drifts: a round holds one run of each), and prints the medians over the
# rounds of particle-steps/s and the ratios (of the medians, and round by round).
#
# The two cores of this machine need not run at the same speed (one of them
# may share its physical core with another tenant), so every one-core run is
# made on each core in turn (taskset), and the ratios are given per core.
#
# cgdem runs in both particle orders (run.particle_order: the default "morton",
# and "slabs").
#
# Every engine runs the same number of steps, the peers' default (20,000;
# STEPS=N changes cgdem's): each run then spans as much of the machine's
# drift. (With 2,000 steps, a cgdem run lasted under a second and fell into
# one phase of its core, 2.0e7 or 3.0e7 particle-steps/s, while a LAMMPS run
# of 22 s averaged over several.)
#
# Usage: bench/compare_peers.sh [ROUNDS] [PEERS...]  (default 3 rounds; lammps
#        liggghts). Needs the peers installed (../shared/peers/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
shift || true
peers=("$@")
[ ${#peers[@]} -eq 0 ] && peers=(lammps liggghts)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Every peer must run here: a peer that is not installed or fails stops the
# script (the copy's results/ starts empty, so no number from elsewhere, such
# as the results shipped with ../shared/peers, can stand in for a run).
for p in "${peers[@]}"; do
  exe=$p
  [ "$p" = lammps ] && exe=lmp
  command -v "$exe" >/dev/null || {
    echo "compare_peers.sh: $p is not installed ($exe not on PATH): run ../shared/peers/setup.sh" >&2
    exit 1
  }
done
cp -r ../shared/peers "$work/peers"
chmod -R u+w "$work/peers"
rm -rf "$work/peers/results"
mkdir "$work/peers/results"
( cd "$work/peers" && ./bench.py pack >/dev/null )
sample=$work/sample
./build/cgdem pack --out "$sample" >/dev/null 2>&1
log=$work/log
peer_rate() {  # config, then the command prefix (taskset or nothing)
  local cfg=$1
  shift
  rm -f "$work/peers/results/$cfg.json"
  ( cd "$work/peers" && "$@" ./bench.py "$cfg" --repeat 1 >"$work/$cfg.out" 2>&1 ) || true
  /usr/bin/python3 -c "import json; d=json.load(open('$work/peers/results/$cfg.json')); print(d['median']['particle_steps_per_s'])" 2>/dev/null || {
    echo "compare_peers.sh: $cfg gave no result; its output:" >&2
    cat "$work/$cfg.out" >&2
    return 1
  }
}
cgdem_rate() {  # particle order, threads, then the command prefix
  local order=$1 t=$2
  shift 2
  "$@" ./build/cgdem bench --set run.particle_order="\"$order\"" --sample "$sample" --threads "$t" \
    --steps "${STEPS:-20000}" --repeat 1 | awk '/^particle_steps_per_second/ {print $2}'
}
for r in $(seq "$rounds"); do
  # cgdem: the default (Morton) particle order, and run.particle_order = "slabs".
  for o in morton slabs; do
    name=cgdem
    [ "$o" = slabs ] && name=cgdem-slabs
    for c in 0 1; do
      echo "$name-1@core$c $(cgdem_rate $o 1 taskset -c $c)" >> "$log"
    done
    echo "$name-2 $(cgdem_rate $o 2 env)" >> "$log"
  done
  for p in "${peers[@]}"; do
    for c in 0 1; do
      v=$(peer_rate "$p-1rank" taskset -c $c)
      echo "$p-1@core$c $v" >> "$log"
    done
    if [ "$p" = lammps ]; then
      v=$(peer_rate "$p-2rank" env)
      echo "$p-2 $v" >> "$log"
    fi
  done
done
/usr/bin/python3 - "$log" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    k, *v = line.split()
    if v:
        runs.setdefault(k, []).append(float(v[0]))
med = {k: statistics.median(v) for k, v in runs.items()}
print(f"{'config':18s} {'median':>12s}  runs")
for k, v in runs.items():
    print(f"{k:18s} {med[k]:12.4g}  " + " ".join(f"{x:.3g}" for x in v))
for name in ("cgdem", "cgdem-slabs"):
    for c in (0, 1):
        mine = med.get(f"{name}-1@core{c}")
        peer = {k: m for k, m in med.items() if k.endswith(f"-1@core{c}") and not k.startswith("cgdem")}
        if mine and peer:
            best = max(peer, key=peer.get)
            print(f"core {c}: {name} 1 thread / fastest peer on one core ({best}): {mine / peer[best]:.2f}")
            # The same ratio round by round (a slow phase of one core in one
            # round moves a median of rates more than a median of ratios).
            pairs = list(zip(runs[f"{name}-1@core{c}"], runs[best]))
            rr = [a / b for a, b in pairs]
            print(f"        by round: " + " ".join(f"{x:.2f}" for x in rr) +
                  f" (median {statistics.median(rr):.2f})")
    one = [med[k] for k in (f"{name}-1@core0", f"{name}-1@core1") if k in med]
    if one and f"{name}-2" in med:
        two = med[f"{name}-2"]
        print(f"{name} 2 threads / 1 thread: {two / statistics.mean(one):.2f} (mean of the cores), "
              f"{two / max(one):.2f} (faster core); "
              f"2 threads / sum of the two cores alone: {two / sum(one):.2f}")
        if "lammps-2" in med:
            print(f"{name} 2 threads / lammps 2 ranks: {two / med['lammps-2']:.2f}")
if "lammps-2" in med:
    l1 = [med[k] for k in ("lammps-1@core0", "lammps-1@core1") if k in med]
    if l1:
        print(f"lammps 2 ranks / 1 rank: {med['lammps-2'] / statistics.mean(l1):.2f} (mean of the cores)")
PY
