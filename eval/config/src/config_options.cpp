// The pipeline sections (features, vo, filter, coupling, alignment): each options field listed once, with its key
// and a comment, and visited both to read a pipeline file and to write one (to_yaml). The ranges are the structs'
// IsValid (FieldCheck), which the reader reports at the key that breaks one.
#include <array>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <sstream>
#include <type_traits>

#include "vinav/eval/config/config.h"
#include "vinav/eval/config/config_reader.h"

namespace vinav {
namespace {

struct Names {
  std::vector<std::string> values;  ///< empty = any string; the writer appends them to the key's comment
};
template <typename E>
struct EnumNames {
  std::vector<std::pair<std::string, E>> names;
};
/// An enum's names as its own table lists them (one spelling per value for reading, writing and messages), each
/// mapped back to its value by the enum's parser.
template <typename E>
EnumNames<E> named(const std::vector<std::string>& names, bool (*parse)(const std::string&, E*)) {
  EnumNames<E> n;
  for (const std::string& name : names) {
    E value{};
    parse(name, &value);
    n.names.emplace_back(name, value);
  }
  return n;
}

// ---------------------------------------------------------------------------------------------------------------
// The field lists. A visitor V provides value(key, field, comment) for numbers and booleans (ranges: IsValid),
// value(key, field, names, comment) for names, and section(key, comment, body).

template <typename V>
void visit(V& v, OpenCvFeatureOptions& o) {
  v.value("max_features", o.max_features, "sift/orb: keypoints kept, 0 = unlimited (ORB: 2000)");
  v.value("sift_contrast_threshold", o.sift_contrast_threshold, "cv::SIFT contrastThreshold");
  v.value("sift_edge_threshold", o.sift_edge_threshold, "cv::SIFT edgeThreshold");
}

template <typename V>
void visit(V& v, DogDetectorOptions& o) {
  v.value("octaves", o.octaves, "0 = as many as fit");
  v.value("layers_per_octave", o.layers_per_octave, "DoG layers searched per octave (SIFT's s)");
  v.value("sigma", o.sigma, "blur of each octave's first Gaussian, octave px");
  v.value("assumed_blur", o.assumed_blur, "blur already in the input image, px (< sigma)");
  v.value("upsample", o.upsample, "add an octave at twice the resolution (slower)");
  v.value("contrast_threshold", o.contrast_threshold,
          "|D| >= this / layers_per_octave (image in [0, 1])");
  v.value("edge_threshold", o.edge_threshold, "principal-curvature ratio r");
  v.value("refine_iterations", o.refine_iterations, "quadratic (x, y, scale) refinement steps");
  v.value("border", o.border, "no extrema closer to an octave's border, octave px");
  v.value("max_keypoints", o.max_keypoints, "strongest kept after bucketing, 0 = unlimited");
  v.value("grid_cols", o.grid_cols, "bucketing grid columns (0 with grid_rows 0: none)");
  v.value("grid_rows", o.grid_rows, "bucketing grid rows");
}

template <typename V>
void visit(V& v, RingDescriptorOptions& o) {
  v.value("variant", o.variant,
          named(ring_variant_names(), parse_ring_variant),
          "paper (sorted bins, fixed radius) | radial (RIFT-style)");
  v.value("rings", o.rings, "concentric rings (paper: 8)");
  v.value("angle_bins", o.angle_bins, "orientation bins per ring (paper: 8)");
  v.value("radius_px", o.radius_px, "paper: fixed disc radius, input px");
  v.value("radius_sigmas", o.radius_sigmas, "radial: disc radius in keypoint sigmas");
  v.value("equal_area_rings", o.equal_area_rings, "ring edges at R*sqrt(i/n) instead of R*i/n");
  v.value("soft_rings", o.soft_rings, "radial: interpolate between neighbouring rings");
  v.value("soft_angles", o.soft_angles, "radial: interpolate between neighbouring angle bins");
  v.value("weight_sigma", o.weight_sigma, "Gaussian weight sigma / disc radius (eq. 9)");
  v.value("samples", o.samples, "radial: disc sampled on samples x samples points");
  v.value("polar_sampling", o.polar_sampling, "radial: polar sampling grid instead");
  v.value("harmonics", o.harmonics, "radial: angular harmonics per bin, 0 = plain histogram");
  v.value("harmonic_weight", o.harmonic_weight, "weight of the harmonic block");
  v.value("clamp", o.clamp, "SIFT normalisation clamp");
  v.value("quantise", o.quantise, "8-bit components (512 x value, as SIFT) instead of floats");
}

template <typename V>
void visit(V& v, FeatureOptions& o) {
  v.value("method", o.method, Names{feature_method_names()}, "");
  v.value("preprocessing", o.preprocessing, Names{feature_preprocessing_names()}, "input channel:");
  v.section("detector", "our DoG detector (default, paper, radial)", [&](auto& s) { visit(s, o.detector); });
  v.section("ring", "ring descriptor (radial only)", [&](auto& s) { visit(s, o.ring); });
  v.value("c_lambda_epsilon", o.c_lambda_epsilon, "epsilon of C_lambda = E_lambda/(E + eps)");
  v.section("opencv", "cv::SIFT / cv::ORB", [&](auto& s) { visit(s, o.opencv); });
}

template <typename V>
void visit(V& v, MatchOptions& o) {
  v.value("ratio", o.ratio, "Lowe's ratio best/second best; 1 disables it");
  v.value("mutual_check", o.mutual_check, "keep a match only if it is also best the other way");
}

template <typename V>
void visit(V& v, DepthSamplingOptions& o) {
  v.value("bilinear", o.bilinear, "bilinear depth (4 valid, agreeing neighbours) instead of nearest");
  v.value("max_relative_jump", o.max_relative_jump,
          "|z_i - z_j| / z allowed among the bilinear neighbours");
}

template <typename V>
void visit(V& v, AbsoluteOrientationOptions& o) {
  v.value("method", o.method,
          named(absolute_orientation_method_names(), parse_absolute_orientation_method),
          "closed_form (Umeyama) | paper (angle adjustment) | four_point");
  v.value("estimate_scale", o.estimate_scale, "similarity instead of rigid (must be false for RANSAC)");
  v.value("max_iterations", o.max_iterations, "paper: Gauss-Newton iterations at most");
  v.value("tolerance", o.tolerance, "paper: stop below this correction");
  v.value("neighbourhood", o.neighbourhood, "four_point: neighbours averaged per point");
  v.value("degenerate_ratio", o.degenerate_ratio,
          "collinear when 2nd spread < this x 1st");
}

template <typename V>
void visit(V& v, RansacOptions& o) {
  v.value("confidence", o.confidence, "probability of one all-inlier sample");
  v.value("min_iterations", o.min_iterations, "samples drawn at least");
  v.value("max_iterations", o.max_iterations, "samples drawn at most");
  v.value("inlier_sigmas", o.inlier_sigmas, "inlier below this many point sigmas ...");
  v.value("min_threshold_m", o.min_threshold_m, "... or below this floor, m");
  v.value("min_matches", o.min_matches, "fewer pairs: TooFewMatches");
  v.value("min_inliers", o.min_inliers, "fewer inliers: TooFewInliers");
  v.value("min_sample_spread", o.min_sample_spread, "m; thinner samples are skipped");
  v.value("refit_rounds", o.refit_rounds, "refit on inliers, re-select, refit ...");
  v.section("refit", "absolute orientation of the refit", [&](auto& s) { visit(s, o.refit); });
  v.value("seed", o.seed, "fixed seed: runs repeat exactly");
}

template <typename V>
void visit(V& v, PoseRefinementOptions& o) {
  v.value("max_iterations", o.max_iterations, "Gauss-Newton iterations per round");
  v.value("rounds", o.rounds, "solve, drop outliers, solve again ...");
  v.value("huber_px", o.huber_px, "Huber threshold, px");
  v.value("outlier_px", o.outlier_px, "dropped beyond this after a round, px");
  v.value("min_depth_m", o.min_depth_m, "closer points are skipped, m");
  v.value("min_observations", o.min_observations, "fewer inliers: refinement fails");
  v.value("max_correction_m", o.max_correction_m, "refused beyond this from the initial pose, m");
  v.value("max_correction_rad", o.max_correction_rad, "... or rotated more than this, rad");
}

template <typename V>
void visit(V& v, VoOptions& o) {
  v.value("mode", o.mode,
          named(vo_mode_names(), parse_vo_mode),
          "frame_to_keyframe | frame_to_frame");
  v.section("matching", "descriptor matching for the initial guess", [&](auto& s) { visit(s, o.matching); });
  v.section("depth", "how depth is read at a keypoint", [&](auto& s) { visit(s, o.depth); });
  v.section("ransac", "3-point RANSAC + refit", [&](auto& s) { visit(s, o.ransac); });
  v.value("pixel_sigma", o.pixel_sigma, "keypoint noise entering the 3-D point sigma, px");
  v.value("covariance_scale", o.covariance_scale,
          "variance factor on each frame-to-keyframe covariance (NEES-calibrated)");
  v.value("keyframe_shared_fraction", o.keyframe_shared_fraction,
          "share of it that is the keyframe's point error, cancelling between frames on one keyframe");
  v.value("jitter_min_ratio", o.jitter_min_ratio,
          "scale the covariance by the frames' seen/predicted error from this ratio on (0 = off)");
  v.value("refine", o.refine, "reprojection refinement (frame_to_keyframe only)");
  v.section("refinement", "motion-only reprojection refinement", [&](auto& s) { visit(s, o.refinement); });
  v.value("local_keyframes", o.local_keyframes, "keyframes nearest in pose used to refine");
  v.value("guided_initial_radius_px", o.guided_initial_radius_px,
          "initial match within this of the predicted projection, px (0 = full)");
  v.value("guided_initial_min_inliers", o.guided_initial_min_inliers,
          "... full matching below this many RANSAC inliers");
  v.value("guided_radius_px", o.guided_radius_px, "search radius around a projected point, px");
  v.value("guided_ratio", o.guided_ratio, "ratio test among those candidates");
  v.value("guided_distance_factor", o.guided_distance_factor,
          "and distance <= this x median inlier distance");
  v.value("rotation_weight_m_per_rad", o.rotation_weight_m_per_rad,
          "pose distance = |dp| + w * angle");
  v.value("keyframe_translation_m", o.keyframe_translation_m,
          "new keyframe when the nearest is farther, m ...");
  v.value("keyframe_rotation_rad", o.keyframe_rotation_rad, "... or rotated more, rad ...");
  v.value("keyframe_min_inliers", o.keyframe_min_inliers, "... or fewer inliers ...");
  v.value("keyframe_min_inlier_ratio", o.keyframe_min_inlier_ratio,
          "... or inliers / its points below this");
  v.value("max_keyframes", o.max_keyframes, "0 = keep all");
  v.value("constant_velocity_prediction", o.constant_velocity_prediction,
          "predict with the last motion to pick the keyframe");
  v.value("depth_time_compensation", o.depth_time_compensation,
          "depth taken at another instant than colour: move its points to the colour instant");
  v.value("restart_after_failures", o.restart_after_failures,
          "lost: restart after this many failed frames in a row (0 = never) ...");
  v.value("restart_after_s", o.restart_after_s,
          "... or a frame this long after the last good one, s (0 = never)");
  v.value("restart_min_points", o.restart_min_points,
          "a restarting frame needs this many points with depth");
  v.value("relative_interval_s", o.relative_interval_s,
          "a relative motion for the filter once this long after the last one, s (0 = every frame)");
}

template <typename V>
void visit(V& v, SinsOptions& o) {
  using G = SinsOptions::Gravity;
  v.value("gravity", o.gravity, EnumNames<G>{{{"constant", G::Constant}, {"normal", G::Normal}}},
          "constant | normal (Somigliana at latitude, height)");
  v.value("gravity_mps2", o.gravity_mps2, "|g| of the constant model, m/s^2");
  v.value("earth_rate", o.earth_rate, "include Earth rotation (needs latitude, heading)");
  v.value("latitude_deg", o.latitude_deg, "geodetic latitude, deg");
  v.value("height_m", o.height_m, "ellipsoidal height of the world origin, m");
  v.value("heading_deg", o.heading_deg, "true heading of world x, deg from north");
  v.value("coning_sculling", o.coning_sculling, "false = first-order increments (comparison only)");
  // gyro_bias_tau_s / accel_bias_tau_s: not keys; the filter takes them from the imu section.
}

template <typename V>
void visit(V& v, FadingOptions& o) {
  v.value("mode", o.mode,
          named(fading_mode_names(), parse_fading_mode),
          "off = plain EKF (same code) | single | group");
  v.value("rho", o.rho, "forgetting factor of V (0.95: ~20 epochs)");
  v.value("beta", o.beta, "softening factor on R in N = V - HQH' - beta R");
  v.value("lambda_max", o.lambda_max, "lambda clamped to [1, lambda_max]");
  v.value("strong_tracking_memory", o.strong_tracking_memory, "classic (rho V + nu nu')/(1 + rho) (literature)");
}

template <typename V>
void visit(V& v, RobustOptions& o) {
  using M = RobustOptions::Mode;
  v.value("mode", o.mode, EnumNames<M>{{{"off", M::Off}, {"huber", M::Huber}, {"hard_gate", M::HardGate}}},
          "off | huber | hard_gate");
  using W = RobustOptions::Weight;
  v.value("weight", o.weight, EnumNames<W>{{{"huber", W::Huber}, {"redescending", W::Redescending}}},
          "huber: R x sqrt(NIS / c) | redescending: R x NIS / c");
  v.value("huber_probability", o.huber_probability,
          "c = chi2(dof, p): above it R is down-weighted");
  v.value("reject_probability", o.reject_probability,
          "gross-outlier threshold chi2(dof, p)");
  v.value("allow_consecutive_rejections", o.allow_consecutive_rejections,
          "false: never reject two epochs in a row");
  v.value("gross_twice_is_mismatch", o.gross_twice_is_mismatch,
          "two gross epochs in a row: apply as is until NIS <= c (model mismatch)");
  v.value("no_rejection_after_coast_s", o.no_rejection_after_coast_s,
          "no measurement update for longer (s): a gross epoch is Huber-weighted, not rejected (0: off)");
}

template <typename V>
void visit(V& v, FilterOptions& o) {
  // imu: not a key here; the filter takes the pipeline's imu section.
  v.value("gyro_noise_scale", o.gyro_noise_scale, "x gyro white-noise density in Q");
  v.value("accel_noise_scale", o.accel_noise_scale, "x accel white-noise density in Q");
  v.value("q_scale", o.q_scale, "x the whole Q");
  v.section("sins", "strapdown mechanisation", [&](auto& s) { visit(s, o.sins); });
  v.section("fading", "adaptive fading factor", [&](auto& s) { visit(s, o.fading); });
  v.section("robust", "treatment of large-NIS epochs", [&](auto& s) { visit(s, o.robust); });
  v.value("max_clones", o.max_clones, "stochastic clones kept (relative coupling)");
  v.value("max_iterations", o.max_iterations, "1 = EKF; above: iterated EKF, pose measurements re-linearised");
}

template <typename V>
void visit(V& v, CouplingOptions& o) {
  v.value("mode", o.mode, named(coupling_mode_names(), parse_coupling_mode),
          "auto (VO: relative, fixes: absolute) | absolute (the paper's) | relative (by clone)");
  // T_b_c, td_s: not keys here; they come from the calibration section.
  v.value("world_is_filter_world", o.world_is_filter_world, "true: fixes already in W; false: VO, anchored");
  v.value("reanchor_after_failure", o.reanchor_after_failure, "absolute: re-anchor after a VO failure");
}

template <typename V>
void visit(V& v, StandstillOptions& o) {
  v.value("window_s", o.window_s, "sliding window, s");
  v.value("gyro_std_max", o.gyro_std_max, "rad/s, per-axis std over the window");
  v.value("accel_std_max", o.accel_std_max, "m/s^2, per-axis std over the window");
  v.value("gravity_tolerance", o.gravity_tolerance, "m/s^2, | |mean f| - g | below this");
  v.value("gravity_mps2", o.gravity_mps2, "m/s^2");
}

/// FusionOptions without filter and coupling, which are sections of their own.
template <typename V>
void visit_fusion_rest(V& v, FusionOptions& o) {
  v.value("zupt", o.zupt, "zero-velocity updates while the IMU detects standstill");
  v.value("zupt_sigma_mps", o.zupt_sigma_mps, "sigma of the zero-velocity update per axis, m/s");
  v.value("zupt_period_s", o.zupt_period_s, "at most one zero-velocity update per period, s");
  v.value("ground_vehicle", o.ground_vehicle, "a wheeled robot: no sideways or vertical body velocity");
  v.value("ground_vehicle_sigma_mps", o.ground_vehicle_sigma_mps, "sigma of each zero body-velocity component, m/s");
  v.value("ground_vehicle_period_s", o.ground_vehicle_period_s, "one motion-constraint update per period, s");
  v.section("standstill", "the zero-velocity updates' standstill detector", [&](auto& s) { visit(s, o.standstill); });
  v.value("record_imu_rate", o.record_imu_rate, "keep the body pose after every IMU sample (fused.tum)");
  v.value("record_covariance", o.record_covariance, "keep the 15x15 posterior of every epoch (NEES studies)");
}

template <typename V>
void visit(V& v, AlignmentOptions& o) {
  v.section("standstill", "standstill detector", [&](auto& s) { visit(s, o.standstill); });
  v.value("min_static_s", o.min_static_s, "static window at least this long, s");
  v.value("search_s", o.search_s, "looked for within this span from the start, s");
  v.value("yaw_rad", o.yaw_rad, "initial heading (unobservable when static), rad");
}

// ---------------------------------------------------------------------------------------------------------------
// Reading.

class Reader {
 public:
  explicit Reader(ConfigReader& r) : r_(r) {}
  /// A bool or a number of its type; the range is the struct's IsValid.
  template <typename T>
  void value(const char* key, T& x, const char*) {
    r_.get(key, x);
  }
  void value(const char* key, std::string& x, const Names& n, const char*) { r_.get(key, x, n.values); }
  template <typename E>
  void value(const char* key, E& x, const EnumNames<E>& n, const char*) {
    r_.get_enum(key, x, n.names);
  }
  template <typename F>
  void section(const char* key, const char*, F&& body) {
    Reader child(r_.section(key));
    body(child);
  }

 private:
  ConfigReader& r_;
};

template <typename T>
void read_options(ConfigReader& r, T& options, const char* what) {
  Reader reader(r);
  visit(reader, options);
  check_valid(r, options, r.prefix().empty() ? std::string(what) : "section '" + r.prefix() + "'");
}

// ---------------------------------------------------------------------------------------------------------------
// Writing.

std::string format_number(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest text that reads back to the same double
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it visibly a real number
  return s;
}
std::string format_number(float x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string format_string(const std::string& s) {
  bool plain = !s.empty();
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) plain = false;
  // Words YAML would read as a bool or null stay plain for our reader, but quote them for other tools.
  for (const char* w : {"true", "false", "null", "yes", "no", "on", "off", "~"})
    if (s == w) plain = false;
  if (plain) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

class Writer {
 public:
  Writer(std::string& out, int indent, bool comments) : out_(out), indent_(indent), comments_(comments) {}
  void value(const char* key, bool x, const char* c) { line(key, x ? "true" : "false", c); }
  void value(const char* key, double x, const char* c) { line(key, format_number(x), c); }
  void value(const char* key, float x, const char* c) { line(key, format_number(x), c); }
  template <typename T>
  void value(const char* key, T x, const char* c) {
    static_assert(std::is_integral_v<T>, "numbers, bools and integers only");
    line(key, std::to_string(x), c);
  }
  /// The comment ends with the allowed names ("input channel: auto | grey | ..."): the list is written once.
  void value(const char* key, const std::string& x, const Names& n, const char* c) {
    std::string names;
    for (const std::string& name : n.values) names += (names.empty() ? "" : " | ") + name;
    const std::string comment = *c ? std::string(c) + " " + names : names;
    line(key, format_string(x), comment.c_str());
  }
  template <typename E>
  void value(const char* key, E x, const EnumNames<E>& n, const char* c) {
    for (const auto& p : n.names)
      if (p.second == x) return line(key, p.first, c);
    line(key, "?", c);
  }
  template <typename F>
  void section(const char* key, const char* c, F&& body) {
    line(key, "", c);
    Writer child(out_, indent_ + 2, comments_);
    body(child);
  }

 private:
  void line(const char* key, const std::string& value, const char* comment) {
    std::string s(indent_, ' ');
    s += key;
    s += ":";
    if (!value.empty()) s += " " + value;
    if (comments_ && comment && *comment) {
      if (s.size() < 44) s.resize(44, ' ');
      s += "  # ";
      s += comment;
    }
    out_ += s + "\n";
  }
  std::string& out_;
  int indent_;
  bool comments_;
};

template <typename T>
void write_section(std::string& out, const char* key, const char* comment, const T& options, bool comments) {
  T copy = options;  // the visitor takes fields by reference
  Writer w(out, 0, comments);
  w.section(key, comment, [&](auto& s) { visit(s, copy); });
}

}  // namespace

void read_feature_options(ConfigReader& r, FeatureOptions& o) { read_options(r, o, "features"); }
void read_vo_options(ConfigReader& r, VoOptions& o) { read_options(r, o, "vo"); }
void read_filter_options(ConfigReader& r, FilterOptions& o) {
  Reader reader(r);
  visit(reader, o);
  // FilterOptions::IsValid also checks o.imu, which read_pipeline sets from the imu section before validating.
}
void read_coupling_options(ConfigReader& r, CouplingOptions& o) { read_options(r, o, "coupling"); }
void read_alignment_options(ConfigReader& r, AlignmentOptions& o) { read_options(r, o, "alignment"); }
void read_fusion_options(ConfigReader& r, FusionOptions& o) {
  Reader reader(r);
  visit_fusion_rest(reader, o);
}

namespace {

/// Writes `key: value  # comment` lines at one indentation (comments aligned at column 44).
struct SensorWriter {
  std::string& out;
  std::string indent;
  bool comments;
  void operator()(const std::string& text, const char* comment) const {
    std::string s = indent + text;
    if (comments && comment && *comment) {
      if (s.size() < 44) s.resize(44, ' ');
      s += "  # ";
      s += comment;
    }
    out += s + "\n";
  }
};

/// "[a, b, c]" with format_number's figures.
template <std::size_t N>
std::string format_list(const std::array<double, N>& values) {
  std::string s = "[";
  for (std::size_t i = 0; i < N; ++i) s += (i ? ", " : "") + format_number(values[i]);
  return s + "]";
}

void write_camera(const SensorWriter& line, const CameraModel& cam) {
  line("name: " + format_string(cam.name), "");
  line("width: " + std::to_string(cam.width), "px");
  line("height: " + std::to_string(cam.height), "px");
  line("fx: " + format_number(cam.fx), "px");
  line("fy: " + format_number(cam.fy), "px");
  line("cx: " + format_number(cam.cx), "px");
  line("cy: " + format_number(cam.cy), "px");
  line("distortion: " + format_list(cam.distortion), "k1 k2 p1 p2 k3");
  line("depth_scale: " + format_number(cam.depth_scale), "raw depth units per metre");
  line("depth_min: " + format_number(cam.depth_min), "m");
  line("depth_max: " + format_number(cam.depth_max), "m");
  line("depth_sigma_coeff: " + format_number(cam.depth_sigma_coeff), "sigma_z = coeff * z^2, 1/m");
  line("frame_disparity_sigma: " + format_list(cam.frame_disparity_sigma), "per-frame disparity offset, x tilt, y tilt, 1/m");
}

void write_imu(const SensorWriter& line, const ImuNoiseParams& imu) {
  line("name: " + format_string(imu.name), "");
  line("rate_hz: " + format_number(imu.rate_hz), "Hz");
  line("gyro_noise_density: " + format_number(imu.gyro_noise_density), "rad/s/sqrt(Hz)");
  line("gyro_random_walk: " + format_number(imu.gyro_random_walk), "rad/s^2/sqrt(Hz)");
  line("accel_noise_density: " + format_number(imu.accel_noise_density), "m/s^2/sqrt(Hz)");
  line("accel_random_walk: " + format_number(imu.accel_random_walk), "m/s^3/sqrt(Hz)");
  line("gyro_bias_tau: " + format_number(imu.gyro_bias_tau), "s, 0 = random walk");
  line("accel_bias_tau: " + format_number(imu.accel_bias_tau), "s, 0 = random walk");
  line("gyro_bias_init_sigma: " + format_number(imu.gyro_bias_init_sigma), "rad/s");
  line("accel_bias_init_sigma: " + format_number(imu.accel_bias_init_sigma), "m/s^2");
}

void write_calibration(const SensorWriter& line, const CameraImuCalibration& calib) {
  const Pose& T = calib.T_b_c;
  line("T_b_c:", "camera optical frame C in body B");
  line("  q_xyzw: [" + format_number(T.q.x()) + ", " + format_number(T.q.y()) + ", " + format_number(T.q.z()) +
           ", " + format_number(T.q.w()) + "]",
       "Hamilton quaternion x y z w");
  line("  p: [" + format_number(T.p.x()) + ", " + format_number(T.p.y()) + ", " + format_number(T.p.z()) + "]", "m");
  line("td_s: " + format_number(calib.td_s), "s, t_imu = t_cam + td");
}

}  // namespace

std::string to_yaml(const CameraModel& camera, bool comments) {
  std::string out;
  write_camera(SensorWriter{out, "", comments}, camera);
  return out;
}

std::string to_yaml(const ImuNoiseParams& imu, bool comments) {
  std::string out;
  write_imu(SensorWriter{out, "", comments}, imu);
  return out;
}

std::string to_yaml(const CameraImuCalibration& calibration, bool comments) {
  std::string out;
  write_calibration(SensorWriter{out, "", comments}, calibration);
  return out;
}

std::string to_yaml(const PipelineConfig& c, bool comments) {
  std::string out;
  const SensorWriter top{out, "", comments}, inner{out, "  ", comments};
  top("camera:", "intrinsics, distortion, depth (config/cameras/*.yaml keys)");
  write_camera(inner, c.camera);
  top("imu:", "noise densities, bias model (config/imus/*.yaml keys)");
  write_imu(inner, c.imu);
  top("calibration:", "camera in body, time offset");
  write_calibration(inner, c.calibration);
  write_section(out, "features", "feature extraction (frontend/feature_factory.h)", c.features, comments);
  write_section(out, "vo", "visual odometry (frontend/visual_odometry.h)", c.vo, comments);
  write_section(out, "filter", "error-state AFEKF (estimation/filter.h)", c.fusion.filter, comments);
  write_section(out, "coupling", "loose coupling (estimation/coupling.h)", c.fusion.coupling, comments);
  {
    FusionOptions copy = c.fusion;
    Writer w(out, 0, comments);
    w.section("fusion", "the fusion driver (estimation/fusion.h)", [&](auto& s) { visit_fusion_rest(s, copy); });
  }
  write_section(out, "alignment", "static coarse alignment (estimation/alignment.h)", c.alignment, comments);
  return out;
}

}  // namespace vinav
