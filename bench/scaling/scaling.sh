#!/usr/bin/env bash
# Particle-steps/s against particle count on one core: G3's scene (G1's material, plate, motion and
# fill height) on decks of a x G1's area with a x G1's inventory (1310 a spheres), a = 1 4 16 64,
# settle 0.1 s and 0.05 s vibrated (random sequential addition from G1's fill height: every size sees
# the same bed history per unit area, the bed still landing when the vibration starts). Runs
# gauge_bench on each and prints the particle-steps/s of the vibrated phase (per CPU second, and per
# wall second: the figure for THREADS > 1) with the load.
# Usage: bench/scaling/scaling.sh [GAUGE_BENCH=build/bench/gauge_bench] [THREADS=1] [FACTORS="1 4 16 64"]
set -euo pipefail
BIN=${1:-build/bench/gauge_bench}
THREADS=${2:-1}
FACTORS=${3:-"1 4 16 64"}
HERE=$(cd "$(dirname "$0")" && pwd)
TEMPLATE="$HERE/../../jobs/documents/gauge_scenes/g3.json"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
echo "# $(date -u +%Y-%m-%dT%H:%MZ)  $(nproc) CPUs  threads $THREADS"
echo "factor spheres deck_m vibrate_s load1 vibrate_cpu_s particle_steps particle_steps_per_s vibrate_wall_s particle_steps_per_wall_s"
for a in $FACTORS; do
  side=$(awk -v a="$a" 'BEGIN { printf "%.6g", 0.06 * sqrt(a) }')
  vib=0.05
  sed -e "s/\"count\": 15248/\"count\": $((953 * a))/; s/\"count\": 4512/\"count\": $((282 * a))/" \
      -e "s/\"count\": 1200/\"count\": $((75 * a))/" \
      -e "s/\"length_m\": 0.24, \"width_m\": 0.24/\"length_m\": $side, \"width_m\": $side/" \
      -e "s/\"settle_time_s\": 0.3/\"settle_time_s\": 0.1/; s/\"simulated_time_s\": 0.5/\"simulated_time_s\": $vib/" \
      "$TEMPLATE" > "$WORK/scene_$a.json"
  load=$(cut -d' ' -f1 /proc/loadavg)
  line=$("$BIN" "$WORK/scene_$a.json" "$THREADS")
  cpu=$(sed -E 's/.* vibrate_cpu_s ([^ ]+) .*/\1/' <<<"$line")
  ps=$(sed -E 's/.* particle_steps ([^ ]+) .*/\1/' <<<"$line")
  rate=$(sed -E 's/.* particle_steps_per_cpu_s ([^ ]+) .*/\1/' <<<"$line")
  wall=$(sed -E 's/.* vibrate_wall_s ([^ ]+) .*/\1/' <<<"$line")
  wall_rate=$(sed -E 's/.* particle_steps_per_wall_s ([^ ]+) .*/\1/' <<<"$line")
  echo "$a $((1310 * a)) $side $vib $load $cpu $ps $rate $wall $wall_rate"
done
