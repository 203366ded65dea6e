#!/usr/bin/env bash
# How well cgdem uses the two cores, measured against what the machine gives
# two independent processes. Each round runs, on the default sample:
#   1t@core0, 1t@core1   one thread alone on each core (taskset)
#   pair                 two one-thread runs at once, one per core (the
#                        machine's ceiling for two cores: no shared work)
#   2t                   one run on two threads
# and prints, per round, 2t / mean(1t) (the speed-up) and 2t / pair (the
# parallel efficiency against the ceiling); then the medians over the rounds.
# Ratios are taken within a round, since this machine's speed drifts.
#
# Usage: bench/threads.sh [ROUNDS] [STEPS] [--set KEY=VALUE ...]
#        (default 5 rounds of 3000 steps on the default sample; the --set
#        options go to pack and bench, e.g. a larger cylinder)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}
steps=${2:-3000}
shift 2 || shift $#
sets=("$@")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cgdem=${CGDEM:-./build/cgdem}  # CGDEM=/path/to/cgdem: another build
"$cgdem" pack "${sets[@]}" --out "$work/sample" >/dev/null 2>&1
rate() {  # threads, then the command prefix
  local t=$1
  shift
  "$@" "$cgdem" bench "${sets[@]}" --sample "$work/sample" --threads "$t" \
    --steps "$steps" --warmup 500 --repeat 1 | awk '/^particle_steps_per_second/ {print $2}'
}
printf "%-6s %-11s %-11s %-11s %-11s %-9s %s\n" round 1t@core0 1t@core1 pair 2t speedup efficiency
for r in $(seq "$rounds"); do
  a=$(rate 1 taskset -c 0)
  b=$(rate 1 taskset -c 1)
  rate 1 taskset -c 0 >"$work/p0" &
  rate 1 taskset -c 1 >"$work/p1"
  wait
  pair=$(awk '{s += $1} END {print s}' "$work/p0" "$work/p1")
  two=$(rate 2 env)
  /usr/bin/python3 -c "
a, b, p, t = $a, $b, $pair, $two
print(f'{$r:<6d} {a:<11.4g} {b:<11.4g} {p:<11.4g} {t:<11.4g} {2 * t / (a + b):<9.3f} {t / p:.3f}')"
done | tee "$work/rounds"
/usr/bin/python3 - "$work/rounds" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1])]
col = lambda c: statistics.median(r[c] for r in rows)
print(f"median over {len(rows)} rounds: 2 threads / 1 thread {col(5):.3f}; "
      f"2 threads / two independent one-thread runs {col(6):.3f}; "
      f"two independent runs / one alone {statistics.median(2 * r[3] / (r[1] + r[2]) for r in rows):.3f}")
PY
