// Sparse RGB-D visual odometry: features → matches → RANSAC + absolute orientation → reprojection refinement
// against the keyframes nearest in pose; emits T_w_c and the frame-to-frame motion as PoseMeasurements.
//
// Per frame (FrameToKeyframe, the default, DESIGN.md "What a sparse RGB-D VO needs"):
//  1. features on the colour image; keypoints undistorted and back-projected with the registered depth;
//  2. descriptor matching (Lowe ratio) against the keyframe nearest in pose to the predicted pose, RANSAC over
//     3-point samples with a closed-form refit → an initial T_w_c (the latest keyframe is tried when the nearest fails);
//     with a constant-velocity prediction the keyframe's points are matched near their predicted projection first,
//     full descriptor matching being the fallback;
//  3. the world points of the `local_keyframes` keyframes nearest in pose to that estimate are projected into the
//     image and matched to the keypoints near their projection (descriptor ratio test among those candidates);
//  4. motion-only refinement of T_w_c by Huber-weighted reprojection error of those points, without the current
//     frame's depth (Kinect depth errors act like a bias, far above σz, so depth residuals hurt);
//  5. a new keyframe when the nearest keyframe is far in pose or shares too few inliers.
// FrameToFrame matches against the previous frame only and skips 3-4 (the classic pipeline).
// A frame that fails keeps the last good pose (status and reason say why) and the next frame starts from there.
// When tracking stays lost (several failures in a row, or a gap in time such as a visual outage), the next frame that
// fails against the map but has enough points with depth restarts the VO: the map is cleared and that frame becomes
// the first keyframe of a new segment at the last good pose, with no relative motion to the frames before it (the
// fusion bridges the gap on the IMU and takes the new segment's motions from there).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vinav/frontend/camera_geometry.h"
#include "vinav/frontend/features.h"
#include "vinav/frontend/keyframe_map.h"
#include "vinav/frontend/matching.h"
#include "vinav/frontend/frame_jitter.h"
#include "vinav/frontend/pose_chain.h"
#include "vinav/frontend/pose_refinement.h"
#include "vinav/frontend/ransac.h"
#include "vinav/sensors/camera.h"
#include "vinav/sensors/types.h"

namespace vinav {

enum class VoMode { FrameToFrame, FrameToKeyframe };
/// "frame_to_frame" | "frame_to_keyframe"; false for an unknown name.
bool parse_vo_mode(const std::string& name, VoMode* mode);
const char* to_string(VoMode mode);
/// The modes' names, from the one table parse_vo_mode and to_string use.
std::vector<std::string> vo_mode_names();

struct VoOptions {
  VoMode mode = VoMode::FrameToKeyframe;   ///< frame_to_keyframe (default) or frame_to_frame
  MatchOptions matching;                   ///< descriptor matching for the initial guess (Lowe ratio 0.8)
  DepthSamplingOptions depth;              ///< how depth is read at a keypoint
  RansacOptions ransac;                    ///< 3-point RANSAC + refit
  double pixel_sigma = 1.0;                ///< keypoint noise (px) entering the 3-D point σ of RANSAC
  /// Global variance factor on each frame-to-keyframe covariance (refinement or RANSAC fit, which take the keyframe's
  /// points as exact): the mean 1 s relative-motion NEES / 6 over the simulated worlds at scale 1 (line, ellipse,
  /// polygon, 1 Hz, seeds 1-3: 32.8 / 6 = 5.5; fusion_vo_accuracy re-estimates it). README "Fusion" has the check
  /// on real frames.
  double covariance_scale = 5.5;
  /// The share of that covariance which is the keyframe's point error, the same for every frame tracked from it: in
  /// the motion between two such frames it cancels (KeyframeChain). Estimated on the 30 Hz simulated worlds, where
  /// many 1/3 s motions have both frames on one keyframe (tests/accuracy/vo_depth_error_accuracy.cpp, *SharedFraction*).
  double keyframe_shared_fraction = 0.62;
  /// The frames' own error, checked against that covariance at run time without ground truth (frame_jitter.h: the
  /// second difference of consecutive frames on one keyframe, at 20 Hz and above): from this ratio of the seen to the
  /// predicted variance on, every frame-to-keyframe covariance is multiplied by the ratio (0 = off). Chosen on the
  /// simulated worlds, where the covariance is right: over a whole 30 Hz run they read 0.9-1.7, in the running window
  /// at most 3.0 (so 4 leaves them alone); TUM fr1_xyz reads about 19 (README "The frames' own error").
  double jitter_min_ratio = 4.0;
  bool refine = true;                      ///< steps 3-4 (FrameToKeyframe only)
  PoseRefinementOptions refinement;        ///< motion-only reprojection refinement
  int local_keyframes = 5;                 ///< keyframes nearest in pose whose points enter the refinement
  double guided_initial_radius_px = 40.0;  ///< step 2 with a motion prediction: match the keyframe's points within
                                           ///< this radius of their predicted projection first (0 = always full matching)
  int guided_initial_min_inliers = 40;     ///< ... and fall back to full matching below this many RANSAC inliers
  double guided_radius_px = 10.0;          ///< step 3: search radius around a projected keyframe point
  double guided_ratio = 0.8;               ///< descriptor ratio among the candidates in that radius
  double guided_distance_factor = 2.0;     ///< and distance <= factor × median distance of the RANSAC inliers
  double rotation_weight_m_per_rad = 0.5;  ///< pose distance = |Δp| + w·angle, for "nearest in pose"
  double keyframe_translation_m = 0.10;    ///< new keyframe when the nearest one is farther than this ...
  double keyframe_rotation_rad = 0.15;     ///< ... or rotated more than this ...
  int keyframe_min_inliers = 100;          ///< ... or fewer RANSAC inliers against it than this ...
  double keyframe_min_inlier_ratio = 0.25; ///< ... or inliers / its points with depth below this
  int max_keyframes = 40;                  ///< bound on the map (memory flat on long runs; fr1_xyz ATE unchanged at
                                           ///< 40, tests/bench/vo_soak_bench.cpp): past it the keyframe farthest in
                                           ///< pose is forgotten; 0 = keep all
  bool constant_velocity_prediction = true;///< predict with the last motion to choose the nearest keyframe
  /// Colour and depth taken at different instants (TUM fr1: depth on average 10 ms before colour): read each
  /// keypoint's depth where its point was at the depth instant and place the point at the colour instant, the
  /// camera's motion over t_depth − t_rgb taken from the constant-velocity prediction (the last two good frames).
  /// Nothing changes when the stamps are equal (simulated worlds) or no depth stamp is given. Off by default: on the
  /// real fr1_xyz frames it changes little (ATE 1.12 -> 1.13 cm, 1 s relative NEES 750 -> 727, absolute 1897 -> 1965;
  /// tests/accuracy/vo_error_sources_accuracy.cpp, README "What the VO's covariance misses").
  bool depth_time_compensation = false;
  int restart_after_failures = 3;          ///< restart when this many frames in a row failed (0 = never) ...
  double restart_after_s = 2.0;            ///< ... or the frame comes this long after the last good one (0 = never)
  int restart_min_points = 50;             ///< a restarting frame needs this many keypoints with depth
  /// A relative motion is emitted from the last frame that emitted one (or a segment's first frame) once this long
  /// has passed (1 ms early counts: stamp jitter), so a 30 Hz camera gives one every 10th frame and 3 Hz or slower
  /// every frame. Why: consecutive motions share a frame's error, which the filter takes as white; at 30 Hz that
  /// error dwarfs the motion (README "Visual odometry fused with the IMU", the thinning table). 0 = every frame.
  double relative_interval_s = 0.33;
  bool IsValid(std::string* error) const;
};

/// Whether a relative motion is due at t after the last one at t_ref (VoOptions::relative_interval_s; 1 ms early
/// counts, so that a rate dividing the interval is not pushed a frame further by stamp jitter).
inline bool relative_motion_due(Timestamp t_ref, Timestamp t, double relative_interval_s) {
  return (t - t_ref) * 1e-9 >= relative_interval_s - 1e-3;
}

/// What one frame cost and produced (frames.csv, summary.json).
struct VoFrameStats {
  int keypoints = 0, keypoints_with_depth = 0;
  int matches = 0;            ///< descriptor matches against the reference keyframe (initial step)
  int ransac_inliers = 0;
  int observations = 0;       ///< 2-D/3-D pairs given to the refinement
  int inliers = 0;            ///< final inliers (refinement, or RANSAC when not refined)
  double rmse_px = 0.0;       ///< reprojection RMS of the final inliers (px)
  double ms_detect = 0, ms_describe = 0, ms_geometry = 0, ms_match = 0, ms_ransac = 0, ms_refine = 0, ms_total = 0;
  double ms_decode = 0;       ///< decoding the frame's images (set by the caller that decoded them; not in ms_total)
  bool keyframe = false;      ///< this frame became a keyframe
  bool refined = false;       ///< the reprojection refinement was applied
  bool guided_initial = false;///< step 2 used the prediction-guided matches (not full descriptor matching)
  bool restarted = false;     ///< tracking was lost and this frame started a new segment (no relative motion)
  int reference_keyframe = -1;///< id of the keyframe matched in step 2
  int local_keyframes = 0;    ///< keyframes whose points entered the refinement
  int keyframes_in_map = 0;
  double jitter_ratio = 1.0;  ///< the frames' error variance seen / predicted so far (VoOptions::jitter_min_ratio)
  double jitter_scale = 1.0;  ///< what this frame's covariance was multiplied by for it
};

struct VoFrameResult {
  Timestamp t = 0;
  PoseMeasurement absolute;   ///< T_w_c (t_ref == t_cur); when not Ok: the last good pose, with status/reason
  bool has_relative = false;  ///< false for a segment's first frame, failed frames and frames inside relative_interval_s
  PoseMeasurement relative;   ///< T_ref_cur from the last frame that emitted one (t_ref; see relative_interval_s)
  VoFrameStats stats;
  ChainLink link;             ///< how the pose was measured (keyframe, T_kf_c and its covariance); see pose_chain.h
  bool ok() const { return absolute.ok(); }
};

class VisualOdometry {
 public:
  /// Throws std::invalid_argument when options or camera are invalid, or extractor is null.
  VisualOdometry(const CameraModel& camera, const VoOptions& options, std::unique_ptr<FeatureExtractor> extractor,
                 const Pose& T_w_c0 = Pose());

  /// Features + process_features. rgb: CV_8UC3 BGR (or grey) taken at t; depth: CV_32F metres, 0 = invalid, taken at
  /// t_depth (none: at t; see VoOptions::depth_time_compensation).
  VoFrameResult process(Timestamp t, const cv::Mat& rgb, const cv::Mat& depth,
                        std::optional<Timestamp> t_depth = std::nullopt);
  /// For callers that extract features elsewhere (e.g. on another thread): the same as process().
  VoFrameResult process_features(Timestamp t, FeatureSet features, const cv::Mat& depth,
                                 std::optional<Timestamp> t_depth = std::nullopt);
  /// A frame that could not even be read (status ImageError etc.): reported with the last good pose.
  VoFrameResult report_failure(Timestamp t, PoseMeasurement::Status status, const std::string& reason);

  const FeatureExtractor& extractor() const { return *extractor_; }
  const KeyframeMap& map() const { return map_; }
  /// Every keyframe's pose covariance (kept when the map forgets the keyframe's features).
  const KeyframeChain& chain() const { return chain_; }
  const VoOptions& options() const { return options_; }
  const CameraModel& camera() const { return camera_; }
  /// The last good pose T_w_c.
  const Pose& pose() const { return T_w_c_; }
  /// How often tracking was lost and the VO restarted.
  int restarts() const { return restarts_; }

 private:
  struct Initial;
  /// Makes the frame the first keyframe of a (new) segment at the last good pose with covariance cov_w.
  VoFrameResult start_segment(Timestamp t, FeatureSet features, std::vector<KeypointGeometry> geometry,
                              const Mat6& cov_w, VoFrameStats st);
  bool lost(Timestamp t) const;
  /// The camera at t_depth in the camera at t, from the constant-velocity prediction; none when the instants agree,
  /// compensation is off or there is no velocity yet.
  std::optional<Pose> depth_time_motion(Timestamp t, std::optional<Timestamp> t_depth) const;
  /// A result at t carrying the last good pose (failures and restarts report it).
  VoFrameResult at_last_pose(Timestamp t) const;
  CameraModel camera_;
  VoOptions options_;
  std::unique_ptr<FeatureExtractor> extractor_;
  KeyframeMap map_;
  KeyframeChain chain_;
  FrameJitter jitter_;
  ChainLink last_link_;        // link of the last good frame (relative covariance)
  Pose T_w_c_;                 // last good pose
  Pose T_w_c_prev_;            // the good pose before it (for constant-velocity prediction)
  Timestamp t_last_good_ = 0;
  Timestamp t_prev_good_ = 0;  // stamp of T_w_c_prev_
  struct RelativeReference {   // where the next relative motion starts (see VoOptions::relative_interval_s)
    ChainLink link;
    Pose T_w_c;
    Timestamp t = 0;
  } relative_ref_;
  int good_frames_ = 0;
  int failures_in_a_row_ = 0;
  int restarts_ = 0;
};

}  // namespace vinav
