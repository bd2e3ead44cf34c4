#!/usr/bin/env bash
# G1 side by side: sievebench vs LIGGGHTS-PUBLIC 3.8 (Debian package `liggghts`) on the same scene,
# the same pre-settle packing and the same contact parameters (sievebench export-liggghts).
#
# Usage: bench/liggghts/run_g1_side_by_side.sh [SIEVEBENCH_BINARY] [WORK_DIR] [SKIN_M]
#   SIEVEBENCH_BINARY  default build/cli/sievebench (this script builds nothing)
#   WORK_DIR           default ./g1_side_by_side (created; LIGGGHTS case in WORK_DIR/liggghts)
#   SKIN_M             LIGGGHTS neighbour skin, default 5e-4 m (its optimum on G1, docs/screening-models.md §6.3)
# Both codes run serially, one after the other. Prints wall times (whole run, and the vibrated 3 s:
# LIGGGHTS "Loop time" of its second run, sievebench's vibrate wall time), their ratio, and the
# remaining mass fraction per class at 0.25, 0.5, 1, 1.5, 2, 3 s beside the docs/G1.md reference band.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
bin="${1:-$repo/build/cli/sievebench}"
work="${2:-./g1_side_by_side}"
skin="${3:-5e-4}"
scene="$repo/jobs/documents/gauge_scenes/g1.json"

[[ -x "$bin" ]] || { echo "error: sievebench binary not found: $bin" >&2; exit 1; }
command -v liggghts >/dev/null || { echo "error: liggghts not installed (apt-get install liggghts)" >&2; exit 1; }
mkdir -p "$work"
work="$(cd "$work" && pwd)"

"$bin" export-liggghts "$scene" "$work/liggghts" --skin-m "$skin"

# Whole-process wall, user and system seconds of each code (bash `time`).
TIMEFORMAT="%R %U %S"
echo "== LIGGGHTS: liggghts -in in.sievebench (serial) =="
{ time (cd "$work/liggghts" && liggghts -in in.sievebench -log log.liggghts -echo none > screen.txt 2>&1); } \
  2> "$work/liggghts_time.txt"
echo "== sievebench: simulate g1.json =="
{ time "$bin" simulate "$scene" --out "$work/sievebench_residual.csv" --quiet > "$work/sievebench_summary.txt"; } \
  2> "$work/sievebench_time.txt"
echo "load average after the runs: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$work" <<'EOF'
import csv, re, sys
work = sys.argv[1]
band = {  # docs/G1.md: mean [min, max] over 4 LIGGGHTS 3.8.0 realisations (fines, near); over stays 1.000
    0.25: ((0.755, 0.731, 0.787), (0.887, 0.879, 0.901)),
    0.5: ((0.537, 0.530, 0.554), (0.762, 0.752, 0.770)),
    1.0: ((0.253, 0.237, 0.280), (0.500, 0.479, 0.528)),
    1.5: ((0.097, 0.076, 0.106), (0.287, 0.262, 0.330)),
    2.0: ((0.029, 0.021, 0.038), (0.147, 0.124, 0.177)),
    3.0: ((0.004, 0.002, 0.005), (0.051, 0.032, 0.075)),
}
classes = ("fines", "near", "over")

def rows(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    return list(csv.DictReader(lines))

def fractions(rs, key):
    m0 = {c: float(rs[0][f"{c}_mass_kg"]) for c in classes}
    out = {}
    for t in band:
        r = min(rs, key=lambda r: abs(float(r["t_s"]) - t))
        out[t] = tuple(float(r[f"{c}_mass_kg"]) / m0[c] for c in classes)
    return out

lg = fractions(rows(f"{work}/liggghts/residual_liggghts.csv"), "liggghts")
sb = fractions(rows(f"{work}/sievebench_residual.csv"), "sievebench")
loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", open(f"{work}/liggghts/log.liggghts").read())
lg_settle, lg_vib = float(loops[0][0]), float(loops[-1][0])
lg_wall, lg_user, lg_sys = map(float, open(f"{work}/liggghts_time.txt").read().split())
sb_wall, sb_user, sb_sys = map(float, open(f"{work}/sievebench_time.txt").read().split())
summ = open(f"{work}/sievebench_summary.txt").read()
m = re.search(r"vibrate ([0-9.eE+-]+) s wall / ([0-9.eE+-]+) s CPU", summ)
sb_vib, sb_vib_cpu = float(m.group(1)), float(m.group(2))
# LIGGGHTS reports wall-clock loop times only; its vibrated-phase CPU is estimated as the process
# CPU split in proportion to the two loop times.
lg_vib_cpu = (lg_user + lg_sys) * lg_vib / (lg_settle + lg_vib)
print(f"whole run (settle + vibrate), wall: LIGGGHTS {lg_wall:.1f} s, sievebench {sb_wall:.1f} s, ratio {lg_wall / sb_wall:.1f}")
print(f"whole run (settle + vibrate), CPU:  LIGGGHTS {lg_user + lg_sys:.1f} s, sievebench {sb_user + sb_sys:.1f} s, "
      f"ratio {(lg_user + lg_sys) / (sb_user + sb_sys):.1f}")
print(f"vibrated 3 s, wall:                 LIGGGHTS {lg_vib:.1f} s, sievebench {sb_vib:.1f} s, ratio {lg_vib / sb_vib:.1f}")
print(f"vibrated 3 s, CPU:                  LIGGGHTS ~{lg_vib_cpu:.1f} s, sievebench {sb_vib_cpu:.1f} s, "
      f"ratio ~{lg_vib_cpu / sb_vib_cpu:.1f}")
print()
print(f"{'t_s':>5} | {'fines LIGGGHTS':>14} {'sievebench':>10} {'band':>13} | {'near LIGGGHTS':>13} {'sievebench':>10} "
      f"{'band':>13} | {'over LIGGGHTS':>13} {'sievebench':>10}")
for t, ((fm, flo, fhi), (nm, nlo, nhi)) in band.items():
    L, S = lg[t], sb[t]
    print(f"{t:5.2f} | {L[0]:14.3f} {S[0]:10.3f} {flo:.3f}-{fhi:.3f} | {L[1]:13.3f} {S[1]:10.3f} {nlo:.3f}-{nhi:.3f} | "
          f"{L[2]:13.3f} {S[2]:10.3f}")
EOF
