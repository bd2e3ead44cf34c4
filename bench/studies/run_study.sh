#!/usr/bin/env bash
# Speed-versus-accuracy studies as ordinary sweeps, run through the queue, analysed with
# `sievebench study` and charted with `sievebench chart`.
#   g1         G1 (random sequential addition, seeds 1..2), 1.5 s vibrated:
#              integrator x dt/t_c in {0.025, 0.05, 0.1, 0.2}; reference = velocity Verlet at t_c/40.
#   stability  the 170-sphere example scene, 0.5 s vibrated, allow_unsafe_time_step:
#              integrator x dt/t_c in {0.05, 0.1, 0.2, 0.5, 1, 1.5}, seeds 1..2.
# Usage: bench/studies/run_study.sh g1|stability [path/to/sievebench] [outdir] [jobs=2]
set -euo pipefail
KIND=${1:?g1 or stability}
BIN=$(readlink -f "${2:-build/cli/sievebench}")
OUT=$(mkdir -p "${3:-study-$KIND}" && readlink -f "${3:-study-$KIND}")
J=${4:-2}
HERE=$(cd "$(dirname "$0")" && pwd)
cd "$OUT"
case "$KIND" in
  g1) "$BIN" scene --check "$HERE/../../jobs/documents/gauge_scenes/g1.json" > base.json ;;
  stability) "$BIN" scene --example > base.json ;;
  *) echo "unknown study $KIND" >&2; exit 2 ;;
esac
python3 - "$KIND" <<'PY'
import json, sys
kind = sys.argv[1]
base = json.load(open("base.json"))
integrators = ["velocity_verlet", "verlet_corrected", "symplectic_euler", "forward_euler", "gear5"]
if kind == "g1":
    base["particles"]["packing"] = {"type": "random", "z_min_m": 0.5e-3, "z_max_m": 0.04, "min_gap_m": 0.05e-3}
    base["run"]["simulated_time_s"] = 1.5
    base["run"]["time_step"] = {"fraction_of_contact_time": 0.05}
    fractions = [0.025, 0.05, 0.1, 0.2]
    integrators = ["velocity_verlet", "verlet_corrected", "symplectic_euler", "gear5"]
else:
    base["run"]["simulated_time_s"] = 0.5
    base["run"]["allow_unsafe_time_step"] = True
    fractions = [0.05, 0.1, 0.2, 0.5, 1.0, 1.5]
sweep = {"name": f"{kind}-accuracy", "base": base, "replicates": 2, "fit_models": ["first_order"],
         "axes": [{"path": "/run/integrator", "values": integrators},
                  {"path": "/run/time_step/fraction_of_contact_time", "values": fractions}]}
json.dump(sweep, open("sweep.json", "w"), indent=1)
PY
"$BIN" submit sweep.json --db study.db
/usr/bin/time -f "work: %e s wall, %U s user" "$BIN" work --db study.db -j "$J" --quiet
# Reference: velocity Verlet (the default scheme) at the smallest dt/t_c of the study.
case "$KIND" in g1) REF=0.025 ;; *) REF=0.05 ;; esac
REFS=(--reference integrator=velocity_verlet --reference "fraction_of_contact_time=$REF")
TOL=${TOL:-0.02}
"$BIN" study "$KIND-accuracy" --db study.db --tolerance "$TOL" "${REFS[@]}" | tee study.txt
"$BIN" study "$KIND-accuracy" --db study.db --tolerance "$TOL" "${REFS[@]}" --format csv > study.csv
"$BIN" chart pareto --sweep "$KIND-accuracy" --db study.db --tolerance "$TOL" "${REFS[@]}" --out charts || true
"$BIN" chart stability --sweep "$KIND-accuracy" --db study.db --tolerance "$TOL" "${REFS[@]}" --out charts || true
echo "results in $OUT"
