// The frame loop of the visual odometry over a TUM folder, as a RunConfig says.
#include "vinav/eval/run/vo_run.h"

#include <algorithm>
#include <chrono>
#include <future>
#include <stdexcept>

#include "vinav/frontend/rgbd_images.h"
#include "vinav/sensors/time.h"

namespace vinav {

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
  l.ms_decode = ms_since(t0);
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
  FramePipeline(const std::vector<const RgbdFrame*>& frames, const FeatureExtractor& extractor, bool skip_bad,
                bool pipelined)
      : frames_(frames), total_(static_cast<int>(frames.size())), extractor_(extractor), skip_bad_(skip_bad),
        pipelined_(pipelined) {
    if (!pipelined_) return;
    start_decode(0);
    start_extract(0);
    start_decode(1);
  }
  LoadedFrame next() {
    const int i = next_++;
    if (!pipelined_) return extract(decode(*frames_[i], skip_bad_), extractor_);
    LoadedFrame cur = extracted_.get();
    start_extract(i + 1);
    start_decode(i + 2);
    return cur;
  }

 private:
  void start_decode(int i) {
    if (i < total_) decoded_ = std::async(std::launch::async, decode, std::cref(*frames_[i]), skip_bad_);
  }
  void start_extract(int i) {
    if (i >= total_) return;
    extracted_ = std::async(std::launch::async, [this, d = std::move(decoded_)]() mutable {
      return extract(d.get(), extractor_);
    });
  }
  const std::vector<const RgbdFrame*>& frames_;
  const int total_;
  const FeatureExtractor& extractor_;
  const bool skip_bad_, pipelined_;
  int next_ = 0;
  std::future<LoadedFrame> decoded_, extracted_;
};

}  // namespace

VoRunResult run_visual_odometry_on(const std::vector<RgbdFrame>& frames_all, const RunConfig& c,
                                   const VoFrameCallback& on_frame) {
  std::string why;
  if (!c.IsValid(&why)) throw std::invalid_argument(why);
  const PipelineConfig& p = c.pipeline;
  const auto t0 = std::chrono::steady_clock::now();
  VoRunResult result;
  result.dataset_frames = static_cast<int>(frames_all.size());
  // The first max_frames frames, less those inside a visual outage (drop_frames, seconds from the first frame).
  const size_t n_all = c.max_frames > 0 ? std::min<size_t>(c.max_frames, frames_all.size()) : frames_all.size();
  std::vector<const RgbdFrame*> frames_in;
  frames_in.reserve(n_all);
  if (!frames_all.empty()) result.first_frame_t = frames_all.front().t_rgb;
  for (size_t i = 0; i < n_all; ++i) {
    const double t_s = (frames_all[i].t_rgb - result.first_frame_t) * 1e-9;
    bool dropped = false;
    for (const TimeWindow& w : c.drop_frames) dropped |= w.contains(t_s);
    if (dropped)
      ++result.dropped_frames;
    else
      frames_in.push_back(&frames_all[i]);
  }
  VisualOdometry vo(p.camera, p.vo, make_feature_extractor(p.features));
  result.extractor_name = vo.extractor().name();
  const int total = static_cast<int>(frames_in.size());
  result.frames.reserve(static_cast<size_t>(total));
  FramePipeline pipeline(frames_in, vo.extractor(), c.skip_bad, c.pipelined);
  for (int i = 0; i < total; ++i) {
    LoadedFrame cur = pipeline.next();
    const Timestamp t = frames_in[i]->t_rgb;
    VoFrameResult r = cur.ok ? vo.process_features(t, std::move(cur.features), cur.depth, frames_in[i]->t_depth)
                             : vo.report_failure(t, PoseMeasurement::Status::ImageError, cur.error);
    r.stats.ms_decode = cur.ms_decode;
    result.frames.push_back(std::move(r));
    if (on_frame) on_frame(result.frames.back(), i, total);
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

VoRunResult run_visual_odometry(const RunConfig& c, const VoFrameCallback& on_frame) {
  const CameraModel& camera = c.pipeline.camera;
  TumDatasetOptions dopt;
  dopt.policy.skip_bad = c.skip_bad;
  dopt.depth_scale = camera.depth_scale;
  dopt.width = camera.width;
  dopt.height = camera.height;
  const auto t0 = std::chrono::steady_clock::now();
  TumDataset ds = load_tum_dataset(c.dataset, dopt);
  VoRunResult result = run_visual_odometry_on(ds.frames, c, on_frame);
  result.groundtruth = std::move(ds.groundtruth);
  result.unpaired_rgb = ds.unpaired_rgb;
  result.unpaired_depth = ds.unpaired_depth;
  result.skipped_records = ds.skipped.skipped;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace vinav
