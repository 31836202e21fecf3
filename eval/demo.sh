#!/usr/bin/env bash
# make demo: the most complete job vinav can do right now, on the real data in ../shared/data.
set -euo pipefail
BUILD=${1:-build}
DATA=${2:-../shared/data}
VINAV="$BUILD/vinav"
OUT=${DEMO_OUT:-$BUILD/demo}
mkdir -p "$OUT"
echo "== vinav eval: RGBD-SLAM on fr1_xyz against TUM groundtruth (TUM-exact ATE / RPE)"
"$VINAV" eval --gt "$DATA/trajectory_reference/freiburg1_xyz-groundtruth.txt" \
  --est "$DATA/trajectory_reference/freiburg1_xyz-rgbdslam.txt"
