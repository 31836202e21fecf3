// What the VO's covariance misses on the real fr1_xyz frames (issue 16): the VO run with and without the colour/depth
// instant compensation (VoOptions::depth_time_compensation; TUM fr1 depth is on average 10 ms before colour), and
// for each run the NEES of 1 s relative motions and absolute poses (eval/run/vo_consistency.h), the error against the
// σ the covariance gives, the translation and rotation parts of the NEES, how the 1 s error goes with the camera's
// speed and with the two frames' keyframes' |t_depth − t_rgb|, and the scale a Sim(3) alignment finds (a depth
// scale error shows there); a run with the depth stamps mirrored about the colour stamps (the compensation's sign);
// the same poses against the groundtruth with its stamps shifted (the reference's own clock). VINAV_DEPTH_FACTOR=f
// adds a run with every depth multiplied by f, VINAV_DEPTH_OFFSETS_MS=c1,c2,... runs with the depth taken a constant
// c after the colour (what-ifs, not settings). Prints the tables; asserts their claims.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "test_utils.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/eval/run/vo_consistency.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/tum_dataset.h"

namespace vinav {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 3) return NAN;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= n, my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx), syy += (y[i] - my) * (y[i] - my);
  }
  return sxy / std::sqrt(sxx * syy);
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

/// NEES of one 3-D block of a sample (translation: 0, rotation: 3).
double block_nees(const RelativeNeesSample& s, int at) {
  const Eigen::Vector3d e = s.error.segment<3>(at);
  return e.dot(Eigen::Matrix3d(s.cov.block<3, 3>(at, at)).ldlt().solve(e));
}

struct Row {
  std::string name;
  double ate_cm = 0, ate_sim3_cm = 0, sim3_scale = 1;
  VoConsistency nees;
  double nees_p = 0, nees_r = 0;               // mean 3-D NEES of the translation / rotation part (3 = consistent)
  double sigma_mm = 0, sigma_deg = 0;          // median per-axis σ of the 1 s motion
  double err_mm = 0, err_deg = 0;              // median |error| of the 1 s motion
  double corr_speed = 0, corr_lag = 0;         // Pearson r of |e_p| with speed and with speed · |Δ offset|
  double err_same_kf_mm = 0, err_other_kf_mm = 0;
  int same_kf = 0, other_kf = 0;
};

Row run(const std::string& name, const TumDataset& ds, const CameraModel& camera, bool compensate,
        std::vector<VoFrameResult>* frames_out) {
  RunConfig o = default_run_config("default");
  o.pipeline.camera = camera;
  o.pipeline.vo.depth_time_compensation = compensate;
  const VoRunResult r = run_visual_odometry_on(ds.frames, o);
  Row row;
  row.name = name;
  const std::vector<StampedPose> est = r.trajectory();
  row.ate_cm = 100 * compute_ate(ds.groundtruth->poses, est, AlignMode::SE3).trans.rmse;
  const AteResult sim3 = compute_ate(ds.groundtruth->poses, est, AlignMode::Sim3);
  row.ate_sim3_cm = 100 * sim3.trans.rmse;
  row.sim3_scale = sim3.alignment.scale;
  std::vector<RelativeNeesSample> samples;
  row.nees = vo_consistency(r.frames, ds.groundtruth->poses, 1.0, 1.0, 0.05, false, &samples);

  // t_depth − t_rgb (s) of each keyframe's own frame.
  std::map<Timestamp, double> offset_at;
  for (const RgbdFrame& f : ds.frames) offset_at[f.t_rgb] = (f.t_depth - f.t_rgb) * 1e-9;
  std::map<int, double> kf_offset;
  for (const VoFrameResult& f : r.frames)
    if (f.ok() && f.link.becomes_keyframe >= 0) kf_offset[f.link.becomes_keyframe] = offset_at[f.t];
  const auto offset_of = [&](int kf) { return kf_offset.count(kf) ? kf_offset[kf] : 0.0; };

  std::vector<double> np, nr, sp, sr, ep, er, speed, lag, same, other;
  for (const RelativeNeesSample& s : samples) {
    np.push_back(block_nees(s, 0));
    nr.push_back(block_nees(s, 3));
    sp.push_back(1e3 * std::sqrt(s.cov.block<3, 3>(0, 0).trace() / 3));
    sr.push_back(std::sqrt(s.cov.block<3, 3>(3, 3).trace() / 3) * 180 / M_PI);
    ep.push_back(1e3 * s.error.head<3>().norm());
    er.push_back(s.error.tail<3>().norm() * 180 / M_PI);
    const double dt = (s.t_to - s.t_from) * 1e-9;
    speed.push_back(s.T_true.p.norm() / dt);
    lag.push_back(speed.back() * std::abs(offset_of(s.keyframe_to) - offset_of(s.keyframe_from)));
    (s.keyframe_from == s.keyframe_to ? same : other).push_back(ep.back());
  }
  row.nees_p = mean(np), row.nees_r = mean(nr);
  row.sigma_mm = median(sp), row.sigma_deg = median(sr);
  row.err_mm = median(ep), row.err_deg = median(er);
  row.corr_speed = pearson(ep, speed), row.corr_lag = pearson(ep, lag);
  row.err_same_kf_mm = median(same), row.err_other_kf_mm = median(other);
  row.same_kf = static_cast<int>(same.size()), row.other_kf = static_cast<int>(other.size());
  if (frames_out) *frames_out = r.frames;
  return row;
}

TEST(VoErrorSources, Fr1XyzDepthInstantAndScale) {
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no " << root;
  // The white covariance (the per-pixel noise alone), whose misses this study measures; the per-frame disparity
  // error's term is measured by vo_depth_error_accuracy (DepthFieldTerm*).
  CameraModel camera = load_camera(test::data_path("../../config/cameras/tum_fr1.yaml"));
  camera.frame_disparity_sigma = {0, 0, 0};
  const TumDataset ds = load_tum_dataset(root);
  ASSERT_TRUE(ds.groundtruth.has_value());
  std::vector<double> offsets_ms;
  for (const RgbdFrame& f : ds.frames) offsets_ms.push_back((f.t_depth - f.t_rgb) * 1e-6);
  const double off_mean = mean(offsets_ms);
  double off_var = 0;
  for (double x : offsets_ms) off_var += (x - off_mean) * (x - off_mean);
  std::printf("fr1_xyz: %zu pairs, t_depth - t_rgb mean %.1f ms, sd %.1f ms, range %.1f..%.1f ms\n",
              offsets_ms.size(), off_mean, std::sqrt(off_var / offsets_ms.size()),
              *std::min_element(offsets_ms.begin(), offsets_ms.end()),
              *std::max_element(offsets_ms.begin(), offsets_ms.end()));

  std::vector<Row> rows;
  std::vector<VoFrameResult> frames_on;
  rows.push_back(run("depth at its own instant (off)", ds, camera, false, nullptr));
  rows.push_back(run("depth moved to the colour instant", ds, camera, true, &frames_on));
  {
    // Sign check: the depth stamps mirrored about the colour stamps move the points the wrong way (twice the lag).
    TumDataset mirrored = ds;
    for (RgbdFrame& frame : mirrored.frames) frame.t_depth = 2 * frame.t_rgb - frame.t_depth;
    rows.push_back(run("moved the wrong way (sign check)", mirrored, camera, true, nullptr));
  }
  if (const char* list = std::getenv("VINAV_DEPTH_OFFSETS_MS")) {
    // What-if: the depth image taken a constant c after the colour image, whatever the stamps say.
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ',')) {
      TumDataset shifted = ds;
      const double c_ms = std::stod(item);
      for (RgbdFrame& frame : shifted.frames) frame.t_depth = frame.t_rgb + static_cast<Timestamp>(c_ms * 1e6);
      rows.push_back(run("depth taken " + item + " ms after colour (what-if)", shifted, camera, true, nullptr));
    }
  }
  if (const char* f = std::getenv("VINAV_DEPTH_FACTOR")) {
    TumDataset scaled = ds;
    for (RgbdFrame& frame : scaled.frames) frame.depth_scale /= std::atof(f);
    rows.push_back(run(std::string("moved, depth x ") + f, scaled, camera, true, nullptr));
  }
  std::printf("\n| VO run | ATE cm | Sim(3) ATE cm, scale | 1 s rel NEES (in band) | abs NEES (in band) | rel NEES "
              "transl / rot (3 = consistent) | median σ: mm / deg | median error: mm / deg | r(|e_p|, speed) | "
              "r(|e_p|, speed·|Δoffset|) | median |e_p| same kf (n) / other kf (n) |\n|---|---|---|---|---|---|---|---|"
              "---|---|---|\n");
  for (const Row& r : rows)
    std::printf("| %s | %.2f | %.2f, %.4f | %.1f (%.0f %%) | %.1f (%.0f %%) | %.1f / %.1f | %.2f / %.3f | %.1f / %.2f "
                "| %.2f | %.2f | %.1f (%d) / %.1f (%d) |\n",
                r.name.c_str(), r.ate_cm, r.ate_sim3_cm, r.sim3_scale, r.nees.relative.mean,
                100 * r.nees.relative.inside_band, r.nees.absolute.mean, 100 * r.nees.absolute.inside_band, r.nees_p,
                r.nees_r, r.sigma_mm, r.sigma_deg, r.err_mm, r.err_deg, r.corr_speed, r.corr_lag, r.err_same_kf_mm,
                r.same_kf, r.err_other_kf_mm, r.other_kf);
  ASSERT_GE(rows.size(), 3u);
  const Row &off = rows[0], &on = rows[1];
  double best_nees = off.nees.relative.mean;
  for (const Row& r : rows) best_nees = std::min(best_nees, r.nees.relative.mean);
  std::printf("CLAIM the stamped colour/depth lag explains little: 1 s relative NEES %.1f -> %.1f compensated (%.1f %%), "
              "ATE %.2f -> %.2f cm\n", off.nees.relative.mean, on.nees.relative.mean,
              100 * (on.nees.relative.mean / off.nees.relative.mean - 1), off.ate_cm, on.ate_cm);
  EXPECT_LT(std::abs(on.nees.relative.mean / off.nees.relative.mean - 1), 0.10);
  EXPECT_LT(std::abs(on.ate_cm - off.ate_cm), 0.05);
  std::printf("CLAIM no colour/depth instant offset tried makes the VO consistent: best 1 s relative NEES %.1f (6 = "
              "consistent)\n", best_nees);
  EXPECT_GT(best_nees, 300.0);
  std::printf("CLAIM the VO's scale is right at the data's own depth (Sim(3) scale %.4f): no depth scale error\n",
              off.sim3_scale);
  EXPECT_LT(std::abs(off.sim3_scale - 1), 0.01);

  // The reference's own clock: the same VO poses against the groundtruth with its stamps moved by δ.
  std::printf("\n| groundtruth stamps + δ (ms) | ATE cm | 1 s rel NEES (in band) | abs NEES | median 1 s error mm / deg |\n"
              "|---|---|---|---|---|\n");
  std::vector<StampedPose> vo_poses;
  for (const VoFrameResult& f : frames_on)
    if (f.ok()) vo_poses.push_back({f.t, f.absolute.q, f.absolute.p});
  double best_shift_nees = INFINITY;
  int best_shift_ms = 0;
  for (int shift_ms = -40; shift_ms <= 40; shift_ms += 10) {
    std::vector<StampedPose> gt = ds.groundtruth->poses;
    for (StampedPose& p : gt) p.t += static_cast<Timestamp>(shift_ms) * 1000000;
    std::vector<RelativeNeesSample> samples;
    const VoConsistency c = vo_consistency(frames_on, gt, 1.0, 1.0, 0.05, false, &samples);
    std::vector<double> ep, er;
    for (const RelativeNeesSample& x : samples) {
      ep.push_back(1e3 * x.error.head<3>().norm());
      er.push_back(x.error.tail<3>().norm() * 180 / M_PI);
    }
    if (c.relative.mean < best_shift_nees) best_shift_nees = c.relative.mean, best_shift_ms = shift_ms;
    std::printf("| %+d | %.2f | %.1f (%.0f %%) | %.1f | %.1f / %.2f |\n", shift_ms,
                100 * compute_ate(gt, vo_poses, AlignMode::SE3).trans.rmse, c.relative.mean,
                100 * c.relative.inside_band, c.absolute.mean, median(ep), median(er));
  }
  std::printf("CLAIM the reference's clock is not it: the 1 s relative NEES is lowest at a shift of %+d ms (%.1f)\n",
              best_shift_ms, best_shift_nees);
  EXPECT_EQ(best_shift_ms, 0);
}

}  // namespace
}  // namespace vinav
