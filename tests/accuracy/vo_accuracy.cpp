// VO accuracy on ../shared/data/tum_fr1_xyz (300 real Kinect frames), one program, same frames: vinav's pipelines
// (default, paper, cv::SIFT, ORB, classic SIFT frame-to-frame) and OpenCV's RgbdOdometry / RgbdICPOdometry
// (frame-to-frame, defaults). ATE RMSE (SE(3) alignment, as evaluate_ate.py) and RPE with a fixed delta of 1 s,
// median time per step and its ratio to RgbdOdometry's, and the real-time factor at 30 Hz.
// Set VINAV_VO_METHODS=default,sift,... to run a subset; the results table is also written to
// vo_accuracy_results.md in the working directory.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>
#include <sstream>

#include "test_utils.h"
#include "vinav/frontend/rgbd_images.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/tum_dataset.h"

namespace vinav {
namespace {

struct Row {
  std::string name;
  double ate_cm = 0, ate_max_cm = 0, rpe_cm = 0, rpe_deg = 0;
  int pairs = 0, rpe_pairs = 0, failures = 0, keyframes = 0;
  double median_ms = 0, wall_ms_per_frame = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void score(Row& row, const TumTrajectory& gt, const std::vector<StampedPose>& est) {
  const AteResult ate = compute_ate(gt.poses, est, AlignMode::SE3, 0.02);
  const RpeResult rpe = compute_rpe(gt.poses, est, 1.0, DeltaUnit::Seconds);
  row.ate_cm = 100 * ate.trans.rmse;
  row.ate_max_cm = 100 * ate.trans.max;
  row.pairs = ate.pairs();
  row.rpe_cm = 100 * rpe.trans.rmse;
  row.rpe_deg = rpe.rot_deg.rmse;
  row.rpe_pairs = rpe.pairs();
}

Row run_vinav(const std::string& method, const TumDataset& ds, const CameraModel& camera) {
  RunConfig o = default_run_config(method);
  o.pipeline.camera = camera;
  const VoRunResult r = run_visual_odometry_on(ds.frames, o);
  Row row;
  row.name = "vinav " + method + " (" + r.extractor_name + ")";
  std::vector<double> ms;
  for (const auto& f : r.frames) {
    ms.push_back(f.stats.ms_total);
    row.keyframes += f.stats.keyframe ? 1 : 0;
  }
  row.failures = r.failed();
  row.median_ms = median(ms);
  row.wall_ms_per_frame = 1000.0 * r.wall_s / std::max<size_t>(1, r.frames.size());
  score(row, *ds.groundtruth, r.trajectory());
  return row;
}

Row run_opencv(const std::string& name, const cv::Ptr<cv::rgbd::Odometry>& odometry, const TumDataset& ds) {
  Row row;
  row.name = name;
  std::vector<StampedPose> est;
  std::vector<double> ms;
  Pose T_w_c;
  cv::Mat prev_grey, prev_depth;
  for (const RgbdFrame& f : ds.frames) {
    cv::Mat grey;
    cv::cvtColor(load_rgb(f), grey, cv::COLOR_BGR2GRAY);
    cv::Mat depth = load_depth(f);
    if (!prev_grey.empty()) {
      cv::Mat Rt;
      const auto t0 = std::chrono::steady_clock::now();
      // src = current, dst = previous: Rt maps current-camera points into the previous camera, T_prev_cur.
      const bool ok = odometry->compute(grey, depth, cv::Mat(), prev_grey, prev_depth, cv::Mat(), Rt);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (ok && !Rt.empty()) {
        Eigen::Matrix4d T;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) T(r, c) = Rt.at<double>(r, c);
        T_w_c = T_w_c * Pose::from_matrix(T);
      } else {
        ++row.failures;  // keep the last pose, as vinav does
      }
    }
    est.push_back(StampedPose{f.t_rgb, T_w_c.q, T_w_c.p});
    prev_grey = grey;
    prev_depth = depth;
  }
  row.median_ms = median(ms);
  score(row, *ds.groundtruth, est);
  return row;
}

TEST(VoAccuracy, TumFr1Xyz300Frames) {
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (!std::filesystem::exists(root / "rgb.txt")) GTEST_SKIP() << "no " << root;
  const CameraModel camera = load_camera(test::data_path("../../config/cameras/tum_fr1.yaml"));
  const TumDataset ds = load_tum_dataset(root);
  ASSERT_EQ(ds.frames.size(), 300u);
  ASSERT_TRUE(ds.groundtruth.has_value());

  std::vector<std::string> methods = {"default", "paper", "sift", "orb", "sift-f2f"};
  if (const char* env = std::getenv("VINAV_VO_METHODS")) {
    methods.clear();
    std::stringstream ss(env);
    for (std::string m; std::getline(ss, m, ',');)
      if (!m.empty()) methods.push_back(m);
  }
  const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  std::vector<Row> rows;
  rows.push_back(run_opencv("cv::rgbd::RgbdOdometry (defaults)", cv::rgbd::RgbdOdometry::create(cv::Mat(K)), ds));
  const double rgbd_ms = rows[0].median_ms;
  if (!std::getenv("VINAV_VO_SKIP_ICP"))
    rows.push_back(run_opencv("cv::rgbd::RgbdICPOdometry (defaults)", cv::rgbd::RgbdICPOdometry::create(cv::Mat(K)), ds));
  double default_ate = -1;
  std::vector<std::pair<std::string, double>> frame_to_frame;  // every frame-to-frame pipeline of this run
  for (const Row& r : rows) frame_to_frame.emplace_back(r.name, r.ate_cm);
  for (const auto& m : methods) {
    rows.push_back(run_vinav(m, ds, camera));
    if (m == "default") default_ate = rows.back().ate_cm;
    if (m == "sift-f2f") frame_to_frame.emplace_back(m, rows.back().ate_cm);
  }

  std::ostringstream t;
  t << "| pipeline | ATE RMSE cm | ATE max cm | RPE 1 s cm / deg | pairs (ATE/RPE) | failures | keyframes | "
       "median ms/step | ratio to RgbdOdometry | RTF 30 Hz (1 thread) | wall ms/frame (2 threads) |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    char line[512];
    std::snprintf(line, sizeof line, "| %s | %.2f | %.2f | %.2f / %.2f | %d / %d | %d | %d | %.1f | %.2f | %.2f | %s |\n",
                  r.name.c_str(), r.ate_cm, r.ate_max_cm, r.rpe_cm, r.rpe_deg, r.pairs, r.rpe_pairs, r.failures,
                  r.keyframes, r.median_ms, r.median_ms / rgbd_ms, r.median_ms / (1000.0 / 30.0),
                  r.wall_ms_per_frame > 0 ? std::to_string(r.wall_ms_per_frame).substr(0, 5).c_str() : "-");
    t << line;
  }
  std::cout << "\n" << t.str() << std::endl;
  std::ofstream("vo_accuracy_results.md") << t.str();
  if (default_ate >= 0) {
    // The claims: vinav's default beats every frame-to-frame pipeline measured in this run, and stays at the
    // keyframe prototype's level (README: 1.12 cm; the floor 1.7 cm).
    for (const auto& [name, ate] : frame_to_frame)
      EXPECT_LT(default_ate, ate) << "default " << default_ate << " cm vs " << name << " " << ate << " cm";
    EXPECT_LE(default_ate, 1.2) << "default VO ATE " << default_ate << " cm (measured 1.12 cm)";
  }
}

}  // namespace
}  // namespace vinav
