#!/usr/bin/env bash
# Cost per member sphere of G2 against the cost per sphere of G1 (target: <= 1.5x),
# measured side by side: g1_bench and g2_bench alternated N times over the first T seconds of
# vibration (full beds), CPU time of the vibrated phase from each bench's "vibrate:" line.
#   ratio = (G2 CPU s / G2 member-sphere-steps) / (G1 CPU s / G1 particle-steps)
# Prints every pair, the median of the pair ratios and the ratio of the fastest runs of each (the
# machine is shared and noisy; interference only ever adds time, so the minima are the least
# disturbed readings, the median says how typical they are).
# Usage: bench/clumps/cost_per_sphere.sh [build dir=build] [N=5] [T=0.5]
set -euo pipefail
BUILD=${1:-build}
N=${2:-5}
T=${3:-0.5}
G1="$BUILD/bench/g1_bench"
G2="$BUILD/bench/g2_bench"
for b in "$G1" "$G2"; do
  [ -x "$b" ] || { echo "missing $b (cmake --build $BUILD --target g1_bench g2_bench)" >&2; exit 2; }
done
echo "# $(date -u +%Y-%m-%dT%H:%MZ)  $(nproc) CPUs  load $(cut -d' ' -f1-3 /proc/loadavg)  T=$T s  N=$N"
echo "pair g1_cpu_s g1_particle_steps g2_cpu_s g2_sphere_steps g1_ns_per_sphere g2_ns_per_sphere ratio"
ratios=()
g1_ns=()
g2_ns=()
for i in $(seq 1 "$N"); do
  l1=$("$G1" "$T" | grep '^vibrate:')
  l2=$("$G2" "$T" | grep '^vibrate:')
  # vibrate: wall W s  cpu C s  (P particle-steps, ... [; S sphere-steps, ...])
  c1=$(awk '{print $6}' <<<"$l1"); p1=$(awk '{gsub(/\(/, "", $8); print $8}' <<<"$l1")
  c2=$(awk '{print $6}' <<<"$l2"); s2=$(awk '{print $12}' <<<"$l2")
  r=$(awk -v c1="$c1" -v p1="$p1" -v c2="$c2" -v s2="$s2" \
      'BEGIN { a = c1 / p1 * 1e9; b = c2 / s2 * 1e9; printf "%.2f %.2f %.3f", a, b, b / a }')
  echo "$i $c1 $p1 $c2 $s2 $r"
  ratios+=("$(awk '{print $3}' <<<"$r")")
  g1_ns+=("$(awk '{print $1}' <<<"$r")")
  g2_ns+=("$(awk '{print $2}' <<<"$r")")
done
printf '%s\n' "${ratios[@]}" | sort -g | awk '{ v[NR] = $1 } END {
  m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
  printf "median ratio %.3f  (min %.3f, max %.3f over %d pairs)\n", m, v[1], v[NR], NR }'
a=$(printf '%s\n' "${g1_ns[@]}" | sort -g | head -1)
b=$(printf '%s\n' "${g2_ns[@]}" | sort -g | head -1)
awk -v a="$a" -v b="$b" 'BEGIN { printf "fastest runs: G1 %.2f ns per sphere-step, G2 %.2f ns per member-sphere-step, ratio %.3f\n", a, b, b / a }'
