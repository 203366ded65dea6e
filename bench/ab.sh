#!/usr/bin/env bash
# Interleaved A/B of cgdem binaries (e.g. the build before and after a change):
# each round runs `cgdem bench` once with every binary, in turn, pinned to the
# same cores, and the speed ratios are taken within a round (this machine's
# speed drifts over minutes, so runs minutes apart are not comparable).
# Prints every run, then per binary the median ns per particle-step and the
# median (min-max) over the rounds of its speed relative to the first binary.
#
# Usage: bench/ab.sh [-r ROUNDS] [-s STEPS] [-t THREADS] [-c CPUS] [-d SAMPLE_DIR]
#                    BIN_A BIN_B ... [-- --set KEY=VALUE ...]
#   defaults: 5 rounds, 2000 steps, 1 thread on CPU 1, the default sample
#   e.g. cp build/cgdem /tmp/before; (change, rebuild); bench/ab.sh /tmp/before build/cgdem
set -euo pipefail
rounds=5 steps=2000 threads=1 cpus=1 sample=
while getopts "r:s:t:c:d:" o; do
  case $o in
    r) rounds=$OPTARG ;;
    s) steps=$OPTARG ;;
    t) threads=$OPTARG ;;
    c) cpus=$OPTARG ;;
    d) sample=$OPTARG ;;
    *) sed -n '2,13p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
bins=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do bins+=("$1"); shift; done
[ $# -gt 0 ] && shift
sets=("$@")
[ ${#bins[@]} -ge 1 ] || { sed -n '2,13p' "$0"; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ -z "$sample" ]; then
  sample=$work/sample
  "${bins[0]}" pack "${sets[@]}" --out "$sample" >/dev/null 2>&1
fi
for r in $(seq "$rounds"); do
  for b in "${bins[@]}"; do
    v=$(taskset -c "$cpus" "$b" bench "${sets[@]}" --sample "$sample" --threads "$threads" \
          --steps "$steps" --warmup 20 --repeat 1 2>/dev/null | awk '/^ns_per_particle_step/ {print $2}')
    printf "%s\t%s\t%s\n" "$r" "$b" "$v" | tee -a "$work/log"
  done
done
/usr/bin/python3 - "$work/log" <<'PY'
import collections, statistics, sys
runs = collections.OrderedDict()
by_round = collections.defaultdict(dict)
for line in open(sys.argv[1]):
    r, b, v = line.rstrip("\n").split("\t")
    runs.setdefault(b, []).append(float(v))
    by_round[r][b] = float(v)
base = next(iter(runs))
for b, v in runs.items():
    ratio = [by_round[r][base] / by_round[r][b] for r in by_round if b in by_round[r]]
    print(f"{b}: median {statistics.median(v):.2f} ns per particle-step; speed / {base}: "
          f"{statistics.median(ratio):.3f} ({min(ratio):.3f}-{max(ratio):.3f})")
PY
