// The structure of the VO's depth error on the real fr1_xyz frames, measured without ground truth, against simulated
// worlds (issue 16). For keyframe pairs that see the same surfaces, one keyframe's depth moved by the VO's relative
// pose against the other's measured surface (frontend/depth_consistency.h): residual RMS against the Kinect model's σ,
// the per-pair mean (a bias a keyframe shares), how much a pose correction and a smooth field over the image explain,
// and the correlation of what is left between neighbouring samples. Then the share of each frame-to-keyframe
// covariance that is the keyframe's own point error (vo.keyframe_shared_fraction), estimated on 30 Hz worlds, and the
// keyframe edges' own consistency and correlation. Prints the tables; asserts their claims.
//
// Simulated worlds are rendered in-process under ./vo_depth_error_worlds (kept between runs).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "test_utils.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/eval/run/vo_consistency.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/frontend/depth_consistency.h"
#include "vinav/frontend/keyframe_map.h"
#include "vinav/frontend/rgbd_images.h"
#include "vinav/sensors/interpolation.h"
#include "vinav/sensors/sim/world_dataset.h"
#include "vinav/sensors/time.h"
#include "vinav/sensors/tum_dataset.h"

namespace vinav {
namespace {

namespace fs = std::filesystem;

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? NAN : std::sqrt(s / v.size());
}

/// The simulator's frame disparity error (RenderOptions::frame_disparity_*) as this program measures it on fr1_xyz
/// without ground truth (ResidualStructureWithoutGroundTruth prints the derivation and checks these against it):
/// σ of the per-frame disparity offset, x tilt and y tilt, 1/m.
constexpr double kFr1OffsetSigma = 7.6e-3, kFr1TiltXSigma = 6.5e-3, kFr1TiltYSigma = 14.9e-3;

/// Median depth of the fr1_xyz and the simulated keyframe pairs' samples (as ResidualStructureWithoutGroundTruth
/// prints them): a disparity error gives a depth error ∝ z², (1.91 / 0.97)² = 3.9x larger in the simulated room.
constexpr double kFr1MedianDepth = 0.97, kSimMedianDepth = 1.91;

/// scale = 1: the error as a disparity error (depth error ∝ z²); scale = (0.97 / 1.91)²: the same depth error at the
/// simulated room's median depth as on fr1_xyz at its own.
sim::RenderOptions with_frame_disparity_error(double scale = 1.0) {
  sim::RenderOptions r;
  r.frame_disparity_offset_sigma = scale * kFr1OffsetSigma;
  r.frame_disparity_tilt_x_sigma = scale * kFr1TiltXSigma;
  r.frame_disparity_tilt_y_sigma = scale * kFr1TiltYSigma;
  return r;
}
constexpr double kMatchedAtMedianDepth = (kFr1MedianDepth / kSimMedianDepth) * (kFr1MedianDepth / kSimMedianDepth);

CameraModel fr1_camera() { return load_camera(test::data_path("../../config/cameras/tum_fr1.yaml")); }
/// The same camera without its per-frame disparity error: the VO's covariance of the per-pixel noise alone (the
/// studies below that estimate or check a variance factor for that white part).
CameraModel fr1_camera_white() {
  CameraModel c = fr1_camera();
  c.frame_disparity_sigma = {0, 0, 0};
  return c;
}

/// A simulated world (path at camera_hz, seed) rendered with the given depth model, made once.
fs::path sim_world(const std::string& path, int hz, int seed, const sim::RenderOptions& render,
                   const std::string& tag) {
  const fs::path dir =
      fs::path("vo_depth_error_worlds") / (path + "_" + std::to_string(hz) + "hz_s" + std::to_string(seed) + tag);
  if (fs::exists(dir / "groundtruth.txt")) return dir;
  sim::SimWorldOptions o;
  o.camera_hz = hz;
  o.seed = static_cast<std::uint64_t>(seed);
  o.path.closed = sim::paper_scenario_closed(path);
  o.render = render;
  if (hz > 1 && path != "line") o.path.duration_s = 15;  // as fusion_vo_accuracy: 15 s above 1 Hz
  std::fprintf(stderr, "rendering %s ...\n", dir.c_str());
  sim::write_sim_world(dir, sim::paper_waypoints(path), o);
  return dir;
}

struct VoOnData {
  TumDataset ds;
  VoRunResult vo;
};

/// The VO with its covariance as the refinement and the keyframe chain give it: without the run-time check of the
/// frames' own error (vo.jitter_min_ratio 0), whose scale these studies would otherwise see inside their factors.
VoOnData run_vo(const fs::path& root, const CameraModel& camera = fr1_camera_white()) {
  VoOnData r;
  r.ds = load_tum_dataset(root);
  RunConfig o = default_run_config("default");
  o.pipeline.camera = camera;
  o.pipeline.vo.jitter_min_ratio = 0;
  r.vo = run_visual_odometry_on(r.ds.frames, o);
  return r;
}

/// What the keyframe pairs of one VO run show.
struct PairSummary {
  std::string name;
  int keyframes = 0, pairs = 0;
  double samples_median = 0;
  double rms_norm = 0, robust_norm = 0;          ///< median over pairs
  double mean_mm_rms = 0;                        ///< RMS over pairs of the per-pair mean residual (mm)
  double mean_z_rms = 0;                         ///< RMS over pairs of mean(r/σ)·√N (1 for independent noise)
  double offset = 0, rigid = 0, smooth = 0;      ///< median fractions explained
  double null_smooth = 0;                        ///< median of (parameters / samples) of the smooth fit
  double smooth_only = 0;                        ///< median of (smooth − rigid): the non-rigid smooth part
  double neighbour_corr = 0;                     ///< median correlation of what is left, grid neighbours 8 px apart
  double correction_mm = 0, correction_deg = 0;  ///< median |δp|, |δθ| of the pose correction
  double z_median = 0;                           ///< median depth of the samples (m)
  /// How a pair's shared offset grows with depth: the fraction a pose correction plus an offset of shape 1, z or z²
  /// (a constant depth offset, a depth scale, a disparity offset) explains, median over pairs.
  double shape_const = 0, shape_z = 0, shape_z2 = 0;
  double plane = 0;                                     ///< median fraction the disparity offset and tilt explain
  Eigen::Vector3d plane_rms = Eigen::Vector3d::Zero();  ///< RMS over pairs of its coefficients (units of r/σ)
  /// Cross-check with the ground truth (not used above): the same pairs at the true relative pose: median RMS and
  /// robust σ of r/σ, RMS of the per-pair mean (mm), fraction the pose correction explains; median VO pair error.
  double truth_rms = 0, truth_robust = 0, truth_mean_mm_rms = 0, truth_rigid = 0, vo_err_mm = 0, vo_err_deg = 0;
};

/// Keyframe pairs (in creation order, up to max_apart keyframes apart, nearer in pose than max_distance_m) of a VO run.
PairSummary keyframe_pairs(const std::string& name, const VoOnData& d, int max_apart = 6, double max_distance_m = 0.3) {
  PairSummary s;
  s.name = name;
  struct Kf {
    size_t frame;
    Pose T_w_c;
  };
  std::vector<Kf> kfs;
  for (size_t i = 0; i < d.vo.frames.size(); ++i) {
    const VoFrameResult& f = d.vo.frames[i];
    if (f.ok() && f.link.becomes_keyframe >= 0) kfs.push_back({i, Pose(f.absolute.q, f.absolute.p)});
  }
  s.keyframes = static_cast<int>(kfs.size());
  std::vector<cv::Mat> depth;
  for (const Kf& k : kfs) depth.push_back(load_depth(d.ds.frames[k.frame]));
  const DepthPairResiduals residuals(fr1_camera_white());
  std::vector<double> n, rn, rob, mmm, mz, off, rig, smo, nul, smonly, nc, cmm, cdeg, vmm, vdeg, pl, p0, p1, p2, trms,
      trob, tmm, trig, zmed, sh0, sh1, sh2;
  const auto truth = [&](size_t kf) {
    return interpolate_pose(d.ds.groundtruth->poses, d.ds.frames[kfs[kf].frame].t_rgb, 50000000);
  };
  for (size_t i = 0; i < kfs.size(); ++i)
    for (size_t j = i + 1; j < kfs.size() && j <= i + static_cast<size_t>(max_apart); ++j) {
      if (pose_distance(kfs[i].T_w_c, kfs[j].T_w_c, 0.5) > max_distance_m) continue;
      const auto r = residuals(depth[i], depth[j], kfs[j].T_w_c.inverse() * kfs[i].T_w_c);
      if (r.size() < 500) continue;
      const DepthPairStructure st = analyse_depth_residuals(r);
      n.push_back(st.samples);
      rn.push_back(st.rms_normalised);
      rob.push_back(st.robust_sigma_normalised);
      mmm.push_back(st.mean_mm);
      mz.push_back(st.mean_normalised * std::sqrt(st.samples));
      off.push_back(st.explained_offset);
      rig.push_back(st.explained_rigid);
      smo.push_back(st.explained_smooth);
      nul.push_back(st.null_smooth);
      smonly.push_back(st.explained_smooth - st.explained_rigid);
      nc.push_back(st.neighbour_correlation);
      cmm.push_back(1e3 * st.pose_correction.head<3>().norm());
      cdeg.push_back(st.pose_correction.tail<3>().norm() * 180 / M_PI);
      pl.push_back(st.explained_plane);
      {
        std::vector<double> zs;
        Eigen::MatrixXd A(r.size(), 7);
        Eigen::VectorXd y(r.size());
        for (size_t k = 0; k < r.size(); ++k) {
          zs.push_back(r[k].z_b);
          A.block<1, 6>(k, 0) = r[k].J / r[k].sigma_m;
          y(k) = r[k].residual_m / r[k].sigma_m;
        }
        zmed.push_back(median(zs));
        std::vector<double>* outs[3] = {&sh0, &sh1, &sh2};
        for (int g = 0; g < 3; ++g) {
          for (size_t k = 0; k < r.size(); ++k) A(k, 6) = std::pow(r[k].z_b, g) / r[k].sigma_m;
          const Eigen::VectorXd x = A.colPivHouseholderQr().solve(y);
          outs[g]->push_back(1.0 - (y - A * x).squaredNorm() / y.squaredNorm());
        }
      }
      p0.push_back(st.plane_field(0)), p1.push_back(st.plane_field(1)), p2.push_back(st.plane_field(2));
      const auto gi = truth(i), gj = truth(j);
      if (d.ds.groundtruth && gi && gj) {
        const Pose T_true = to_pose(*gj).inverse() * to_pose(*gi);
        const Vec6 e_vo = (kfs[j].T_w_c.inverse() * kfs[i].T_w_c).boxminus(T_true);
        vmm.push_back(1e3 * e_vo.head<3>().norm()), vdeg.push_back(e_vo.tail<3>().norm() * 180 / M_PI);
        const DepthPairStructure t = analyse_depth_residuals(residuals(depth[i], depth[j], T_true));
        trms.push_back(t.rms_normalised), trob.push_back(t.robust_sigma_normalised), tmm.push_back(t.mean_mm);
        trig.push_back(t.explained_rigid);
      }
    }
  s.pairs = static_cast<int>(n.size());
  s.samples_median = median(n);
  s.rms_norm = median(rn), s.robust_norm = median(rob);
  s.mean_mm_rms = rms(mmm), s.mean_z_rms = rms(mz);
  s.offset = median(off), s.rigid = median(rig), s.smooth = median(smo), s.null_smooth = median(nul);
  s.smooth_only = median(smonly), s.neighbour_corr = median(nc);
  s.correction_mm = median(cmm), s.correction_deg = median(cdeg);
  s.z_median = median(zmed), s.shape_const = median(sh0), s.shape_z = median(sh1), s.shape_z2 = median(sh2);
  s.plane = median(pl), s.plane_rms = Eigen::Vector3d(rms(p0), rms(p1), rms(p2));
  s.vo_err_mm = median(vmm), s.vo_err_deg = median(vdeg);
  s.truth_rms = median(trms), s.truth_robust = median(trob), s.truth_mean_mm_rms = rms(tmm),
  s.truth_rigid = median(trig);
  return s;
}

void print_pairs_header() {
  std::printf(
      "\n| data (VO poses) | keyframes | pairs | samples/pair | RMS r/σ | robust σ of r/σ | per-pair mean: RMS mm "
      "/ RMS z-score | explained by offset / pose correction / + quadratic field (null) | quadratic beyond "
      "the pose | neighbour corr. (8 px) | pose correction mm / deg | disparity offset + tilt: explains, RMS c0 / c1 / "
      "c2 "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}
void print_pairs(const PairSummary& s) {
  std::printf(
      "| %s | %d | %d | %.0f | %.2f | %.2f | %.2f / %.1f | %.3f / %.3f / %.3f (%.4f) | %.3f | %.2f | %.2f / %.3f "
      "| %.3f, %.2f / %.2f / %.2f |\n",
      s.name.c_str(), s.keyframes, s.pairs, s.samples_median, s.rms_norm, s.robust_norm, s.mean_mm_rms, s.mean_z_rms,
      s.offset, s.rigid, s.smooth, s.null_smooth, s.smooth_only, s.neighbour_corr, s.correction_mm, s.correction_deg,
      s.plane, s.plane_rms(0), s.plane_rms(1), s.plane_rms(2));
}
void print_shape(const PairSummary& s) {
  std::printf(
      "%s: median depth %.2f m; a pose correction plus an offset growing as 1 / z / z² explains %.4f / %.4f / "
      "%.4f\n",
      s.name.c_str(), s.z_median, s.shape_const, s.shape_z, s.shape_z2);
}
void print_truth_header() {
  std::printf(
      "\n| data (the same pairs at the TRUE relative pose; a cross-check) | RMS r/σ | robust σ of r/σ | per-pair mean: "
      "RMS mm | explained by a pose correction | VO's pair error vs truth mm / deg |\n|---|---|---|---|---|---|\n");
}
void print_truth(const PairSummary& s) {
  std::printf("| %s | %.2f | %.2f | %.2f | %.3f | %.2f / %.3f |\n", s.name.c_str(), s.truth_rms, s.truth_robust,
              s.truth_mean_mm_rms, s.truth_rigid, s.vo_err_mm, s.vo_err_deg);
}

TEST(VoDepthError, ResidualStructureWithoutGroundTruth) {
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (!fs::exists(root)) GTEST_SKIP() << "no " << root;
  const PairSummary real = keyframe_pairs("fr1_xyz (300 frames)", run_vo(root));
  const PairSummary simulated = keyframe_pairs("simulated polygon, 30 Hz, 15 s, seed 1",
                                               run_vo(sim_world("polygon", 30, 1, sim::RenderOptions{}, "")));
  print_pairs_header();
  print_pairs(real);
  print_pairs(simulated);
  const PairSummary with_error =
      keyframe_pairs("the same world with the frame disparity error",
                     run_vo(sim_world("polygon", 30, 1, with_frame_disparity_error(), "_fde")));
  print_pairs(with_error);
  print_truth_header();
  print_truth(real);
  print_truth(simulated);
  print_truth(with_error);
  std::printf("\n");
  print_shape(real);
  print_shape(simulated);
  print_shape(with_error);

  // The per-frame disparity offset and tilts: a pair's coefficient is the difference of two frames' (r = z² (d_a −
  // d_b), σ_r = √2 σ₁ z² with σ₁ = one pixel's σ at 1 m), so a frame's σ_k = RMS(c_k) σ₁; the simulated world's
  // RMS (its VO's pose error, independent noise) is taken out in quadrature.
  const double sigma1 = std::hypot(fr1_camera_white().depth_sigma_coeff, 2.85e-3 / std::sqrt(12.0));
  Eigen::Vector3d frame_sigma;
  for (int k = 0; k < 3; ++k)
    frame_sigma(k) = std::sqrt(std::max(0.0, real.plane_rms(k) * real.plane_rms(k) -
                                                 simulated.plane_rms(k) * simulated.plane_rms(k))) *
                     sigma1;
  std::printf(
      "\nper-frame disparity error measured on fr1_xyz (no ground truth): σ offset %.2e, tilt x %.2e, tilt y "
      "%.2e 1/m (the simulator's: %.2e, %.2e, %.2e)\n",
      frame_sigma(0), frame_sigma(1), frame_sigma(2), kFr1OffsetSigma, kFr1TiltXSigma, kFr1TiltYSigma);
  std::printf(
      "CLAIM the simulated world's depth residuals at the true pose are the model's independent noise: RMS r/σ "
      "%.2f, robust %.2f, a pose correction explains %.4f (null about %.4f)\n",
      simulated.truth_rms, simulated.truth_robust, simulated.truth_rigid, 6.0 / simulated.samples_median);
  EXPECT_NEAR(simulated.truth_rms, 1.0, 0.1);
  EXPECT_LT(simulated.truth_rigid, 0.01);
  std::printf(
      "CLAIM fr1_xyz's depth residuals between keyframes are %.1f x the model's σ (robust %.1f x; simulated "
      "%.2f) and mostly shared by the pair: a pose correction explains %.0f %% (simulated %.0f %%), a disparity "
      "offset and tilt alone %.0f %% (simulated %.0f %%)\n",
      real.rms_norm, real.robust_norm, simulated.rms_norm, 100 * real.rigid, 100 * simulated.rigid, 100 * real.plane,
      100 * simulated.plane);
  EXPECT_GT(real.robust_norm, 2.0);
  EXPECT_GT(real.rigid, 2 * simulated.rigid);
  EXPECT_GT(real.plane, 2 * simulated.plane);
  std::printf(
      "CLAIM it is not the VO's pose error: at the motion capture's relative pose the fr1_xyz residuals are as "
      "large (RMS r/σ %.2f against %.2f at the VO's) and as rigid (%.0f %% against %.0f %%)\n",
      real.truth_rms, real.rms_norm, 100 * real.truth_rigid, 100 * real.rigid);
  EXPECT_GT(real.truth_rms, 0.8 * real.rms_norm);
  EXPECT_GT(real.truth_rigid, 0.5);
  std::printf(
      "CLAIM beyond a pose correction a smooth field explains little on fr1_xyz: %.3f of the sum of squares "
      "(null %.4f), neighbour correlation of what is left %.2f (simulated %.2f): short-range, not image-wide\n",
      real.smooth_only, real.null_smooth, real.neighbour_corr, simulated.neighbour_corr);
  EXPECT_LT(real.smooth_only, 0.05);
  for (int k = 0; k < 3; ++k) {
    const double configured = k == 0 ? kFr1OffsetSigma : k == 1 ? kFr1TiltXSigma : kFr1TiltYSigma;
    EXPECT_NEAR(frame_sigma(k) / configured, 1.0, 0.2) << "coefficient " << k;
  }
  std::printf(
      "CLAIM the simulator with that error reproduces the structure: RMS r/σ %.2f (fr1 %.2f), pose correction "
      "explains %.0f %% (fr1 %.0f %%), offset + tilt %.0f %% (fr1 %.0f %%)\n",
      with_error.rms_norm, real.rms_norm, 100 * with_error.rigid, 100 * real.rigid, 100 * with_error.plane,
      100 * real.plane);
}

/// Mean NEES over runs of the VO's 1 s relative motions and absolute poses at a total variance factor on each
/// frame-to-keyframe covariance, plus a floor (a structured term: σ floor_m per axis of translation, floor_rad of
/// rotation, added to every frame-to-keyframe edge whatever its number of points).
struct NeesAt {
  double rel = 0, abs = 0, rel_in = 0, abs_in = 0;
};
NeesAt nees_at(const std::vector<VoOnData>& runs, double factor, double floor_m = 0, double floor_rad = 0) {
  NeesAt n;
  const double built_in = VoOptions{}.covariance_scale;  // what the VO's frame-to-keyframe covariances carry
  Mat6 floor = Mat6::Zero();
  floor.diagonal() << Vec3::Constant(floor_m * floor_m), Vec3::Constant(floor_rad * floor_rad);
  for (const VoOnData& d : runs) {
    std::vector<VoFrameResult> frames = d.vo.frames;
    for (VoFrameResult& f : frames)
      if (f.link.keyframe >= 0) f.link.cov_kf_c = f.link.cov_kf_c * (factor / built_in) + floor;
    const VoConsistency c = vo_consistency(frames, d.ds.groundtruth->poses, 1.0, 1.0);
    n.rel += c.relative.mean / runs.size(), n.abs += c.absolute.mean / runs.size();
    n.rel_in += c.relative.inside_band / runs.size(), n.abs_in += c.absolute.inside_band / runs.size();
  }
  return n;
}

TEST(VoDepthError, VarianceFactorFromWorldsWithTheErrorCheckedOnFr1) {
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (!fs::exists(root)) GTEST_SKIP() << "no " << root;
  // The harness of the README's VO NEES table: line, ellipse, polygon at 1 Hz, seeds 1-3; the factor is the mean
  // 1 s relative NEES at factor 1, / 6.
  std::vector<VoOnData> plain, with_error, matched;
  for (const char* path : {"line", "ellipse", "polygon"})
    for (int seed = 1; seed <= 3; ++seed) {
      plain.push_back(run_vo(sim_world(path, 1, seed, sim::RenderOptions{}, "")));
      with_error.push_back(run_vo(sim_world(path, 1, seed, with_frame_disparity_error(), "_fde")));
      matched.push_back(run_vo(sim_world(path, 1, seed, with_frame_disparity_error(kMatchedAtMedianDepth), "_fdm")));
    }
  const std::vector<VoOnData> fr1{run_vo(root)};
  const double f_plain = nees_at(plain, 1.0).rel / 6, f_error = nees_at(with_error, 1.0).rel / 6;
  const double f_matched = nees_at(matched, 1.0).rel / 6;
  std::printf(
      "\n| data | factor estimated there (1 s rel NEES at 1 / 6) | rel NEES (in band) / abs NEES (in band) at "
      "5.5 (today) | at %.1f (worlds with the disparity error) | at %.1f (with the error matched at the median "
      "depth) |\n|---|---|---|---|---|\n",
      f_error, f_matched);
  struct Row {
    NeesAt today, at_error, at_matched;
  };
  const auto row = [&](const char* name, const std::vector<VoOnData>& runs) {
    const Row r{nees_at(runs, 5.5), nees_at(runs, f_error), nees_at(runs, f_matched)};
    std::printf("| %s | %.1f |", name, nees_at(runs, 1.0).rel / 6);
    for (const NeesAt& x : {r.today, r.at_error, r.at_matched})
      std::printf(" %.1f (%.0f %%) / %.1f (%.0f %%) |", x.rel, 100 * x.rel_in, x.abs, 100 * x.abs_in);
    std::printf("\n");
    return r;
  };
  const Row today = row("simulated worlds (9), as rendered today", plain);
  row("the same worlds with the disparity error", with_error);
  row("the same worlds with the error matched at the median depth", matched);
  const Row real = row("fr1_xyz (300 frames; its factor is not used)", fr1);
  std::printf("\nVO ATE cm (simulated, mean of 9: today / disparity error / matched; fr1_xyz):");
  double ate[3] = {0, 0, 0};
  for (size_t i = 0; i < plain.size(); ++i) {
    const std::vector<VoOnData>* sets[3] = {&plain, &with_error, &matched};
    for (int k = 0; k < 3; ++k)
      ate[k] +=
          100 *
          compute_ate((*sets[k])[i].ds.groundtruth->poses, (*sets[k])[i].vo.trajectory(), AlignMode::SE3).trans.rmse /
          plain.size();
  }
  std::printf(" %.2f / %.2f / %.2f; %.2f\n", ate[0], ate[1], ate[2],
              100 * compute_ate(fr1[0].ds.groundtruth->poses, fr1[0].vo.trajectory(), AlignMode::SE3).trans.rmse);

  std::printf("CLAIM the worlds as rendered today give today's factor again: %.1f (vo.covariance_scale 5.5)\n",
              f_plain);
  EXPECT_NEAR(f_plain / 5.5, 1.0, 0.2);
  std::printf(
      "CLAIM the factor estimated on the worlds with the disparity error (%.0f) transfers to fr1_xyz's 1 s "
      "relative motions: NEES %.0f -> %.1f, in the 95 %% band %.0f %% -> %.0f %%\n",
      f_error, real.today.rel, real.at_error.rel, 100 * real.today.rel_in, 100 * real.at_error.rel_in);
  EXPECT_LT(real.at_error.rel, 15.0);
  EXPECT_GT(real.at_error.rel_in, 0.6);
  std::printf("CLAIM but not to its absolute poses: NEES %.0f -> %.1f (%.0f %% in band): one factor cannot fit both\n",
              real.today.abs, real.at_error.abs, 100 * real.at_error.abs_in);
  EXPECT_GT(real.at_error.abs, 14.45);
  std::printf(
      "CLAIM the error matched at the median depth instead gives %.1f, which does not transfer (fr1_xyz relative "
      "NEES %.0f)\n",
      f_matched, real.at_matched.rel);
  EXPECT_GT(real.at_matched.rel, 30.0);
  std::printf(
      "CLAIM not a default: at %.0f the worlds without the error are far under-confident (relative NEES %.2f, "
      "absolute %.2f)\n",
      f_error, today.at_error.rel, today.at_error.abs);
  EXPECT_LT(today.at_error.rel, 1.0);

  // A structured term instead: today's factor for the white part plus a per-edge floor, chosen on the worlds with
  // the disparity error so that relative and absolute NEES are both near 6 (grid, least squared log ratio).
  double best = INFINITY, best_m = 0, best_rad = 0;
  for (double mm : {0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 24.0})
    for (double deg : {0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.8, 1.2, 2.0}) {
      const NeesAt x = nees_at(with_error, 5.5, mm * 1e-3, deg * M_PI / 180);
      const double cost = std::pow(std::log(x.rel / 6), 2) + std::pow(std::log(x.abs / 6), 2);
      if (cost < best) best = cost, best_m = mm * 1e-3, best_rad = deg * M_PI / 180;
    }
  std::printf(
      "\nper-edge floor estimated on the worlds with the disparity error: σ %.1f mm, %.2f deg (with the factor "
      "5.5)\n| data | rel NEES (in band) / abs NEES (in band) |\n|---|---|\n",
      1e3 * best_m, best_rad * 180 / M_PI);
  const auto floor_row = [&](const char* name, const std::vector<VoOnData>& runs) {
    const NeesAt x = nees_at(runs, 5.5, best_m, best_rad);
    std::printf("| %s | %.1f (%.0f %%) / %.1f (%.0f %%) |\n", name, x.rel, 100 * x.rel_in, x.abs, 100 * x.abs_in);
    return x;
  };
  const NeesAt floor_error = floor_row("simulated worlds (9) with the disparity error", with_error);
  const NeesAt floor_plain = floor_row("simulated worlds (9), as rendered today", plain);
  floor_row("simulated worlds (9) with the error matched at the median depth", matched);
  const NeesAt floor_real = floor_row("fr1_xyz (300 frames)", fr1);
  std::printf(
      "CLAIM no per-edge floor up to the grid's largest (24 mm, 2 deg) makes the worlds with the error "
      "consistent (relative NEES %.1f, absolute %.1f at %.1f mm, %.2f deg), and that floor makes fr1_xyz "
      "under-confident (%.2f / %.2f) and the worlds without the error too (%.2f / %.2f)\n",
      floor_error.rel, floor_error.abs, 1e3 * best_m, best_rad * 180 / M_PI, floor_real.rel, floor_real.abs,
      floor_plain.rel, floor_plain.abs);
  EXPECT_GT(floor_error.rel, 14.45);
  EXPECT_LT(floor_real.rel, 1.24);
  EXPECT_LT(floor_plain.rel, 1.24);
}

/// The VO on the three paper paths (line, ellipse, polygon), seeds 1-3, at camera_hz, as rendered by default.
std::vector<VoOnData> vo_on_paper_worlds(int camera_hz) {
  std::vector<VoOnData> runs;
  for (const char* path : {"line", "ellipse", "polygon"})
    for (int seed = 1; seed <= 3; ++seed)
      runs.push_back(run_vo(sim_world(path, camera_hz, seed, sim::RenderOptions{}, "")));
  return runs;
}

/// Mean NEES of the 1/3 s relative motions of runs at a keyframe shared fraction, split into the motions whose two
/// frames both reach their common keyframe by an edge (where the fraction cancels; "shared") and the others.
struct SharedSplit {
  NeesStats shared, other;
};
SharedSplit shared_split(const std::vector<VoOnData>& runs, double fraction, double delta_s) {
  std::vector<double> shared, other;
  for (const VoOnData& d : runs) {
    std::vector<RelativeNeesSample> at0, at;
    vo_consistency(d.vo.frames, d.ds.groundtruth->poses, delta_s, 1.0, 0.05, false, &at0, 0.0);
    vo_consistency(d.vo.frames, d.ds.groundtruth->poses, delta_s, 1.0, 0.05, false, &at, fraction > 0 ? fraction : 0.5);
    for (size_t i = 0; i < at0.size(); ++i) {
      // The fraction changed this motion's covariance exactly when its frames share their keyframe's edges.
      const bool is_shared = (at[i].cov - at0[i].cov).norm() > 1e-9 * at0[i].cov.norm();
      const double n = fraction > 0 ? at[i].nees : at0[i].nees;
      (is_shared ? shared : other).push_back(n);
    }
  }
  return {nees_stats(shared), nees_stats(other)};
}

TEST(VoDepthError, KeyframeSharedFractionFrom30HzWorlds) {
  // The 1/3 s motions the relative coupling is given at 30 Hz (vo.relative_interval_s): on the three paths, seeds 1-3.
  const std::vector<VoOnData> fast = vo_on_paper_worlds(30), slow = vo_on_paper_worlds(1);
  const double dt = VoOptions{}.relative_interval_s;
  // Bisection: the shared motions' mean NEES rises with the fraction (their covariance loses that share).
  double lo = 0.0, hi = 0.99;
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (lo + hi);
    (shared_split(fast, mid, dt).shared.mean < 6.0 ? lo : hi) = mid;
  }
  const double estimated = 0.5 * (lo + hi);
  const double built_in = VoOptions{}.keyframe_shared_fraction;
  std::printf("\nkeyframe shared fraction estimated on the 30 Hz worlds (9): %.3f (vo.keyframe_shared_fraction %.3f)\n"
              "| data, motions | fraction | shared: n, NEES (in band) | other: n, NEES (in band) |\n|---|---|---|---|\n",
              estimated, built_in);
  const auto row = [&](const char* name, const std::vector<VoOnData>& runs, double f, double delta) {
    const SharedSplit s = shared_split(runs, f, delta);
    std::printf("| %s | %.3f | %d, %.2f (%.0f %%) | %d, %.2f (%.0f %%) |\n", name, f, s.shared.samples, s.shared.mean,
                100 * s.shared.inside_band, s.other.samples, s.other.mean, 100 * s.other.inside_band);
    return s;
  };
  const SharedSplit none = row("30 Hz worlds, 1/3 s", fast, 0.0, dt);
  const SharedSplit fitted = row("30 Hz worlds, 1/3 s", fast, estimated, dt);
  row("30 Hz worlds, 1 s", fast, 0.0, 1.0);
  const SharedSplit fast_1s = row("30 Hz worlds, 1 s", fast, estimated, 1.0);
  const SharedSplit slow_0 = row("1 Hz worlds, 1 s", slow, 0.0, 1.0);
  const SharedSplit slow_f = row("1 Hz worlds, 1 s", slow, estimated, 1.0);
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (fs::exists(root)) {
    const std::vector<VoOnData> fr1{run_vo(root)};
    row("fr1_xyz, 1/3 s (not used to estimate)", fr1, 0.0, dt);
    row("fr1_xyz, 1/3 s (not used to estimate)", fr1, estimated, dt);
  }
  std::printf("CLAIM without a shared part the 1/3 s motions on one keyframe are under-confident at 30 Hz: NEES %.2f "
              "(%d motions) against %.2f for the others\n",
              none.shared.mean, none.shared.samples, none.other.mean);
  EXPECT_LT(none.shared.mean, 0.8 * none.other.mean);
  std::printf("CLAIM the built-in fraction is the estimate: %.3f against %.3f\n", built_in, estimated);
  EXPECT_NEAR(built_in, estimated, 0.05);
  std::printf("CLAIM at it the others are unchanged (%.2f) and the 1 Hz worlds' 1 s motions barely move: %.2f -> %.2f "
              "(%d of %d motions shared); 30 Hz 1 s motions %.2f (shared) / %.2f\n",
              fitted.other.mean, slow_0.shared.mean, slow_f.shared.mean, slow_f.shared.samples,
              slow_f.shared.samples + slow_f.other.samples, fast_1s.shared.mean, fast_1s.other.mean);
  EXPECT_NEAR(fitted.other.mean, none.other.mean, 1e-9);
}

/// The keyframe edges of VO runs (each keyframe's pose measured against its parent's) against the truth: their mean
/// NEES, and the correlation, per axis of the whitened errors, between an edge and its parent's edge.
struct EdgeStudy {
  int edges = 0, pairs = 0;
  double mean_nees = 0;
  Vec6 correlation = Vec6::Zero();
};
EdgeStudy keyframe_edges(const std::vector<VoOnData>& runs) {
  EdgeStudy out;
  Vec6 ab = Vec6::Zero(), aa = Vec6::Zero(), bb = Vec6::Zero();
  for (const VoOnData& d : runs) {
    std::map<int, Timestamp> stamp;
    std::map<int, ChainLink> edge;  // keyframe id -> its edge from its parent
    for (const VoFrameResult& f : d.vo.frames)
      if (f.ok() && f.link.becomes_keyframe >= 0) {
        stamp[f.link.becomes_keyframe] = f.t;
        if (f.link.keyframe >= 0) edge[f.link.becomes_keyframe] = f.link;
      }
    std::map<int, Vec6> white;  // the edge's error whitened by its covariance (L⁻¹ e, Σ = L Lᵀ)
    for (const auto& [id, link] : edge) {
      const auto a = interpolate_pose(d.ds.groundtruth->poses, stamp[link.keyframe], 50'000'000);
      const auto b = interpolate_pose(d.ds.groundtruth->poses, stamp[id], 50'000'000);
      if (!a || !b) continue;
      const Vec6 e = link.T_kf_c.boxminus(to_pose(*a).inverse() * to_pose(*b));
      const Eigen::LLT<Mat6> llt(link.cov_kf_c);
      if (llt.info() != Eigen::Success) continue;
      white[id] = llt.matrixL().solve(e);
      out.mean_nees += white[id].squaredNorm();
      ++out.edges;
    }
    for (const auto& [id, link] : edge) {
      if (!white.count(id) || !white.count(link.keyframe)) continue;
      const Vec6 &parent = white[link.keyframe], &child = white[id];
      ab += parent.cwiseProduct(child), aa += parent.cwiseAbs2(), bb += child.cwiseAbs2();
      ++out.pairs;
    }
  }
  out.mean_nees /= std::max(1, out.edges);
  out.correlation = ab.array() / (aa.array() * bb.array()).sqrt();
  return out;
}

TEST(VoDepthError, KeyframeEdgesAt30HzAreOverConfidentAndAntiCorrelated) {
  // Why the motions from a keyframe stay over-confident at 30 Hz with the keyframe's shared error (NEES 12 at 1/3 s,
  // 21 at 1 s; README "The keyframe's shared error"): the keyframe edges themselves.
  const std::vector<VoOnData> fast = vo_on_paper_worlds(30), slow = vo_on_paper_worlds(1);
  std::vector<std::pair<std::string, EdgeStudy>> rows{{"30 Hz worlds (9)", keyframe_edges(fast)},
                                                      {"1 Hz worlds (9)", keyframe_edges(slow)}};
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (fs::exists(root)) rows.push_back({"fr1_xyz", keyframe_edges({run_vo(root)})});
  std::printf("\n| data | keyframe edges | mean edge NEES | correlation with the parent edge, whitened: dp x y z, dθ x y z |\n"
              "|---|---|---|---|\n");
  for (const auto& [name, e] : rows)
    std::printf("| %s | %d (%d pairs) | %.2f | %.2f %.2f %.2f, %.2f %.2f %.2f |\n", name.c_str(), e.edges, e.pairs,
                e.mean_nees, e.correlation[0], e.correlation[1], e.correlation[2], e.correlation[3],
                e.correlation[4], e.correlation[5]);
  const EdgeStudy &f30 = rows[0].second, &f1 = rows[1].second;
  std::printf("CLAIM at 30 Hz the keyframe edges are over-confident (NEES %.1f) and each is anti-correlated with its "
              "parent's (%.2f .. %.2f): the error of a keyframe's pose comes back with the opposite sign in the next "
              "edge (as if each edge were measured against more than its parent: the refinement uses the nearest "
              "keyframes' points; not proven); at 1 Hz NEES %.1f, correlation %.2f .. %.2f\n",
              f30.mean_nees, f30.correlation.minCoeff(), f30.correlation.maxCoeff(), f1.mean_nees,
              f1.correlation.minCoeff(), f1.correlation.maxCoeff());
  EXPECT_GT(f30.mean_nees, 10.0);
  EXPECT_LT(f30.correlation.maxCoeff(), -0.15);
  EXPECT_LT(f1.mean_nees, 8.0);
  EXPECT_GT(f1.correlation.minCoeff(), f30.correlation.maxCoeff());
}
}  // namespace
}  // namespace vinav

namespace vinav {
namespace {

// The per-frame disparity error carried by the VO's covariance (CameraModel::frame_disparity_sigma, the chain's
// depth-field terms): on the worlds rendered with that error (as a disparity error, and matched at the median depth),
// the camera told the σ they were rendered with; then on fr1_xyz with config/cameras/tum_fr1.yaml, whose σ were
// measured on its own depth images without ground truth (ResidualStructureWithoutGroundTruth). The white part keeps
// vo.covariance_scale.
struct FieldRow {
  NeesAt white, field;
  double err_mm = 0, sigma_white_mm = 0, sigma_field_mm = 0;  ///< medians over the 1 s motions: |dp|, √tr Σ_pp
};
FieldRow with_and_without_field(const std::vector<fs::path>& data, const CameraModel& told) {
  std::vector<VoOnData> white, field;
  for (const fs::path& d : data) {
    white.push_back(run_vo(d));
    field.push_back(run_vo(d, told));
  }
  FieldRow r;
  const double f = VoOptions{}.covariance_scale;
  r.white = nees_at(white, f);
  r.field = nees_at(field, f);
  std::vector<double> err, sw, sf;
  for (size_t i = 0; i < data.size(); ++i) {
    std::vector<RelativeNeesSample> a, b;
    vo_consistency(white[i].vo.frames, white[i].ds.groundtruth->poses, 1.0, 1.0, 0.05, false, &a);
    vo_consistency(field[i].vo.frames, field[i].ds.groundtruth->poses, 1.0, 1.0, 0.05, false, &b);
    for (const RelativeNeesSample& x : a) {
      err.push_back(1e3 * x.error.head<3>().norm());
      sw.push_back(1e3 * std::sqrt(x.cov.topLeftCorner<3, 3>().trace()));
    }
    for (const RelativeNeesSample& x : b) sf.push_back(1e3 * std::sqrt(x.cov.topLeftCorner<3, 3>().trace()));
  }
  r.err_mm = median(err), r.sigma_white_mm = median(sw), r.sigma_field_mm = median(sf);
  return r;
}

TEST(VoDepthError, DepthFieldTermOnWorldsWithTheErrorCheckedOnFr1) {
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (!fs::exists(root)) GTEST_SKIP() << "no " << root;
  std::printf("\n| data | 1 s rel NEES (in band): white only -> with the depth-field terms | abs NEES (in band) | "
              "median 1 s error vs σ (mm): white -> with |\n|---|---|---|---|\n");
  const auto print = [](const char* name, const FieldRow& r) {
    std::printf("| %s | %.1f (%.0f %%) -> %.1f (%.0f %%) | %.1f (%.0f %%) -> %.1f (%.0f %%) | %.1f: %.1f -> %.1f |\n",
                name, r.white.rel, 100 * r.white.rel_in, r.field.rel, 100 * r.field.rel_in, r.white.abs,
                100 * r.white.abs_in, r.field.abs, 100 * r.field.abs_in, r.err_mm, r.sigma_white_mm, r.sigma_field_mm);
  };
  std::vector<FieldRow> worlds;
  for (const double scale : {1.0, kMatchedAtMedianDepth}) {
    const sim::RenderOptions render = with_frame_disparity_error(scale);
    CameraModel told = fr1_camera_white();
    told.frame_disparity_sigma = {render.frame_disparity_offset_sigma, render.frame_disparity_tilt_x_sigma,
                                  render.frame_disparity_tilt_y_sigma};
    std::vector<fs::path> data;
    for (const char* path : {"line", "ellipse", "polygon"})
      for (int seed = 1; seed <= 3; ++seed) data.push_back(sim_world(path, 1, seed, render, scale == 1.0 ? "_fde" : "_fdm"));
    worlds.push_back(with_and_without_field(data, told));
    print(scale == 1.0 ? "9 worlds (1 Hz) with the disparity error, told its σ"
                       : "9 worlds with the error matched at the median depth, told its σ",
          worlds.back());
  }
  const FieldRow real = with_and_without_field({root}, fr1_camera());
  print("fr1_xyz, tum_fr1.yaml's σ (measured without ground truth)", real);

  for (const FieldRow& w : worlds) {
    EXPECT_LT(w.field.rel, w.white.rel);
    EXPECT_LT(w.field.abs, w.white.abs);
  }
  std::printf(
      "CLAIM on the worlds told the error they were rendered with, the terms lower the NEES but do not make it "
      "consistent: relative %.0f -> %.0f and %.1f -> %.1f (the linear shift is small beside what the error does to "
      "these VO runs)\n",
      worlds[0].white.rel, worlds[0].field.rel, worlds[1].white.rel, worlds[1].field.rel);
  EXPECT_GT(worlds[1].field.rel, 14.45);
  std::printf("CLAIM on fr1_xyz they halve the NEES (relative %.0f -> %.0f, absolute %.0f -> %.0f), which stays far "
              "above 6: σ %.1f -> %.1f mm against a median error of %.1f mm\n",
              real.white.rel, real.field.rel, real.white.abs, real.field.abs, real.sigma_white_mm, real.sigma_field_mm,
              real.err_mm);
  EXPECT_LT(real.field.rel, 0.7 * real.white.rel);
  EXPECT_LT(real.field.abs, 0.7 * real.white.abs);
  EXPECT_GT(real.field.rel, 100.0);
}

/// The last good frame's run-time estimate of the frames' error variance against the covariance (frame_jitter.h).
double jitter_ratio(const VoRunResult& vo) {
  double r = 1.0;
  for (const VoFrameResult& f : vo.frames)
    if (f.ok()) r = f.stats.jitter_ratio;
  return r;
}

// The run-time check of the covariance by the frames' own error (vo.jitter_min_ratio, no ground truth): what it reads
// on the 30 Hz simulated worlds (where the covariance is right) and on fr1_xyz, and what its scale does to the NEES
// against the ground truth there.
TEST(VoDepthError, FrameJitterCheckOnWorldsAndFr1) {
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (!fs::exists(root)) GTEST_SKIP() << "no " << root;
  std::printf("\n| data | jitter ratio (seen / predicted variance) | applied |\n|---|---|---|\n");
  double sim_max = 0;
  for (const char* path : {"line", "ellipse", "polygon"})
    for (int seed = 1; seed <= 3; ++seed) {
      RunConfig o = default_run_config("default");
      o.pipeline.camera = fr1_camera_white();
      const VoRunResult vo =
          run_visual_odometry_on(load_tum_dataset(sim_world(path, 30, seed, sim::RenderOptions{}, "")).frames, o);
      const double r = jitter_ratio(vo);
      sim_max = std::max(sim_max, r);
      std::printf("| %s 30 Hz seed %d | %.2f | %s |\n", path, seed, r, r >= VoOptions{}.jitter_min_ratio ? "yes" : "no");
    }
  const TumDataset ds = load_tum_dataset(root);
  RunConfig o = default_run_config("default");
  o.pipeline.camera = fr1_camera();
  const VoRunResult on = run_visual_odometry_on(ds.frames, o);
  o.pipeline.vo.jitter_min_ratio = 0;
  const VoRunResult off = run_visual_odometry_on(ds.frames, o);
  const VoConsistency c_on = vo_consistency(on.frames, ds.groundtruth->poses, 1.0, 1.0),
                      c_off = vo_consistency(off.frames, ds.groundtruth->poses, 1.0, 1.0);
  std::printf("| fr1_xyz (tum_fr1.yaml) | %.2f | yes, from the %s s frame |\n", jitter_ratio(on),
              [&] {
                for (const VoFrameResult& f : on.frames)
                  if (f.stats.jitter_scale != 1.0) return format_ns_as_seconds(f.t - ds.frames.front().t_rgb);
                return std::string("-");
              }().c_str());
  std::printf("fr1_xyz NEES against the ground truth without -> with the check: 1 s relative %.1f (%.0f %%) -> %.1f "
              "(%.0f %%), absolute %.1f (%.0f %%) -> %.1f (%.0f %%)\n",
              c_off.relative.mean, 100 * c_off.relative.inside_band, c_on.relative.mean,
              100 * c_on.relative.inside_band, c_off.absolute.mean, 100 * c_off.absolute.inside_band,
              c_on.absolute.mean, 100 * c_on.absolute.inside_band);
  std::printf("CLAIM on the simulated worlds the check reads the covariance as right (ratio at most %.2f, below %.1f: "
              "left alone, their VO unchanged)\n",
              sim_max, VoOptions{}.jitter_min_ratio);
  EXPECT_LT(sim_max, VoOptions{}.jitter_min_ratio);
  std::printf("CLAIM on fr1_xyz it reads the frames' error %.0fx the predicted variance, and its scale lowers the NEES "
              "against the ground truth (which it never sees) %.0f -> %.0f\n",
              jitter_ratio(on), c_off.relative.mean, c_on.relative.mean);
  EXPECT_GT(jitter_ratio(on), 5.0);
  EXPECT_LT(c_on.relative.mean, 0.5 * c_off.relative.mean);
  EXPECT_LT(c_on.absolute.mean, 0.7 * c_off.absolute.mean);
}

}  // namespace
}  // namespace vinav
