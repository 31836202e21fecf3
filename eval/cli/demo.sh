#!/usr/bin/env bash
# make demo: the paper's experiments reproduced side by side in one command (`vinav experiment paper --quick`):
# prints the control-point tables (the paper's Tables 6, 8, 10 form) and where the report is.
set -euo pipefail
BUILD=${1:-build}
DATA=${2:-../shared/data}
VINAV="$BUILD/vinav"
OUT=${DEMO_OUT:-$BUILD/demo/experiment}
JOBS=${DEMO_JOBS:-2}
if [ ! -d "$DATA/tum_fr1_xyz" ] || [ ! -d "$DATA/paper_tables" ]; then
  echo "make demo: the real data folder $DATA is missing (set SHARED_DATA=...); nothing to show." >&2
  exit 1
fi
echo "== vinav experiment paper --quick: the paper's Tables 1-10 beside vinav's (simulated paths, real fr1_xyz)"
start=$(date +%s)
"$VINAV" experiment paper --quick --jobs "$JOBS" --data "$DATA" --out "$OUT"
echo "(wall time $(( $(date +%s) - start )) s; figures in $OUT/figures, data behind every table in $OUT/tables and $OUT/jobs)"
