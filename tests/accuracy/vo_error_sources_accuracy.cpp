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
#include "vinav/sensors/interpolation.h"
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
  o.pipeline.vo.jitter_min_ratio = 0;  // the refinement's and the chain's covariance, before the run-time check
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

namespace vinav {
namespace {

/// RMS per camera axis of the error of the VO's motions `lag` frames apart against the groundtruth shifted by
/// shift_s: [x, y, z (m); about x, y, z (rad)], and the share of the translation error along the true motion.
struct LagError {
  Vec6 rms = Vec6::Zero();
  double trans_rms = 0, along_motion = 0;
  double corr_x_ry = 0, corr_y_rx = 0;  ///< correlation of the x error with the error about y, of y with about x
  int n = 0;
};
LagError lag_error(const std::vector<StampedPose>& est, const std::vector<StampedPose>& gt, int lag, double shift_s = 0) {
  LagError r;
  double along = 0;
  const auto shift = static_cast<Timestamp>(std::llround(shift_s * 1e9));
  for (size_t i = 0; i + lag < est.size(); ++i) {
    const auto ga = interpolate_pose(gt, est[i].t + shift, 20'000'000), gb = interpolate_pose(gt, est[i + lag].t + shift, 20'000'000);
    if (!ga || !gb) continue;
    const Pose T_true = Pose(ga->q, ga->p).inverse() * Pose(gb->q, gb->p);
    const Pose T_est = Pose(est[i].q, est[i].p).inverse() * Pose(est[i + lag].q, est[i + lag].p);
    const Vec6 e = T_true.boxminus(T_est);
    r.rms += e.cwiseAbs2();
    r.corr_x_ry += e[0] * e[4];
    r.corr_y_rx += e[1] * e[3];
    if (T_true.p.norm() > 1e-6) along += std::pow(e.head<3>().dot(T_true.p.normalized()), 2);
    ++r.n;
  }
  r.trans_rms = std::sqrt(r.rms.head<3>().sum() / r.n);
  r.along_motion = along / r.rms.head<3>().sum();
  r.rms = (r.rms / r.n).cwiseSqrt();
  r.corr_x_ry /= r.n * r.rms[0] * r.rms[4];
  r.corr_y_rx /= r.n * r.rms[1] * r.rms[3];
  return r;
}

// The shape of the VO's error on fr1_xyz (what a model of it has to carry): how it grows with the frames between the
// two poses of a motion, along which camera axes it lies, whether it follows the true motion's direction or the
// clock, and whether the refinement's mixing of several keyframes' points makes it (vo.local_keyframes 1).
TEST(VoErrorSources, Fr1XyzErrorIsPerFrameAndLateral) {
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no " << root;
  const TumDataset ds = load_tum_dataset(root);
  ASSERT_TRUE(ds.groundtruth.has_value());
  const std::vector<StampedPose>& gt = ds.groundtruth->poses;
  const auto vo_run = [&](int local_keyframes) {
    RunConfig o = default_run_config("default");
    o.pipeline.camera = load_camera(test::data_path("../../config/cameras/tum_fr1.yaml"));
    o.pipeline.vo.local_keyframes = local_keyframes;
    return run_visual_odometry_on(ds.frames, o).trajectory();
  };
  const std::vector<StampedPose> est = vo_run(VoOptions{}.local_keyframes), est1 = vo_run(1);
  std::printf("\n| frames apart | n | translation RMS (mm): x / y / z (camera axes) | rotation RMS (deg): about x / y / z "
              "| share of the translation error along the true motion |\n|---|---|---|---|---|\n");
  std::map<int, LagError> by_lag;
  for (int lag : {1, 3, 10, 30, 100}) {
    const LagError e = by_lag[lag] = lag_error(est, gt, lag);
    std::printf("| %d | %d | %.2f / %.2f / %.2f | %.3f / %.3f / %.3f | %.2f |\n", lag, e.n, 1e3 * e.rms[0],
                1e3 * e.rms[1], 1e3 * e.rms[2], e.rms[3] * 180 / M_PI, e.rms[4] * 180 / M_PI, e.rms[5] * 180 / M_PI,
                e.along_motion);
  }
  std::printf("\nconsecutive frames' translation error RMS (mm) against the groundtruth shifted by (ms):");
  std::map<int, double> by_shift;
  for (int ms : {-30, -15, 0, 15, 30}) {
    by_shift[ms] = 1e3 * lag_error(est, gt, 1, ms * 1e-3).trans_rms;
    std::printf(" %+d: %.2f", ms, by_shift[ms]);
  }
  const double one_kf = 1e3 * lag_error(est1, gt, 1).trans_rms;
  std::printf("\nwith vo.local_keyframes 1: consecutive frames %.2f mm (default %.2f)\n", one_kf, 1e3 * by_lag[1].trans_rms);

  std::printf("CLAIM most of the error is each frame's own: consecutive frames already %.1f mm, 30 frames %.1f mm "
              "(a random walk from the first would be %.1f)\n",
              1e3 * by_lag[1].trans_rms, 1e3 * by_lag[30].trans_rms, 1e3 * by_lag[1].trans_rms * std::sqrt(30.0));
  EXPECT_GT(by_lag[1].trans_rms, 0.25 * by_lag[30].trans_rms);
  const LagError& e1 = by_lag[1];
  std::printf("CLAIM it is lateral and tilted together: x, y %.1f, %.1f mm and about "
              "x, y %.2f, %.2f deg against z %.1f mm, about z %.2f deg\n",
              1e3 * e1.rms[0], 1e3 * e1.rms[1], e1.rms[3] * 180 / M_PI, e1.rms[4] * 180 / M_PI, 1e3 * e1.rms[2],
              e1.rms[5] * 180 / M_PI);
  EXPECT_GT(std::min(e1.rms[0], e1.rms[1]), 1.5 * e1.rms[2]);
  EXPECT_GT(std::min(e1.rms[3], e1.rms[4]), 2.0 * e1.rms[5]);
  std::printf("CLAIM the two go together: correlation of the x error with the error about y %.2f, of y with about x "
              "%.2f (a turn about a point at the scene's depth: the motion that hardly moves its image)\n",
              e1.corr_x_ry, e1.corr_y_rx);
  EXPECT_GT(std::abs(e1.corr_x_ry), 0.5);
  EXPECT_GT(std::abs(e1.corr_y_rx), 0.5);
  std::printf("CLAIM it does not follow the motion or the clock: %.0f %% along the motion (a third if isotropic), "
              "%.2f-%.2f mm with the reference shifted by up to 30 ms\n",
              100 * e1.along_motion, std::min({by_shift[-30], by_shift[-15], by_shift[0], by_shift[15], by_shift[30]}),
              std::max({by_shift[-30], by_shift[-15], by_shift[0], by_shift[15], by_shift[30]}));
  EXPECT_LT(e1.along_motion, 0.5);
  for (int ms : {-15, 15}) EXPECT_LT(std::abs(by_shift[ms] / by_shift[0] - 1), 0.1) << ms;
  std::printf("CLAIM nor does the mix of the nearest keyframes' points make it: %.2f mm with one keyframe\n", one_kf);
  EXPECT_LT(std::abs(one_kf / (1e3 * by_lag[1].trans_rms) - 1), 0.1);
}

}  // namespace
}  // namespace vinav
