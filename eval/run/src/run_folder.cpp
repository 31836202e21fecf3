// frames.csv, the parts of summary.json and the progress bar of `vinav run`.
#include "vinav/eval/run/run_folder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "vinav/eval/config/config.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/time.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

const char* frames_csv_header() {
  return "t,status,reason,keypoints,matches,inliers,rmse_px,ms_detect,ms_describe,ms_match,ms_ransac,ms_total,keyframe";
}

namespace {
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c == '\n' ? ' ' : c;
  }
  return q + "\"";
}
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

std::string frames_csv_row(const VoFrameResult& f) {
  const VoFrameStats& s = f.stats;
  char nums[256];
  std::snprintf(nums, sizeof nums, "%d,%d,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%d", s.keypoints, f.absolute.matches,
                f.absolute.inliers, s.rmse_px, s.ms_detect, s.ms_describe, s.ms_match, s.ms_ransac, s.ms_total,
                s.keyframe ? 1 : 0);
  return format_ns_as_seconds(f.t) + "," + to_string(f.absolute.status) + "," + csv_field(f.absolute.reason) + "," +
         nums;
}

FramesCsvWriter::FramesCsvWriter(const std::filesystem::path& path) : path_(path), out_(path, std::ios::trunc) {
  if (!out_) throw InputError(path, 0, "cannot create frames.csv");
  out_ << frames_csv_header() << "\n" << std::flush;
}

void FramesCsvWriter::append(const VoFrameResult& frame) {
  out_ << frames_csv_row(frame) << "\n" << std::flush;
  if (!out_) throw InputError(path_, 0, "write failed");
}

nlohmann::json stage_timings_json(const std::vector<VoFrameResult>& frames) {
  auto stats = [&](auto get) {
    std::vector<double> v;
    for (const auto& f : frames) v.push_back(get(f.stats));
    nlohmann::json j = nullptr;
    if (v.empty()) return j;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    const size_t rank = static_cast<size_t>(std::ceil(0.99 * n));  // nearest-rank percentile
    return nlohmann::json{{"median", median}, {"p99", v[std::max<size_t>(rank, 1) - 1]}};
  };
  nlohmann::json j;
  j["ms_decode"] = stats([](const VoFrameStats& s) { return s.ms_decode; });
  j["ms_detect"] = stats([](const VoFrameStats& s) { return s.ms_detect; });
  j["ms_describe"] = stats([](const VoFrameStats& s) { return s.ms_describe; });
  j["ms_geometry"] = stats([](const VoFrameStats& s) { return s.ms_geometry; });
  j["ms_match"] = stats([](const VoFrameStats& s) { return s.ms_match; });
  j["ms_ransac"] = stats([](const VoFrameStats& s) { return s.ms_ransac; });
  j["ms_refine"] = stats([](const VoFrameStats& s) { return s.ms_refine; });
  j["ms_total"] = stats([](const VoFrameStats& s) { return s.ms_total; });
  return j;
}

nlohmann::json trajectory_metrics_json(const TumTrajectory& groundtruth, const std::vector<StampedPose>& est,
                                       std::string* note) {
  try {
    const AteResult ate = compute_ate(groundtruth.poses, est, AlignMode::SE3, 0.02);
    nlohmann::json j;
    j["ate"] = to_json(ate);
    try {
      j["rpe_1s"] = to_json(compute_rpe(groundtruth.poses, est, 1.0, DeltaUnit::Seconds));
    } catch (const std::invalid_argument& e) {
      j["rpe_1s"] = nullptr;
      if (note) *note = std::string("RPE 1 s: ") + e.what();
    }
    return j;
  } catch (const std::invalid_argument& e) {
    if (note) *note = std::string("ATE: ") + e.what();
    return nullptr;
  }
}

nlohmann::json run_inputs_json(const RunConfig& c) {
  namespace fs = std::filesystem;
  nlohmann::json in = nlohmann::json::array();
  auto add = [&](const std::string& role, const fs::path& path, bool hash, const std::string& origin) {
    nlohmann::json e{{"role", role}, {"path", path.string()}};
    if (!origin.empty()) e["origin"] = origin;
    std::error_code ec;
    if (!path.empty() && fs::is_regular_file(path, ec)) {
      e["bytes"] = fs::file_size(path, ec);
      if (hash) e["config_hash"] = config_hash(path);
    }
    in.push_back(e);
  };
  if (!c.dataset.empty()) {
    add("dataset", c.dataset, false, "");
    for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt"})
      if (fs::exists(c.dataset / f)) add(f, c.dataset / f, false, "");
  }
  if (!c.imu.empty()) add("imu", c.imu, false, "");
  if (!c.poses.empty()) add("poses", c.poses, false, "");
  if (!c.init_state.empty()) add("init_state", c.init_state, false, "");
  for (const ConfigSource& s : c.sources) add(s.role, s.path, true, s.origin);
  return in;
}

nlohmann::json run_config_json(const RunConfig& c) {
  nlohmann::json windows = nlohmann::json::array();
  for (const TimeWindow& w : c.drop_frames) windows.push_back({w.t0_s, w.t1_s});
  return {{"pipeline", to_yaml(c.pipeline, false)},
          {"run",
           {{"method", c.method},
            {"max_frames", c.max_frames},
            {"skip_bad", c.skip_bad},
            {"pipelined", c.pipelined},
            {"drop_frames_s", windows},
            {"pose_sigma_m", c.pose_sigma_m},
            {"pose_sigma_deg", c.pose_sigma_deg},
            {"init", to_string(c.init)}, {"init_span_s", c.init_span_s}}}};
}

nlohmann::json vo_summary_json(const VoRunResult& run, const RunConfig& c) {
  nlohmann::json j;
  const VoOptions& v = c.pipeline.vo;
  j["method"] = {{"name", c.method},
                 {"extractor", run.extractor_name},
                 {"features", c.pipeline.features.method},
                 {"mode", to_string(v.mode)},
                 {"refine", v.refine},
                 {"local_keyframes", v.local_keyframes},
                 {"ratio", v.matching.ratio},
                 {"refit", to_string(v.ransac.refit.method)},
                 {"camera", c.pipeline.camera.name},
                 {"pipelined", c.pipelined}};
  int keyframes = 0, refined = 0, guided = 0, full_matching = 0, restarts = 0;
  for (const auto& f : run.frames) {
    keyframes += f.stats.keyframe ? 1 : 0, refined += f.stats.refined ? 1 : 0, restarts += f.stats.restarted ? 1 : 0;
    // Step 2 (initial pose against a keyframe) by prediction-guided matching, or by full descriptor matching
    // (no guiding, or the guided attempt fell short and fell back).
    if (f.ok() && f.stats.reference_keyframe >= 0) (f.stats.guided_initial ? guided : full_matching) += 1;
  }
  nlohmann::json reasons = nlohmann::json::object();
  for (const auto& [reason, n] : run.failure_reasons()) reasons[reason] = n;
  j["counts"] = {{"dataset_frames", run.dataset_frames},
                 {"frames", run.frames.size()},
                 {"good_frames", static_cast<int>(run.frames.size()) - run.failed()},
                 {"failed_frames", run.failed()},
                 {"failure_reasons", reasons},
                 {"keyframes", keyframes},
                 {"refined_frames", refined},
                 {"guided_initial_frames", guided},
                 {"full_matching_initial_frames", full_matching},
                 {"restarts", restarts},
                 {"dropped_frames", run.dropped_frames},
                 {"unpaired_rgb", run.unpaired_rgb},
                 {"unpaired_depth", run.unpaired_depth},
                 {"bad_records_skipped", run.skipped_records}};
  // The frames' own error seen against the covariance (VoOptions::jitter_min_ratio): the last estimate, the scale the
  // last frame's covariance carried, and the first frame it was applied to.
  double jitter_ratio = 1.0, jitter_scale = 1.0;
  nlohmann::json jitter_from = nullptr;
  for (const auto& f : run.frames) {
    if (!f.ok()) continue;
    jitter_ratio = f.stats.jitter_ratio, jitter_scale = f.stats.jitter_scale;
    if (jitter_from.is_null() && f.stats.jitter_scale != 1.0) jitter_from = format_ns_as_seconds(f.t);
  }
  j["vo_covariance"] = {{"jitter_ratio", jitter_ratio}, {"jitter_scale", jitter_scale}, {"jitter_applied_from_t", jitter_from}};
  j["timings"] = stage_timings_json(run.frames);
  j["timings"]["frames_per_s"] = run.wall_s > 0 ? run.frames.size() / run.wall_s : 0.0;
  return j;
}

ProgressBar::ProgressBar(std::string label, bool enabled) : label_(std::move(label)), enabled_(enabled), start_s_(now_s()) {}

void ProgressBar::update(int done, int total, const std::string& extra) {
  if (!enabled_) return;
  const double t = now_s();
  if (done < total && last_s_ >= 0 && t - last_s_ < 0.1) return;
  last_s_ = t;
  const int width = 30;
  const int fill = total > 0 ? static_cast<int>(std::round(width * static_cast<double>(done) / total)) : 0;
  const double elapsed = t - start_s_;
  const double fps = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = fps > 0 ? (total - done) / fps : 0.0;
  char line[256];
  std::snprintf(line, sizeof line, "\r%s [%s%s] %d/%d frames  %.1f fps  ETA %.0f s  %s", label_.c_str(),
                std::string(static_cast<size_t>(fill), '=').c_str(), std::string(static_cast<size_t>(width - fill), ' ').c_str(),
                done, total, fps, eta, extra.c_str());
  std::cerr << line << "\033[K" << std::flush;
  drawn_ = true;
}

void ProgressBar::finish() {
  if (enabled_ && drawn_) std::cerr << "\n";
  drawn_ = false;
}

}  // namespace vinav
