// Visual odometry on the committed 20-frame fr1_xyz excerpt, and its failure cases.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>
#include <random>

#include "test_utils.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/frontend/absolute_orientation.h"
#include "vinav/frontend/feature_factory.h"
#include "vinav/frontend/rgbd_images.h"
#include "vinav/frontend/visual_odometry.h"
#include "vinav/sensors/association.h"
#include "vinav/sensors/time.h"
#include "vinav/sensors/tum_dataset.h"

namespace vinav {
namespace {

CameraModel fr1() { return tum_fr1_camera("tum_fr1"); }

/// ATE RMSE (m) of the estimate as evaluate_ate.py computes it (vinav_metrics), and the number of pairs.
double ate_rmse(const TumTrajectory& gt, const std::vector<StampedPose>& est, int* pairs) {
  const AteResult ate = compute_ate(gt.poses, est, AlignMode::SE3, 0.02);
  *pairs = ate.pairs();
  return ate.trans.rmse;
}

struct VoRun {
  std::vector<VoFrameResult> results;
  std::vector<StampedPose> poses;
};

/// How the depth image's stamp is given to the VO.
enum class DepthStamp { None, SameAsColour, Own };

VoRun run_vo(const TumDataset& ds, VoOptions o, size_t max_frames = 1000, DepthStamp depth_stamp = DepthStamp::None) {
  VisualOdometry vo(fr1(), o, make_feature_extractor(FeatureOptions{}));
  VoRun r;
  for (size_t i = 0; i < std::min(max_frames, ds.frames.size()); ++i) {
    const RgbdFrame& frame = ds.frames[i];
    const std::optional<Timestamp> t_depth = depth_stamp == DepthStamp::None           ? std::nullopt
                                             : depth_stamp == DepthStamp::SameAsColour ? std::optional(frame.t_rgb)
                                                                                       : std::optional(frame.t_depth);
    r.results.push_back(vo.process(frame.t_rgb, load_rgb(frame), load_depth(frame), t_depth));
    if (r.results.back().ok()) r.poses.push_back({frame.t_rgb, r.results.back().absolute.q, r.results.back().absolute.p});
  }
  return r;
}

class VoOnExcerpt : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { ds_ = new TumDataset(load_tum_dataset(test::data_path("tum_fr1_xyz_20"))); }
  static void TearDownTestSuite() { delete ds_; }
  static TumDataset* ds_;
};
TumDataset* VoOnExcerpt::ds_ = nullptr;

TEST_F(VoOnExcerpt, DefaultStaysWithinOneCentimetreOfGroundtruth) {
  ASSERT_EQ(ds_->frames.size(), 20u);
  ASSERT_TRUE(ds_->groundtruth.has_value());
  const VoRun r = run_vo(*ds_, VoOptions{});
  ASSERT_EQ(r.poses.size(), 20u) << "every frame should track";
  int pairs = 0;
  const double ate = ate_rmse(*ds_->groundtruth, r.poses, &pairs);
  EXPECT_EQ(pairs, 20);
  EXPECT_LT(ate, 0.010) << "ATE " << ate;
  std::cout << "default VO on tum_fr1_xyz_20: ATE RMSE " << ate * 100 << " cm over " << pairs << " pairs\n";
  // Per-frame contract: absolute stamps, finite PD cov; a relative motion from the last frame that emitted one, once
  // relative_interval_s (0.33 s: every 10th frame at 30 Hz) has passed, consistent with the two absolute poses.
  size_t ref = 0, emitted = 0, last_emitting = 0;
  for (size_t i = 0; i < r.results.size(); ++i) {
    const VoFrameResult& f = r.results[i];
    EXPECT_TRUE(f.absolute.is_absolute());
    EXPECT_TRUE(f.absolute.cov.allFinite());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(f.absolute.cov).eigenvalues().minCoeff(), 0.0);
    EXPECT_GT(f.stats.keypoints, 100);
    EXPECT_GE(f.stats.ms_total, f.stats.ms_detect);
    // Its own share (zero for a keyframe or the root) and the motion from the frame before (none for the root).
    ASSERT_TRUE(f.absolute.cov_own.has_value()) << "frame " << i;
    EXPECT_EQ(f.stats.keyframe, f.absolute.cov_own->isZero(0.0)) << "frame " << i;
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat6>(f.absolute.cov - *f.absolute.cov_own).eigenvalues().minCoeff(),
              -1e-15 * f.absolute.cov.norm());
    EXPECT_EQ(f.absolute.cov_motion.has_value(), i > 0) << "frame " << i;
    if (i == 0) {
      EXPECT_FALSE(f.has_relative);
      EXPECT_TRUE(f.stats.keyframe);
      continue;
    }
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(*f.absolute.cov_motion).eigenvalues().minCoeff(), 0.0);
    const double since_ref_s = (f.t - r.results[ref].t) * 1e-9;
    EXPECT_EQ(f.has_relative, since_ref_s >= 0.329) << "frame " << i << ", " << since_ref_s << " s after the last";
    if (f.has_relative) {
      EXPECT_EQ(f.relative.t_ref, r.results[ref].t);
      const Pose prev(r.results[ref].absolute.q, r.results[ref].absolute.p), cur(f.absolute.q, f.absolute.p);
      const Pose rel = prev.inverse() * cur;
      EXPECT_LT((rel.p - f.relative.p).norm(), 1e-9);
      EXPECT_TRUE(f.relative.cov.allFinite());
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(f.relative.cov).eigenvalues().minCoeff(), 0.0);
      ref = last_emitting = i;
      ++emitted;
    }
    EXPECT_GT(f.stats.inliers, 30);
    EXPECT_TRUE(f.stats.refined);
    EXPECT_LT(f.stats.rmse_px, 2.5);
    // Keyframe chain: the absolute covariance is the reference keyframe's composed with the frame-to-keyframe one,
    // never smaller than the keyframe's; the relative motion's covariance is not the absolute one re-expressed.
    ASSERT_GE(f.link.keyframe, 0);
    EXPECT_GE(f.absolute.cov.trace(), 0.999 * r.results[0].absolute.cov.trace());
  }
  EXPECT_EQ(emitted, 2u) << "the 20 frames span 0.74 s: motions 0 -> 9 (0.34 s) and 9 -> 17 (0.33 s)";
  // Uncertainty accumulates along the chain: the last frame is less certain than the second.
  auto position_variance = [](const Mat6& c) { return c.topLeftCorner<3, 3>().trace(); };
  const double last_abs = position_variance(r.results.back().absolute.cov);
  EXPECT_GT(last_abs, position_variance(r.results[1].absolute.cov));
  EXPECT_LT(position_variance(r.results[last_emitting].relative.cov), last_abs);
}

TEST_F(VoOnExcerpt, DepthInstantCompensationOnlyActsWhenTheStampsDiffer) {
  // Equal stamps (simulated worlds) or none: the same poses bit for bit. The excerpt's own depth stamps (1-17 ms
  // before colour): the points move, so the poses change, and tracking stays as good.
  const size_t n = 8;  // the compensation starts at the third frame (a velocity needs two)
  VoOptions on;
  on.depth_time_compensation = true;
  const VoRun none = run_vo(*ds_, on, n);
  const VoRun same = run_vo(*ds_, on, n, DepthStamp::SameAsColour);
  const VoRun own = run_vo(*ds_, on, n, DepthStamp::Own);
  VoOptions off;
  const VoRun own_off = run_vo(*ds_, off, n, DepthStamp::Own);
  ASSERT_EQ(none.poses.size(), n);
  ASSERT_EQ(same.poses.size(), n);
  ASSERT_EQ(own.poses.size(), n);
  ASSERT_EQ(own_off.poses.size(), n);
  double moved = 0;
  for (size_t i = 0; i < none.poses.size(); ++i) {
    EXPECT_EQ(none.poses[i].p, same.poses[i].p) << i;
    EXPECT_EQ(none.poses[i].p, own_off.poses[i].p) << i;
    moved = std::max(moved, (none.poses[i].p - own.poses[i].p).norm());
  }
  EXPECT_GT(moved, 1e-5) << "the depth stamps must reach the geometry";
  int pairs = 0;
  EXPECT_LT(ate_rmse(*ds_->groundtruth, own.poses, &pairs), 0.010);
}

TEST_F(VoOnExcerpt, FrameToFrameTracksToo) {
  VoOptions o;
  o.mode = VoMode::FrameToFrame;
  const VoRun r = run_vo(*ds_, o, 10);
  ASSERT_EQ(r.poses.size(), 10u);
  int pairs = 0;
  EXPECT_LT(ate_rmse(*ds_->groundtruth, r.poses, &pairs), 0.02);
  for (const auto& f : r.results) EXPECT_TRUE(f.stats.keyframe);
}

TEST_F(VoOnExcerpt, BlankImageAndMissingDepthFailWithReasonAndTheRunGoesOn) {
  FeatureOptions f;
  VoOptions every_frame;
  every_frame.relative_interval_s = 0;  // a relative motion from every good frame: the one across the failures
  VisualOdometry vo(fr1(), every_frame, make_feature_extractor(f));
  const auto& fr = ds_->frames;
  ASSERT_TRUE(vo.process(fr[0].t_rgb, load_rgb(fr[0]), load_depth(fr[0])).ok());
  const Pose after_first = vo.pose();
  // A blank image.
  const cv::Mat blank(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  VoFrameResult r = vo.process(fr[1].t_rgb, blank, load_depth(fr[1]));
  EXPECT_EQ(r.absolute.status, PoseMeasurement::Status::TooFewMatches);
  EXPECT_NE(r.absolute.reason.find("no features"), std::string::npos) << r.absolute.reason;
  EXPECT_FALSE(r.has_relative);
  EXPECT_TRUE(r.absolute.p.allFinite());
  EXPECT_EQ(r.absolute.p, after_first.p);  // the last good pose
  // No valid depth anywhere.
  r = vo.process(fr[2].t_rgb, load_rgb(fr[2]), cv::Mat(480, 640, CV_32F, cv::Scalar(0.0f)));
  EXPECT_EQ(r.absolute.status, PoseMeasurement::Status::NoDepth);
  EXPECT_NE(r.absolute.reason.find("depth"), std::string::npos);
  EXPECT_GT(r.stats.keypoints, 0);
  // An empty colour image.
  r = vo.process(fr[3].t_rgb, cv::Mat(), load_depth(fr[3]));
  EXPECT_EQ(r.absolute.status, PoseMeasurement::Status::ImageError);
  // The run goes on from the last good pose: the next real frame tracks, relative to frame 0.
  r = vo.process(fr[4].t_rgb, load_rgb(fr[4]), load_depth(fr[4]));
  ASSERT_TRUE(r.ok()) << r.absolute.reason;
  ASSERT_TRUE(r.has_relative);
  EXPECT_EQ(r.relative.t_ref, fr[0].t_rgb);
}

/// A textured image unrelated to the scene (fixed seed): it has features, none of which match the map.
cv::Mat unrelated_image(int seed) {
  cv::Mat img(480, 640, CV_8UC3);
  cv::RNG rng(static_cast<uint64_t>(seed));
  rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::GaussianBlur(img, img, cv::Size(0, 0), 2.0);
  return img;
}

TEST_F(VoOnExcerpt, LostTrackingAfterAGapRestartsANewSegmentAtTheLastPose) {
  VoOptions o;
  o.relative_interval_s = 0;  // the first motion of the new segment comes 0.1 s after it
  VisualOdometry vo(fr1(), o, make_feature_extractor(FeatureOptions{}));
  const auto& fr = ds_->frames;
  ASSERT_TRUE(vo.process(fr[0].t_rgb, load_rgb(fr[0]), load_depth(fr[0])).ok());
  ASSERT_TRUE(vo.process(fr[1].t_rgb, load_rgb(fr[1]), load_depth(fr[1])).ok());
  const Pose last = vo.pose();
  // Three seconds later (an outage) the camera sees something the map does not know.
  const Timestamp t_lost = fr[1].t_rgb + 3'000'000'000LL;
  const cv::Mat elsewhere = unrelated_image(7), depth = load_depth(fr[1]);
  VoFrameResult r = vo.process(t_lost, elsewhere, depth);
  ASSERT_TRUE(r.ok()) << r.absolute.reason;
  EXPECT_TRUE(r.stats.restarted);
  EXPECT_TRUE(r.stats.keyframe);
  EXPECT_FALSE(r.has_relative) << "no motion is known across the loss";
  EXPECT_TRUE(r.absolute.new_segment);
  EXPECT_TRUE(r.absolute.reason.empty());
  EXPECT_EQ(r.absolute.p, last.p);
  EXPECT_EQ(vo.map().size(), 1);
  EXPECT_EQ(vo.restarts(), 1);
  EXPECT_TRUE(r.absolute.cov.allFinite());
  // The new segment tracks: the same view 0.1 s later is at rest relative to the restart frame.
  r = vo.process(t_lost + 100'000'000LL, elsewhere, depth);
  ASSERT_TRUE(r.ok()) << r.absolute.reason;
  EXPECT_FALSE(r.stats.restarted);
  EXPECT_FALSE(r.absolute.new_segment);
  ASSERT_TRUE(r.has_relative);
  EXPECT_EQ(r.relative.t_ref, t_lost);
  EXPECT_LT(r.relative.p.norm(), 1e-3);
  EXPECT_LT((r.absolute.p - last.p).norm(), 1e-3);
}

TEST_F(VoOnExcerpt, RestartAfterFailuresInARowOrNever) {
  const auto& fr = ds_->frames;
  const cv::Mat depth = load_depth(fr[1]);
  auto failures_before_restart = [&](VoOptions o) {
    VisualOdometry vo(fr1(), o, make_feature_extractor(FeatureOptions{}));
    EXPECT_TRUE(vo.process(fr[0].t_rgb, load_rgb(fr[0]), load_depth(fr[0])).ok());
    for (int k = 1; k <= 5; ++k) {
      // 30 Hz: no gap in time, only failures (each view unrelated to the others).
      const VoFrameResult r = vo.process(fr[0].t_rgb + k * 33'000'000LL, unrelated_image(k), depth);
      if (r.stats.restarted) return k;
      EXPECT_FALSE(r.ok());
    }
    return 0;
  };
  VoOptions o;
  EXPECT_EQ(failures_before_restart(o), 3);  // the third failure in a row restarts
  o.restart_after_failures = 0;
  EXPECT_EQ(failures_before_restart(o), 0);  // never
  VoOptions bad;
  bad.restart_min_points = 2;
  EXPECT_FALSE(bad.IsValid(nullptr));
}

/// An extractor that returns fixed features: lets a test control the geometry exactly.
class FixedExtractor final : public FeatureExtractor {
 public:
  explicit FixedExtractor(FeatureSet set) : set_(std::move(set)) {}
  FeatureSet extract(const cv::Mat&) const override { return set_; }
  std::string name() const override { return "fixed"; }

 private:
  FeatureSet set_;
};

TEST(VisualOdometry, CollinearPointsAreDegenerateNotACrash) {
  // 60 distinct descriptors at keypoints along one image row, all at the same depth: the 3-D points are collinear.
  FeatureSet set;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 1);
  set.descriptors.create(60, 32, CV_32F);
  for (int i = 0; i < 60; ++i) {
    set.keypoints.emplace_back(40.f + 9.f * i, 240.f, 4.f);
    for (int k = 0; k < 32; ++k) set.descriptors.at<float>(i, k) = u(rng);
  }
  VisualOdometry vo(fr1(), VoOptions{}, std::make_unique<FixedExtractor>(set));
  const cv::Mat image(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat depth(480, 640, CV_32F, cv::Scalar(2.0f));
  ASSERT_TRUE(vo.process(0, image, depth).ok());
  const VoFrameResult r = vo.process(33'000'000, image, depth);
  EXPECT_EQ(r.absolute.status, PoseMeasurement::Status::Degenerate);
  EXPECT_NE(r.absolute.reason.find("collinear"), std::string::npos) << r.absolute.reason;
  EXPECT_TRUE(r.absolute.p.allFinite() && r.absolute.q.coeffs().allFinite() && r.absolute.cov.allFinite());
}

TEST(VisualOdometry, OptionsValidate) {
  test::expect_options_validation<VoOptions>(
      {{"local_keyframes", [](VoOptions& o) { o.local_keyframes = 0; }},
       {"min_inliers", [](VoOptions& o) { o.ransac.min_inliers = 1; }},
       {"keyframe_shared_fraction", [](VoOptions& o) { o.keyframe_shared_fraction = 1.0; }}});
  VoOptions o;
  o.ransac.min_inliers = 1;
  // The constructor's reason names the key under its section, as RunConfig does ("vo.ransac.min_inliers: ...").
  const auto construction_error = [](const CameraModel& camera, const VoOptions& options) {
    try {
      VisualOdometry vo(camera, options, make_feature_extractor(FeatureOptions{}));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(construction_error(fr1(), o).rfind("vo.ransac.min_inliers: ", 0), 0u) << construction_error(fr1(), o);
  CameraModel bad_camera = fr1();
  bad_camera.fx = -1;
  EXPECT_EQ(construction_error(bad_camera, VoOptions{}).rfind("camera.fx: ", 0), 0u)
      << construction_error(bad_camera, VoOptions{});
  EXPECT_THROW(VisualOdometry(fr1(), VoOptions{}, nullptr), std::invalid_argument);
  VoMode m;
  EXPECT_TRUE(parse_vo_mode("frame_to_frame", &m));
  EXPECT_EQ(m, VoMode::FrameToFrame);
  EXPECT_FALSE(parse_vo_mode("loop_closure", &m));
}

}  // namespace
}  // namespace vinav
