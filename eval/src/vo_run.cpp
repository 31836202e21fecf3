// VO presets, the `features`/`vo` sections of pipeline files, and the frame loop over a TUM folder.
#include "vinav/eval/vo_run.h"

#include <chrono>
#include <future>
#include <stdexcept>

#include "vinav/eval/config.h"
#include "vinav/eval/config_reader.h"

namespace vinav {

std::vector<std::string> vo_method_names() { return {"default", "paper", "sift", "orb", "sift-f2f", "radial"}; }

bool apply_vo_method(const std::string& name, FeatureOptions* f, VoOptions* vo) {
  if (name == "default" || name == "sift" || name == "orb" || name == "radial") {
    f->method = name;
    vo->mode = VoMode::FrameToKeyframe;
    vo->refine = true;
    vo->ransac.refit.method = AbsoluteOrientationMethod::ClosedForm;
  } else if (name == "paper") {
    f->method = "paper";
    vo->mode = VoMode::FrameToFrame;
    vo->refine = false;
    vo->ransac.refit.method = AbsoluteOrientationMethod::PaperAdjustment;
  } else if (name == "sift-f2f") {
    f->method = "sift";
    vo->mode = VoMode::FrameToFrame;
    vo->refine = false;
    vo->ransac.refit.method = AbsoluteOrientationMethod::ClosedForm;
  } else {
    return false;
  }
  return true;
}

namespace {

template <typename T, typename Read>
void file_or_inline(ConfigReader& r, const std::string& key, T& out, std::vector<std::filesystem::path>& sources,
                    Read read, bool* present = nullptr) {
  if (!r.has(key)) {
    r.section(key);
    return;
  }
  if (present) *present = true;
  if (r.is_scalar(key)) {
    std::filesystem::path path;
    r.get_path(key, path);
    ConfigReader sub = ConfigReader::open(path);
    read(sub, out);
    sub.finish();
    sources.push_back(path);
    return;
  }
  if (!r.is_map(key)) r.fail(key, "expected a file path or an inline map of keys");
  read(r.section(key), out);
}

void read_features(ConfigReader& s, FeatureOptions& f) {
  s.get("method", f.method, {"default", "paper", "radial", "sift", "orb"});
  s.get("preprocessing", f.preprocessing, {"auto", "grey", "E", "H", "C_lambda"});
  s.get("max_keypoints", f.detector.max_keypoints, 0, 100000);
  s.get("contrast_threshold", f.detector.contrast_threshold, Bounds::positive());
  s.get("opencv_max_features", f.opencv.max_features, 0, 100000);
  s.get("sift_contrast_threshold", f.opencv.sift_contrast_threshold, Bounds::positive());
}

void read_vo(ConfigReader& s, VoOptions& vo) {
  s.get_enum("mode", vo.mode, {{"frame_to_keyframe", VoMode::FrameToKeyframe}, {"frame_to_frame", VoMode::FrameToFrame}});
  s.get("ratio", vo.matching.ratio, Bounds::open_closed(0, 1));
  s.get("mutual_check", vo.matching.mutual_check);
  s.get("bilinear_depth", vo.depth.bilinear);
  s.get("pixel_sigma", vo.pixel_sigma, Bounds::positive());
  s.get("refine", vo.refine);
  s.get("local_keyframes", vo.local_keyframes, 1, 100);
  s.get("guided_radius_px", vo.guided_radius_px, Bounds::positive());
  s.get("guided_initial_radius_px", vo.guided_initial_radius_px, Bounds::non_negative());
  s.get("guided_initial_min_inliers", vo.guided_initial_min_inliers, 3, 100000);
  s.get("guided_ratio", vo.guided_ratio, Bounds::open_closed(0, 1));
  s.get("guided_distance_factor", vo.guided_distance_factor, Bounds::positive());
  s.get("rotation_weight_m_per_rad", vo.rotation_weight_m_per_rad, Bounds::non_negative());
  s.get("keyframe_translation_m", vo.keyframe_translation_m, Bounds::positive());
  s.get("keyframe_rotation_rad", vo.keyframe_rotation_rad, Bounds::positive());
  s.get("keyframe_min_inliers", vo.keyframe_min_inliers, 0, 100000);
  s.get("keyframe_min_inlier_ratio", vo.keyframe_min_inlier_ratio, Bounds::closed(0, 0.99));
  s.get("max_keyframes", vo.max_keyframes, 0, 1000000);
  s.get("constant_velocity_prediction", vo.constant_velocity_prediction);
  ConfigReader& r = s.section("ransac");
  r.get("confidence", vo.ransac.confidence, Bounds{0, 1, true, true});
  r.get("max_iterations", vo.ransac.max_iterations, 1, 1000000);
  r.get("min_iterations", vo.ransac.min_iterations, 1, 1000000);
  r.get("inlier_sigmas", vo.ransac.inlier_sigmas, Bounds::positive());
  r.get("min_threshold_m", vo.ransac.min_threshold_m, Bounds::non_negative());
  r.get("min_matches", vo.ransac.min_matches, 3, 100000);
  r.get("min_inliers", vo.ransac.min_inliers, 3, 100000);
  r.get_enum("refit", vo.ransac.refit.method, {{"closed_form", AbsoluteOrientationMethod::ClosedForm},
                                                {"paper", AbsoluteOrientationMethod::PaperAdjustment},
                                                {"four_point", AbsoluteOrientationMethod::FourPoint}});
  r.get("seed", vo.ransac.seed, 0, std::numeric_limits<long long>::max());
  ConfigReader& p = s.section("refinement");
  p.get("max_iterations", vo.refinement.max_iterations, 1, 1000);
  p.get("rounds", vo.refinement.rounds, 1, 100);
  p.get("huber_px", vo.refinement.huber_px, Bounds::positive());
  p.get("outlier_px", vo.refinement.outlier_px, Bounds::positive());
  p.get("min_observations", vo.refinement.min_observations, 4, 100000);
  std::string why;
  if (!vo.IsValid(&why)) throw InputError(s.file(), s.line(""), "invalid vo section: " + why);
}

}  // namespace

VoRunConfig default_vo_run_config(const std::string& method) {
  VoRunConfig c;
  c.method = method;
  if (!apply_vo_method(method, &c.features, &c.vo)) throw std::invalid_argument("unknown --method '" + method + "'");
  return c;
}

VoRunConfig load_vo_run_config(const std::filesystem::path& file, const std::string& method_override) {
  ConfigReader r = ConfigReader::open(file);
  VoRunConfig c;
  c.sources.push_back(file);
  std::vector<std::string> names = vo_method_names();
  r.get("method", c.method, names);
  if (!method_override.empty()) c.method = method_override;
  if (!apply_vo_method(c.method, &c.features, &c.vo))
    throw InputError(file, r.line("method"), "unknown method '" + c.method + "'");
  file_or_inline(r, "camera", c.camera, c.sources, read_camera, &c.has_camera);
  ImuNoiseParams imu;  // read and validated here; the fusion part loads it for itself
  file_or_inline(r, "imu", imu, c.sources, read_imu);
  file_or_inline(r, "calibration", c.calibration, c.sources, read_calibration);
  read_features(r.section("features"), c.features);
  read_vo(r.section("vo"), c.vo);
  r.finish();
  std::string why;
  if (!c.features.IsValid(&why)) throw InputError(file, r.line("features"), "invalid features section: " + why);
  return c;
}

bool VoRunOptions::IsValid(std::string* error) const {
  if (!camera.IsValid(error) || !vo.IsValid(error) || !features.IsValid(error)) return false;
  if (max_frames < 0) {
    if (error) *error = "max_frames must be >= 0";
    return false;
  }
  return true;
}

int VoRunResult::failed() const {
  int n = 0;
  for (const auto& f : frames) n += f.ok() ? 0 : 1;
  return n;
}

std::map<std::string, int> VoRunResult::failure_reasons() const {
  std::map<std::string, int> m;
  for (const auto& f : frames)
    if (!f.ok()) ++m[std::string(to_string(f.absolute.status)) + ": " + f.absolute.reason];
  return m;
}

std::vector<StampedPose> VoRunResult::trajectory() const {
  std::vector<StampedPose> out;
  for (const auto& f : frames)
    if (f.ok()) out.push_back(StampedPose{f.t, f.absolute.q, f.absolute.p});
  return out;
}

std::vector<PoseMeasurement> VoRunResult::absolute_measurements() const {
  std::vector<PoseMeasurement> out;
  for (const auto& f : frames) out.push_back(f.absolute);
  return out;
}

std::vector<PoseMeasurement> VoRunResult::relative_measurements() const {
  std::vector<PoseMeasurement> out;
  for (const auto& f : frames)
    if (f.ok() && f.has_relative) out.push_back(f.relative);
  return out;
}

namespace {

struct LoadedFrame {
  cv::Mat rgb, depth;
  FeatureSet features;
  bool ok = true;
  std::string error;
};

LoadedFrame load_and_extract(const RgbdFrame& frame, const FeatureExtractor& extractor, bool skip_bad) {
  LoadedFrame l;
  try {
    l.rgb = frame.rgb();
    l.depth = frame.depth();
  } catch (const InputError& e) {
    if (!skip_bad) throw;
    l.ok = false;
    l.error = e.what();
    return l;
  }
  l.features = extractor.extract(l.rgb);
  return l;
}

}  // namespace

VoRunResult run_visual_odometry_on(const std::vector<RgbdFrame>& frames_in, const VoRunOptions& o,
                                   const VoFrameCallback& on_frame) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  const auto t0 = std::chrono::steady_clock::now();
  VoRunResult result;
  VisualOdometry vo(o.camera, o.vo, make_feature_extractor(o.features));
  result.extractor_name = vo.extractor().name();
  const int total = o.max_frames > 0 ? std::min<int>(o.max_frames, static_cast<int>(frames_in.size()))
                                     : static_cast<int>(frames_in.size());
  result.frames.reserve(static_cast<size_t>(total));
  const FeatureExtractor& extractor = vo.extractor();
  std::future<LoadedFrame> next;
  if (total > 0 && o.pipelined)
    next = std::async(std::launch::async, load_and_extract, std::cref(frames_in[0]), std::cref(extractor), o.skip_bad);
  for (int i = 0; i < total; ++i) {
    LoadedFrame cur = o.pipelined ? next.get() : load_and_extract(frames_in[i], extractor, o.skip_bad);
    // Features of frame i + 1 are computed on a second thread while frame i is tracked.
    if (o.pipelined && i + 1 < total)
      next = std::async(std::launch::async, load_and_extract, std::cref(frames_in[i + 1]), std::cref(extractor),
                        o.skip_bad);
    const Timestamp t = frames_in[i].t_rgb;
    VoFrameResult r = cur.ok ? vo.process_features(t, std::move(cur.features), cur.depth)
                             : vo.report_failure(t, PoseMeasurement::Status::ImageError, cur.error);
    result.frames.push_back(std::move(r));
    if (on_frame) on_frame(result.frames.back(), i, total);
  }
  result.dataset_frames = static_cast<int>(frames_in.size());
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

VoRunResult run_visual_odometry(const VoRunOptions& o, const VoFrameCallback& on_frame) {
  TumDatasetOptions dopt;
  dopt.policy.skip_bad = o.skip_bad;
  dopt.depth_scale = o.camera.depth_scale;
  dopt.width = o.camera.width;
  dopt.height = o.camera.height;
  const auto t0 = std::chrono::steady_clock::now();
  TumDataset ds = load_tum_dataset(o.dataset, dopt);
  VoRunResult result = run_visual_odometry_on(ds.frames, o, on_frame);
  result.groundtruth = std::move(ds.groundtruth);
  result.unpaired_rgb = ds.unpaired_rgb;
  result.unpaired_depth = ds.unpaired_depth;
  result.skipped_records = ds.skipped.skipped;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace vinav
