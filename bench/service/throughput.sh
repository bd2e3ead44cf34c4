#!/usr/bin/env bash
# Throughput of `sievebench work -j 2` vs `-j 1` on a CPU-bound sweep (target ratio >= 1.9 on 2 cores).
# Jobs: the test double solver's fixed-size CPU work (fake:work=N, N x 10^6 dependent FP iterations,
# ~0.4 s each on the reference VM) so that the measurement is independent of the DEM solver's
# state; pass SOLVER=dem to use the real solver on the example scene instead.
# Usage: bench/service/throughput.sh [path/to/sievebench] [n_jobs=16] [work=400]
set -euo pipefail
BIN=${1:-build/cli/sievebench}
BIN=$(readlink -f "$BIN")
N=${2:-16}
WORK=${3:-400}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
cd "$TMP"
NAME="cpu fake:work=$WORK"
ENV=(SIEVEBENCH_TEST_FAKE_SOLVER=1)
if [ "${SOLVER:-fake}" = dem ]; then NAME="example"; ENV=(); fi
"$BIN" scene --example > base.json
python3 - "$N" "$NAME" <<'PY'
import json, sys
base = json.load(open("base.json"))
base["name"] = sys.argv[2]
json.dump({"name": "throughput", "base": base, "replicates": int(sys.argv[1])},
          open("sweep.json", "w"))
PY
rate() {
  rm -f t.db*
  "$BIN" submit sweep.json --db t.db > /dev/null
  local t0 t1
  t0=$(date +%s.%N)
  env "${ENV[@]}" "$BIN" work --db t.db -j "$1" --quiet > /dev/null
  t1=$(date +%s.%N)
  python3 -c "print(f'{$N / ($t1 - $t0):.4f}')"
}
R1=$(rate 1)
R2=$(rate 2)
python3 -c "print(f'jobs/s: -j 1 {$R1}, -j 2 {$R2}; ratio {$R2 / $R1:.3f} ($N jobs, nproc $(nproc))')"
