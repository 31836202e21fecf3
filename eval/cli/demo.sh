#!/usr/bin/env bash
# make demo: the most complete job vinav does today, end to end on the real data in ../shared/data.
set -euo pipefail
BUILD=${1:-build}
DATA=${2:-../shared/data}
VINAV="$BUILD/vinav"
OUT=${DEMO_OUT:-$BUILD/demo}
mkdir -p "$OUT"
if [ ! -d "$DATA/tum_fr1_xyz" ]; then
  echo "make demo: the real data folder $DATA is missing (set SHARED_DATA=...); nothing to show." >&2
  exit 1
fi
step() { printf '\n== %s\n' "$*"; }

step "1/6 vinav eval: TUM's RGBD-SLAM estimate on fr1_xyz, TUM-exact ATE and RPE (1 s)"
"$VINAV" eval --gt "$DATA/trajectory_reference/freiburg1_xyz-groundtruth.txt" \
  --est "$DATA/trajectory_reference/freiburg1_xyz-rgbdslam.txt" --delta 1 --delta-unit s

step "2/6 vinav match: vinav's default features vs the paper's preset on a real pair (fr1_xyz k -> k+5)"
RGB=($(ls "$DATA/tum_fr1_xyz/rgb" | head -6))
"$VINAV" match "$DATA/tum_fr1_xyz/rgb/${RGB[0]}" "$DATA/tum_fr1_xyz/rgb/${RGB[5]}" --method default --out "$OUT/match_default.png"
"$VINAV" match "$DATA/tum_fr1_xyz/rgb/${RGB[0]}" "$DATA/tum_fr1_xyz/rgb/${RGB[5]}" --method paper --out "$OUT/match_paper.png"

step "3/6 vinav run: visual odometry on the 300 real fr1_xyz frames (ATE/RPE against mocap)"
"$VINAV" run --dataset "$DATA/tum_fr1_xyz" --camera config/cameras/tum_fr1.yaml --out "$OUT/fr1_xyz_vo"

step "4/6 vinav run: real EuRoC V1_01 IMU (200 Hz) fused with 1 Hz pose fixes by the EKF"
"$VINAV" run --imu "$DATA/euroc_v1_01_easy/imu0.csv" --poses "$DATA/euroc_v1_01_easy/fixes/fixes_1hz_seed1.tum" \
  --init-state "$DATA/euroc_v1_01_easy/state_20hz.csv" --config config/pipelines/euroc_v1_01.yaml --out "$OUT/euroc_fusion"
echo "fused 200 Hz trajectory vs EuRoC's groundtruth pose (a cross-check; the reference is state_20hz, see the data README):"
"$VINAV" eval --gt "$DATA/euroc_v1_01_easy/groundtruth.tum" --est "$OUT/euroc_fusion/fused.tum" --align se3

step "5/6 vinav simulate world + run: a synthetic room on the paper's ellipse (1 Hz camera), VO fused with its IMU"
"$VINAV" simulate world --scenario ellipse --seed 1 --quiet --out "$OUT/sim_ellipse"
cat > "$OUT/sim_ellipse/pipeline.yaml" <<YAML
camera: $PWD/config/cameras/tum_fr1.yaml
imu: $PWD/config/imus/xsens_mti.yaml
calibration: $(cd "$OUT/sim_ellipse" && pwd)/calibration.yaml
YAML
"$VINAV" run --dataset "$OUT/sim_ellipse" --config "$OUT/sim_ellipse/pipeline.yaml" --imu "$OUT/sim_ellipse/imu.csv" \
  --imu-config config/imus/xsens_mti.yaml --out "$OUT/sim_ellipse_run"
"$VINAV" eval --gt "$OUT/sim_ellipse/groundtruth.txt" --est "$OUT/sim_ellipse_run/fused_frames.tum"

step "6/6 vinav simulate slam: 2-D EKF-SLAM vs AFEKF-SLAM, 50 Monte-Carlo runs each (paper section 8.2)"
"$VINAV" simulate slam --filter ekf --runs 50 --seed 1 --known-association --quiet --out "$OUT/slam_ekf"
"$VINAV" simulate slam --filter afekf --fade vehicle-block --runs 50 --seed 1 --known-association --quiet --out "$OUT/slam_afekf"

printf '\nAll outputs are in %s (run folders, match PNGs, SLAM plots).\n' "$OUT"
