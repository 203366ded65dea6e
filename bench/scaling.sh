#!/usr/bin/env bash
# Cost per particle-step as N grows: cgdem bench on cylinders of the default
# aspect ratio (phi = 0.58) scaled to about 1e4, 1e5 and 1e6 particles.
# Usage: bench/scaling.sh [THREADS] [SIZES...] [-- --set KEY=VALUE ...]
#        e.g. bench/scaling.sh 1 1e4 1e5 1e6 -- --set run.particle_order='"slabs"'
#        CGDEM=/path/to/cgdem bench/scaling.sh ...   (another build; default build/cgdem)
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${1:-1}
shift || true
sizes=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do sizes+=("$1"); shift; done
[ $# -gt 0 ] && shift
sets=("$@")
[ ${#sizes[@]} -eq 0 ] && sizes=(1e4 1e5 1e6)
# pairs_per_p and ns_per_pair separate the sample from the code: a larger
# cylinder has less surface, so more pairs per particle.
printf "%-10s %-10s %-9s %-9s %-12s %-14s %-10s %-12s %-12s %s\n" target particles radius height steps \
  p_steps_per_s ns_per_ps pairs_per_p ns_per_pair bytes_per_particle
for n in "${sizes[@]}"; do
  # The default cylinder (R 10.5027, H 29.4177) holds 11,289 beads; scale R and H alike.
  read -r R H steps < <(/usr/bin/python3 -c "
n=float('$n'); f=(n/11289.0)**(1/3); print(f'{10.5027*f:.4f} {29.4177*f:.4f} {max(20, int(4e7/n))}')")
  out=$("${CGDEM:-./build/cgdem}" bench "${sets[@]}" --threads "$threads" --steps "$steps" --warmup 20 --repeat 3 \
        --set sample.radius="$R" --set sample.height="$H" 2>/dev/null)
  get() { awk -v k="$1:" '$1 == k {print $2}' <<<"$out"; }
  read -r per_p per_pair < <(/usr/bin/python3 -c "
n, k, t = $(get particles), $(get pairs_in_list), $(get ns_per_particle_step)
print(f'{k / n:.3f} {t * n / k:.2f}')")
  printf "%-10s %-10s %-9s %-9s %-12s %-14s %-10s %-12s %-12s %s\n" "$n" "$(get particles)" "$R" "$H" \
    "$steps" "$(get particle_steps_per_second)" "$(get ns_per_particle_step)" "$per_p" "$per_pair" \
    "$(get bytes_per_particle)"
done
