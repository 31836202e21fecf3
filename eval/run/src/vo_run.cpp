// VO presets, the `features`/`vo` sections of pipeline files, and the frame loop over a TUM folder.
#include "vinav/eval/run/vo_run.h"

#include <chrono>
#include <future>
#include <stdexcept>

#include "vinav/eval/config/config.h"
#include "vinav/eval/config/config_reader.h"
#include "vinav/frontend/rgbd_images.h"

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

VoRunConfig default_vo_run_config(const std::string& method) {
  VoRunConfig c;
  c.method = method;
  if (!apply_vo_method(method, &c.features, &c.vo)) throw std::invalid_argument("unknown --method '" + method + "'");
  return c;
}

VoRunConfig load_vo_run_config(const std::filesystem::path& file, const std::string& method_override) {
  // One file format for every command: the preset (`method:`) is applied first, then the pipeline reader of
  // config.h reads every section (camera, imu, calibration, features, vo, filter, ...) over it.
  ConfigReader r = ConfigReader::open(file);
  VoRunConfig c;
  r.get("method", c.method, vo_method_names());
  if (!method_override.empty()) c.method = method_override;
  PipelineConfig pipeline;
  pipeline.sources.push_back(file);
  if (!apply_vo_method(c.method, &pipeline.features, &pipeline.vo))
    throw InputError(file, r.line("method"), "unknown method '" + c.method + "'");
  c.has_camera = r.has("camera");
  read_pipeline(r, pipeline);
  r.finish();
  // --method on the command line beats the file's keys for what the preset sets.
  if (!method_override.empty()) apply_vo_method(method_override, &pipeline.features, &pipeline.vo);
  c.camera = pipeline.camera;
  c.calibration = pipeline.calibration;
  c.features = pipeline.features;
  c.vo = pipeline.vo;
  c.fusion = pipeline.fusion;
  c.alignment = pipeline.alignment;
  c.sources = pipeline.sources;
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
  double ms_decode = 0;
};

LoadedFrame decode(const RgbdFrame& frame, bool skip_bad) {
  const auto t0 = std::chrono::steady_clock::now();
  LoadedFrame l;
  try {
    l.rgb = load_rgb(frame);
    l.depth = load_depth(frame);
  } catch (const InputError& e) {
    if (!skip_bad) throw;
    l.ok = false;
    l.error = e.what();
  }
  l.ms_decode = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return l;
}

LoadedFrame extract(LoadedFrame l, const FeatureExtractor& extractor) {
  if (l.ok) l.features = extractor.extract(l.rgb);
  return l;
}

/// Frames in order, decoded and with features. Pipelined, three frames are in flight: while the caller tracks frame
/// i, frame i + 1's features are extracted on one worker and frame i + 2's images decoded on another (PNG decoding
/// is a third of a frame's work and needs no other stage). Errors of a worker surface in next().
class FramePipeline {
 public:
  FramePipeline(const std::vector<RgbdFrame>& frames, int total, const FeatureExtractor& extractor, bool skip_bad,
                bool pipelined)
      : frames_(frames), total_(total), extractor_(extractor), skip_bad_(skip_bad), pipelined_(pipelined) {
    if (!pipelined_) return;
    start_decode(0);
    start_extract(0);
    start_decode(1);
  }
  LoadedFrame next() {
    const int i = next_++;
    if (!pipelined_) return extract(decode(frames_[i], skip_bad_), extractor_);
    LoadedFrame cur = extracted_.get();
    start_extract(i + 1);
    start_decode(i + 2);
    return cur;
  }

 private:
  void start_decode(int i) {
    if (i < total_) decoded_ = std::async(std::launch::async, decode, std::cref(frames_[i]), skip_bad_);
  }
  void start_extract(int i) {
    if (i >= total_) return;
    extracted_ = std::async(std::launch::async, [this, d = std::move(decoded_)]() mutable {
      return extract(d.get(), extractor_);
    });
  }
  const std::vector<RgbdFrame>& frames_;
  const int total_;
  const FeatureExtractor& extractor_;
  const bool skip_bad_, pipelined_;
  int next_ = 0;
  std::future<LoadedFrame> decoded_, extracted_;
};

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
  FramePipeline pipeline(frames_in, total, vo.extractor(), o.skip_bad, o.pipelined);
  for (int i = 0; i < total; ++i) {
    LoadedFrame cur = pipeline.next();
    const Timestamp t = frames_in[i].t_rgb;
    VoFrameResult r = cur.ok ? vo.process_features(t, std::move(cur.features), cur.depth)
                             : vo.report_failure(t, PoseMeasurement::Status::ImageError, cur.error);
    r.stats.ms_decode = cur.ms_decode;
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
