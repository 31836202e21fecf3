// Sparse RGB-D visual odometry (frame-to-keyframe with reprojection refinement, or frame-to-frame).
#include "vinav/frontend/visual_odometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/core/hal/hal.hpp>
#include <stdexcept>

#include "vinav/frontend/depth_field.h"
#include "vinav/frontend/pose_covariance.h"
#include "vinav/sensors/enum_names.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/time.h"

namespace vinav {

namespace {
constexpr EnumName<VoMode> kVoModeNames[] = {{VoMode::FrameToKeyframe, "frame_to_keyframe"},
                                             {VoMode::FrameToFrame, "frame_to_frame"}};
}  // namespace

bool parse_vo_mode(const std::string& name, VoMode* mode) { return parse_enum_name(kVoModeNames, name, mode); }

const char* to_string(VoMode mode) { return enum_to_name(kVoModeNames, mode); }

std::vector<std::string> vo_mode_names() { return enum_value_names(kVoModeNames); }

bool VoOptions::IsValid(std::string* error) const {
  // The one place of the VO's ranges; members' reasons come under their keys ("ransac.confidence: ...").
  return FieldCheck(error)
      .number("matching.ratio", matching.ratio, Bounds::open_closed(0.0, 1.0))
      .member("depth", depth)
      .member("ransac", ransac)
      .number("pixel_sigma", pixel_sigma, Bounds::positive())
      .number("covariance_scale", covariance_scale, Bounds::positive())
      .number("keyframe_shared_fraction", keyframe_shared_fraction, Bounds::closed_open(0.0, 1.0))
      .number("jitter_min_ratio", jitter_min_ratio, Bounds::non_negative())
      .member("refinement", refinement)
      .integer("local_keyframes", local_keyframes, 1, 1000)
      .number("guided_initial_radius_px", guided_initial_radius_px, Bounds::non_negative(), "0 = off")
      .integer("guided_initial_min_inliers", guided_initial_min_inliers, 3, 1000000)
      .number("guided_radius_px", guided_radius_px, Bounds::positive())
      .number("guided_ratio", guided_ratio, Bounds::open_closed(0.0, 1.0))
      .number("guided_distance_factor", guided_distance_factor, Bounds::positive())
      .number("rotation_weight_m_per_rad", rotation_weight_m_per_rad, Bounds::non_negative())
      .number("keyframe_translation_m", keyframe_translation_m, Bounds::positive())
      .number("keyframe_rotation_rad", keyframe_rotation_rad, Bounds::positive())
      .integer("keyframe_min_inliers", keyframe_min_inliers, 0, 1000000)
      .number("keyframe_min_inlier_ratio", keyframe_min_inlier_ratio, Bounds::closed_open(0.0, 1.0))
      .integer("max_keyframes", max_keyframes, 0, 100000000)
      .integer("restart_after_failures", restart_after_failures, 0, 1000000)
      .number("restart_after_s", restart_after_s, Bounds::non_negative(), "0 = never")
      .integer("restart_min_points", restart_min_points, 3, 1000000)
      .number("relative_interval_s", relative_interval_s, Bounds::non_negative(), "0 = every frame")
      .ok();
}

namespace {

using Clock = std::chrono::steady_clock;

/// Uniform grid over the undistorted keypoints of the current frame, for radius queries. The cells are stored row
/// by row in one array with each keypoint's position beside its index, so a query walks one contiguous range per
/// row of cells and never touches the (large, scattered) KeypointGeometry of a keypoint outside the radius.
class KeypointGrid {
 public:
  KeypointGrid(const std::vector<KeypointGeometry>& g, double cell) : cell_(cell) {
    if (g.empty()) return;
    double u_min = g[0].uv.x(), u_max = u_min, v_min = g[0].uv.y(), v_max = v_min;
    for (const auto& k : g) {
      u_min = std::min(u_min, k.uv.x()), u_max = std::max(u_max, k.uv.x());
      v_min = std::min(v_min, k.uv.y()), v_max = std::max(v_max, k.uv.y());
    }
    u0_ = u_min, v0_ = v_min;
    cols_ = static_cast<int>((u_max - u_min) / cell_) + 1;
    rows_ = static_cast<int>((v_max - v_min) / cell_) + 1;
    // Counting sort by cell; within a cell, keypoints keep increasing index.
    std::vector<size_t> cell_index(g.size());
    start_.assign(static_cast<size_t>(cols_) * rows_ + 1, 0);
    for (size_t i = 0; i < g.size(); ++i) {
      cell_index[i] = index(cell_of(g[i].uv.x() - u0_), cell_of(g[i].uv.y() - v0_));
      ++start_[cell_index[i] + 1];
    }
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    std::vector<int> next(start_.begin(), start_.end() - 1);
    entries_.resize(g.size());
    for (size_t i = 0; i < g.size(); ++i) entries_[next[cell_index[i]]++] = {g[i].uv, static_cast<int>(i)};
  }
  /// Calls f(i) for every keypoint i within r of uv, cell row by cell row, cells left to right, by index in a cell.
  template <typename F>
  void for_each_near(const Eigen::Vector2d& uv, double r, F&& f) const {
    if (entries_.empty()) return;
    const double r2 = r * r;
    const int c0 = std::max(0, cell_of(uv.x() - r - u0_)), c1 = std::min(cols_ - 1, cell_of(uv.x() + r - u0_));
    const int r0 = std::max(0, cell_of(uv.y() - r - v0_)), r1 = std::min(rows_ - 1, cell_of(uv.y() + r - v0_));
    if (c0 > c1) return;
    for (int rr = r0; rr <= r1; ++rr)
      for (int k = start_[index(c0, rr)], end = start_[index(c1, rr) + 1]; k < end; ++k)
        if ((entries_[k].uv - uv).squaredNorm() <= r2) f(entries_[k].index);
  }

 private:
  struct Entry {
    Eigen::Vector2d uv;
    int index;
  };
  int cell_of(double x) const { return static_cast<int>(std::floor(x / cell_)); }
  size_t index(int c, int r) const { return static_cast<size_t>(r) * cols_ + c; }
  double cell_, u0_ = 0, v0_ = 0;
  int cols_ = 0, rows_ = 0;
  std::vector<int> start_;  // cell c holds entries_[start_[c]] … entries_[start_[c + 1] − 1]
  std::vector<Entry> entries_;
};

/// Matches the world points of a keyframe to the current keypoints near their projection at T_c_w: the best
/// descriptor among the keypoints within radius, kept when below gate and better than ratio × the second best;
/// one keyframe point per current keypoint (the closest descriptor wins). DMatch: queryIdx = current keypoint,
/// trainIdx = keyframe keypoint.
std::vector<cv::DMatch> guided_match(const Keyframe& kf, const Pose& T_c_w, const FeatureSet& features,
                                     const std::vector<KeypointGeometry>& geom, const KeypointGrid& grid,
                                     const CameraModel& camera, double radius, double ratio, double gate,
                                     double min_depth, std::vector<std::pair<double, int>>* claim) {
  constexpr double kNone = 1e300;  // no candidate (yet)
  claim->assign(geom.size(), std::make_pair(kNone, -1));
  // descriptor_distance's float path: cv::hal::normL2Sqr_, then the square root in double.
  const bool float_l2 = features.norm_type != cv::NORM_HAMMING && features.descriptors.depth() == CV_32F;
  const int dim = features.descriptors.cols;
  for (size_t i = 0; i < kf.geometry.size(); ++i) {
    if (!kf.geometry[i].has_depth) continue;
    const Vec3 xc = T_c_w * kf.x_w[i];
    if (xc.z() < min_depth) continue;
    const Eigen::Vector2d uv = camera.project(xc);
    // The best and second best candidates by a key that orders them as their distance does: float descriptors
    // compare by the squared distance (the square root only of the two kept, the same values descriptor_distance
    // gives), the others by descriptor_distance itself.
    double k1 = kNone, k2 = kNone;
    int j1 = -1;
    const auto consider = [&](double k, int j) {
      if (k < k1) k2 = k1, k1 = k, j1 = j;
      else if (k < k2) k2 = k;
    };
    if (float_l2) {
      const float* q = kf.features.descriptors.ptr<float>(static_cast<int>(i));
      grid.for_each_near(uv, radius, [&](int j) {
        consider(static_cast<double>(cv::hal::normL2Sqr_(features.descriptors.ptr<float>(j), q, dim)), j);
      });
    } else {
      grid.for_each_near(uv, radius, [&](int j) {
        consider(descriptor_distance(features, j, kf.features, static_cast<int>(i)), j);
      });
    }
    const auto distance = [&](double k) { return float_l2 && k < kNone ? std::sqrt(k) : k; };
    const double d1 = distance(k1), d2 = distance(k2);
    if (j1 < 0 || d1 > gate || !(d1 < ratio * d2 || d2 >= kNone)) continue;
    if (d1 < (*claim)[j1].first) (*claim)[j1] = {d1, static_cast<int>(i)};
  }
  std::vector<cv::DMatch> out;
  for (size_t j = 0; j < claim->size(); ++j)
    if ((*claim)[j].second >= 0)
      out.emplace_back(static_cast<int>(j), (*claim)[j].second, static_cast<float>((*claim)[j].first));
  return out;
}

}  // namespace

VisualOdometry::VisualOdometry(const CameraModel& camera, const VoOptions& options,
                               std::unique_ptr<FeatureExtractor> extractor, const Pose& T_w_c0)
    : camera_(camera),
      options_(options),
      extractor_(std::move(extractor)),
      map_(options.mode == VoMode::FrameToFrame ? 1 : options.max_keyframes),
      jitter_(FrameJitter::Options{options.jitter_min_ratio}, options.keyframe_shared_fraction),
      T_w_c_(T_w_c0),
      T_w_c_prev_(T_w_c0) {
  std::string error;
  if (!FieldCheck(&error).member("camera", camera_).member("vo", options_).ok()) throw std::invalid_argument(error);
  if (!extractor_) throw std::invalid_argument("vo: no feature extractor");
  chain_ = KeyframeChain(options_.keyframe_shared_fraction);
}

VoFrameResult VisualOdometry::at_last_pose(Timestamp t) const {
  VoFrameResult r;
  r.t = t;
  r.absolute.t_ref = r.absolute.t_cur = t;
  r.absolute.q = T_w_c_.q;
  r.absolute.p = T_w_c_.p;
  return r;
}

VoFrameResult VisualOdometry::report_failure(Timestamp t, PoseMeasurement::Status status, const std::string& reason) {
  VoFrameResult r = at_last_pose(t);
  r.absolute.status = status;
  r.absolute.reason = reason.empty() ? std::string(to_string(status)) : reason;
  r.stats.keyframes_in_map = map_.size();
  jitter_.break_sequence();
  ++failures_in_a_row_;
  return r;
}

bool VisualOdometry::lost(Timestamp t) const {
  const VoOptions& o = options_;
  return (o.restart_after_failures > 0 && failures_in_a_row_ + 1 >= o.restart_after_failures) ||
         (o.restart_after_s > 0 && (t - t_last_good_) * 1e-9 >= o.restart_after_s);
}

VoFrameResult VisualOdometry::start_segment(Timestamp t, FeatureSet features, std::vector<KeypointGeometry> geometry,
                                            const Mat6& cov_w, VoFrameStats st) {
  // The old segment's keyframes are forgotten: its poses are not tied to the new segment's.
  map_.clear();
  jitter_.break_sequence();
  VoFrameResult res = at_last_pose(t);
  res.absolute.cov = cov_w;
  res.absolute.cov_own = Mat6::Zero();  // the segment's root: it defines the segment's world
  st.keyframe = true;
  res.link.becomes_keyframe = map_.add(t, T_w_c_, std::move(features), std::move(geometry), options_.rotation_weight_m_per_rad);
  res.link.cov_kf_c = cov_w;
  chain_.add(res.link, T_w_c_, cov_w);
  last_link_ = res.link;
  relative_ref_ = {res.link, T_w_c_, t};
  st.keyframes_in_map = map_.size();
  res.stats = st;
  t_last_good_ = t_prev_good_ = t;
  T_w_c_prev_ = T_w_c_;  // no velocity across the gap
  good_frames_ = 1;
  failures_in_a_row_ = 0;
  return res;
}

VoFrameResult VisualOdometry::process(Timestamp t, const cv::Mat& rgb, const cv::Mat& depth,
                                      std::optional<Timestamp> t_depth) {
  if (rgb.empty()) return report_failure(t, PoseMeasurement::Status::ImageError, "empty colour image");
  return process_features(t, extractor_->extract(rgb), depth, t_depth);
}

std::optional<Pose> VisualOdometry::depth_time_motion(Timestamp t, std::optional<Timestamp> t_depth) const {
  if (!options_.depth_time_compensation || !t_depth || *t_depth == t || good_frames_ < 2 ||
      t_last_good_ <= t_prev_good_)
    return std::nullopt;
  // Constant velocity in the camera frame: T_c(t)⁻¹ T_c(t + δ) = Exp(ξ δ), ξ from the last two good frames.
  const Pose last_motion = T_w_c_prev_.inverse() * T_w_c_;
  const double s = static_cast<double>(*t_depth - t) / static_cast<double>(t_last_good_ - t_prev_good_);
  return Pose(so3_exp(s * so3_log(last_motion.q)), s * last_motion.p);
}

VoFrameResult VisualOdometry::process_features(Timestamp t, FeatureSet features, const cv::Mat& depth,
                                               std::optional<Timestamp> t_depth) {
  const auto t_start = Clock::now();
  const VoOptions& o = options_;
  VoFrameStats st;
  st.ms_detect = features.ms_detect;
  st.ms_describe = features.ms_describe;
  st.keypoints = static_cast<int>(features.keypoints.size());
  auto finish_failure = [&](PoseMeasurement::Status s, const std::string& reason, int matches = 0, int inliers = 0) {
    VoFrameResult r = report_failure(t, s, reason);
    st.ms_total = ms_since(t_start) + st.ms_detect + st.ms_describe;
    st.keyframes_in_map = map_.size();
    r.stats = st;
    r.absolute.matches = matches;
    r.absolute.inliers = inliers;
    return r;
  };
  if (features.keypoints.empty())
    return finish_failure(PoseMeasurement::Status::TooFewMatches, "no features detected (blank or textureless image)");
  if (depth.empty() || depth.type() != CV_32FC1)
    return finish_failure(PoseMeasurement::Status::NoDepth, "depth image missing or not CV_32F metres");
  if (features.descriptors.rows != st.keypoints)
    return finish_failure(PoseMeasurement::Status::ImageError, "descriptor count differs from keypoint count");

  auto t0 = Clock::now();
  std::vector<KeypointGeometry> geom =
      compute_keypoint_geometry(features.keypoints, depth, camera_, o.depth, depth_time_motion(t, t_depth));
  st.keypoints_with_depth = count_with_depth(geom);
  st.ms_geometry = ms_since(t0);
  if (st.keypoints_with_depth == 0)
    return finish_failure(PoseMeasurement::Status::NoDepth, "no keypoint has valid depth in [" +
                                                                std::to_string(camera_.depth_min) + ", " +
                                                                std::to_string(camera_.depth_max) + "] m");

  VoFrameResult res;
  res.t = t;
  res.absolute.t_ref = res.absolute.t_cur = t;

  // First frame: it defines the world (T_w_c0) and becomes the first keyframe (the anchor: known by definition).
  if (map_.empty()) {
    VoFrameResult first = start_segment(t, std::move(features), std::move(geom), Mat6::Identity() * 1e-12, st);
    first.stats.ms_total = ms_since(t_start) + st.ms_detect + st.ms_describe;
    return first;
  }

  // Step 2: initial pose from the keyframe nearest to the prediction (then the newest one), RANSAC.
  Pose predicted = T_w_c_;
  if (o.constant_velocity_prediction && good_frames_ >= 2) predicted = T_w_c_ * (T_w_c_prev_.inverse() * T_w_c_);
  std::vector<int> candidates = map_.nearest(predicted, 1, o.rotation_weight_m_per_rad);
  if (candidates.empty() || candidates[0] != map_.size() - 1) candidates.push_back(map_.size() - 1);
  RansacResult best;
  std::vector<cv::DMatch> best_matches;
  std::vector<int> best_pair_match;  // pair index -> match index
  int ref = -1;
  bool have_first_failure = false, first_failure_guided = false;
  RansacResult first_failure;
  // With a motion prediction, the keyframe's points are first matched around their predicted projection (cheap);
  // full descriptor matching is the fallback when that gives no good RANSAC result. The second frame has no
  // velocity yet: it is predicted at rest (the last pose), which the fallback covers when the camera did move.
  const bool can_guide = o.guided_initial_radius_px > 0;
  const KeypointGrid grid(geom, o.guided_radius_px);
  std::vector<std::pair<double, int>> claim;
  std::vector<std::pair<int, bool>> attempts;  // (candidate, guided)
  for (int c : candidates) {
    if (can_guide) attempts.emplace_back(c, true);
    attempts.emplace_back(c, false);
  }
  for (const auto& [c, guided] : attempts) {
    const Keyframe& kf = map_[c];
    t0 = Clock::now();
    std::vector<cv::DMatch> matches =
        guided ? guided_match(kf, predicted.inverse(), features, geom, grid, camera_, o.guided_initial_radius_px,
                              o.matching.ratio, 1e300, o.refinement.min_depth_m, &claim)
               : match_features(features, kf.features, o.matching);
    st.ms_match += ms_since(t0);
    t0 = Clock::now();
    std::vector<Vec3> x_ref, x_cur;
    std::vector<double> sigma;
    std::vector<int> pair_match;
    for (size_t m = 0; m < matches.size(); ++m) {
      const KeypointGeometry& gc = geom[matches[m].queryIdx];
      const KeypointGeometry& gr = kf.geometry[matches[m].trainIdx];
      if (!gc.has_depth || !gr.has_depth) continue;
      x_ref.push_back(gr.x_c);
      x_cur.push_back(gc.x_c);
      const double sr = point_sigma(gr.x_c, camera_, o.pixel_sigma), sc = point_sigma(gc.x_c, camera_, o.pixel_sigma);
      sigma.push_back(std::sqrt(sr * sr + sc * sc));
      pair_match.push_back(static_cast<int>(m));
    }
    RansacResult r = ransac_rigid_motion(x_ref, x_cur, sigma, o.ransac);
    r.measurement.matches = static_cast<int>(matches.size());
    st.ms_ransac += ms_since(t0);
    if (r.measurement.ok() && (!guided || r.measurement.inliers >= o.guided_initial_min_inliers)) {
      st.guided_initial = guided;
      best = std::move(r);
      best_matches = std::move(matches);
      best_pair_match = std::move(pair_match);
      ref = c;
      break;
    }
    // Report the first full-matching failure (a guided attempt only falls back to it).
    if (!have_first_failure || (first_failure_guided && !guided)) {
      first_failure = std::move(r);
      have_first_failure = true;
      first_failure_guided = guided;
    }
  }
  if (ref < 0) {
    if (lost(t) && st.keypoints_with_depth >= o.restart_min_points) {
      // Tracking is lost: a new segment from here, at the last good pose, as uncertain as that pose was.
      VoFrameResult r = start_segment(t, std::move(features), std::move(geom), chain_.absolute_covariance(last_link_), st);
      r.stats.restarted = true;
      r.absolute.new_segment = true;
      r.stats.matches = r.absolute.matches = first_failure.measurement.matches;
      r.stats.ms_total = ms_since(t_start) + st.ms_detect + st.ms_describe;
      ++restarts_;
      return r;
    }
    const PoseMeasurement& m = first_failure.measurement;
    return finish_failure(m.status, m.reason, m.matches, m.inliers);
  }
  const Keyframe& ref_kf = map_[ref];
  st.reference_keyframe = ref_kf.id;
  st.matches = best.measurement.matches;
  st.ransac_inliers = best.measurement.inliers;
  Pose T_w_c = ref_kf.T_w_c * best.T_ref_cur;
  const Pose T_w_ref = ref_kf.T_w_c;
  const int ref_id = ref_kf.id;
  Mat6 cov_ref_c = best.measurement.cov;  // of T_ref_c, the keyframe's points taken as exact
  int inliers = best.measurement.inliers;

  // Steps 3-4: guided matching of the nearest keyframes' points, reprojection refinement.
  std::vector<Vec3> obs_x;
  std::vector<Eigen::Vector2d> obs_uv;
  DepthFieldTerms depth_field;
  if (o.mode == VoMode::FrameToKeyframe && o.refine) {
    const std::array<double, 3>& field_sigma = camera_.frame_disparity_sigma;
    const bool with_field = field_sigma[0] > 0 || field_sigma[1] > 0 || field_sigma[2] > 0;
    std::vector<Eigen::Matrix3d> obs_dx_dn;
    std::vector<int> obs_group, group_keyframe;
    t0 = Clock::now();
    std::vector<double> inlier_dist;
    for (size_t k = 0; k < best_pair_match.size(); ++k)
      if (best.inlier[k]) inlier_dist.push_back(best_matches[best_pair_match[k]].distance);
    std::nth_element(inlier_dist.begin(), inlier_dist.begin() + inlier_dist.size() / 2, inlier_dist.end());
    const double gate = o.guided_distance_factor * inlier_dist[inlier_dist.size() / 2];
    const Pose T_c_w = T_w_c.inverse();
    const std::vector<int> local = map_.nearest(T_w_c, o.local_keyframes, o.rotation_weight_m_per_rad);
    for (int li : local) {
      const Keyframe& kf = map_[li];
      const std::vector<cv::DMatch> m = guided_match(kf, T_c_w, features, geom, grid, camera_, o.guided_radius_px,
                                                     o.guided_ratio, gate, o.refinement.min_depth_m, &claim);
      for (const cv::DMatch& d : m) {
        obs_x.push_back(kf.x_w[d.trainIdx]);
        obs_uv.push_back(geom[d.queryIdx].uv);
        if (with_field) {
          obs_dx_dn.push_back(point_shift_per_disparity_sigma(kf.T_w_c, kf.geometry[d.trainIdx].x_c, field_sigma));
          obs_group.push_back(static_cast<int>(group_keyframe.size()));
        }
      }
      if (with_field) group_keyframe.push_back(kf.id);
      if (!m.empty()) ++st.local_keyframes;
    }
    st.ms_match += ms_since(t0);
    t0 = Clock::now();
    st.observations = static_cast<int>(obs_x.size());
    const PoseRefinementResult ref_result = refine_pose_reprojection(T_w_c, obs_x, obs_uv, camera_, o.refinement);
    st.ms_refine = ms_since(t0);
    if (ref_result.ok) {
      T_w_c = ref_result.T_w_c;
      cov_ref_c = covariance_in_frame(ref_result.cov, T_w_ref);  // world points exact ⇒ the keyframe's frame
      if (with_field) {
        // The same map into the keyframe's frame as the covariance's (T_w_ref exact).
        Mat6 J_ref_w, J_w_c;
        compose_jacobians(T_w_ref.inverse(), T_w_c, &J_ref_w, &J_w_c);
        const std::vector<Mat63> shift =
            refined_pose_depth_field_sensitivity(ref_result, obs_x, obs_uv, obs_dx_dn, obs_group,
                                                 static_cast<int>(group_keyframe.size()), camera_, o.refinement);
        for (size_t g = 0; g < shift.size(); ++g)
          if (!shift[g].isZero()) depth_field.push_back({group_keyframe[g], J_w_c * shift[g]});
      }
      inliers = ref_result.inliers;
      st.rmse_px = ref_result.rmse_px;
      st.refined = true;
    }
  }
  if (!st.refined) {
    // Reprojection RMS of the RANSAC inliers at the final pose, for the record.
    const Pose T_c_w = T_w_c.inverse();
    double sq = 0;
    int n = 0;
    for (size_t k = 0; k < best_pair_match.size(); ++k) {
      if (!best.inlier[k]) continue;
      const cv::DMatch& m = best_matches[best_pair_match[k]];
      const Vec3 xc = T_c_w * ref_kf.x_w[m.trainIdx];
      if (xc.z() <= 0) continue;
      sq += (camera_.project(xc) - geom[m.queryIdx].uv).squaredNorm();
      ++n;
    }
    st.rmse_px = n > 0 ? std::sqrt(sq / n) : 0.0;
  }
  st.inliers = inliers;
  // The uncertainty of the keyframe chain (DESIGN.md "VO covariance"): absolute = the reference keyframe's
  // covariance composed with the frame-to-keyframe one; relative = through the keyframe both frames share.
  res.link.keyframe = ref_id;
  res.link.T_kf_c = T_w_ref.inverse() * T_w_c;
  res.link.cov_kf_c = o.covariance_scale * cov_ref_c;
  // The frames' own error as seen so far (without ground truth) against this covariance; applied from
  // jitter_min_ratio on. Fed the covariance before the scale, so the estimate does not feed on itself.
  jitter_.add(t, res.link);
  st.jitter_ratio = jitter_.ratio();
  st.jitter_scale = jitter_.scale();
  res.link.cov_kf_c *= st.jitter_scale;
  res.link.depth_field = std::move(depth_field);
  const Mat6 cov = chain_.absolute_covariance(res.link);
  if (!T_w_c.p.allFinite() || !T_w_c.q.coeffs().allFinite() || !cov.allFinite())
    return finish_failure(PoseMeasurement::Status::Degenerate, "non-finite pose estimate", st.matches, inliers);

  // Step 5: keyframe decision.
  bool new_keyframe = o.mode == VoMode::FrameToFrame;
  if (!new_keyframe) {
    const std::vector<int> nearest = map_.nearest(T_w_c, 1, o.rotation_weight_m_per_rad);
    const Keyframe& nk = map_[nearest[0]];
    new_keyframe = (nk.T_w_c.p - T_w_c.p).norm() > o.keyframe_translation_m ||
                   rotation_angle(nk.T_w_c.q, T_w_c.q) > o.keyframe_rotation_rad ||
                   st.ransac_inliers < o.keyframe_min_inliers ||
                   st.ransac_inliers < o.keyframe_min_inlier_ratio * ref_kf.points_with_depth;
  }

  // Outputs.
  res.absolute.q = T_w_c.q;
  res.absolute.p = T_w_c.p;
  res.absolute.cov = cov;
  res.absolute.cov_motion = chain_.relative_covariance(last_link_, res.link);
  res.absolute.matches = st.matches;
  res.absolute.inliers = inliers;
  res.has_relative = relative_motion_due(relative_ref_.t, t, o.relative_interval_s);
  if (res.has_relative) {
    res.relative.t_ref = relative_ref_.t;
    res.relative.t_cur = t;
    const Pose T_ref_cur = relative_ref_.T_w_c.inverse() * T_w_c;
    res.relative.q = T_ref_cur.q;
    res.relative.p = T_ref_cur.p;
    res.relative.cov = chain_.relative_covariance(relative_ref_.link, res.link);
    res.relative.matches = st.matches;
    res.relative.inliers = inliers;
  }

  if (new_keyframe) {
    st.keyframe = true;
    res.link.becomes_keyframe = map_.add(t, T_w_c, std::move(features), std::move(geom), o.rotation_weight_m_per_rad);
    chain_.add(res.link, T_w_c);
  }
  res.absolute.cov_own = frame_own_covariance(T_w_c, res.link, o.keyframe_shared_fraction);
  last_link_ = res.link;
  if (res.has_relative) relative_ref_ = {res.link, T_w_c, t};
  T_w_c_prev_ = T_w_c_;
  T_w_c_ = T_w_c;
  t_prev_good_ = t_last_good_;
  t_last_good_ = t;
  ++good_frames_;
  failures_in_a_row_ = 0;
  st.keyframes_in_map = map_.size();
  st.ms_total = ms_since(t_start) + st.ms_detect + st.ms_describe;
  res.stats = st;
  return res;
}

}  // namespace vinav
