// The live run served in real time: the real TUM fr1_xyz frames (../shared/data/tum_fr1_xyz) and a semi-real
// 100 Hz IMU (the `vinav simulate imu` spline through their groundtruth, Xsens MTi noise, body = camera) fed through
// run_live, the call behind `vinav live --imu … --calibration identity [--record]`, as a Kinect and an Xsens would
// feed it: each frame and each IMU sample handed over when the wall clock reaches its stamp. A camera rate r other
// than the recording's replays the motion r/29.6 times as fast (frame stamps, IMU and its dynamics time-scaled
// alike), so every rate sees the same images.
//
// For each mode (IMU on/off, recording on/off) it bisects over integer camera rates for the highest one sustained:
// no frame dropped by the front-end queue (capacity 2, drop-oldest), none dropped by the recorder, no visual update
// too late for the filter. At that rate it reports p50/p99 of arrival → pose (the `ms_latency` of summary.json:
// the frame's pose published without IMU, its update in the published filter with IMU).
// Run: make bench, or build/tests/live_replay_bench [--frames=N] [--max-hz=N] [--imu=0|1|both] [--record=0|1|both].
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "test_utils.h"
#include "vinav/eval/config/run_config.h"
#include "vinav/eval/run/live_run.h"
#include "vinav/frontend/rgbd_images.h"
#include "vinav/sensors/sim/imu_synth.h"
#include "vinav/sensors/sim/pose_spline.h"
#include "vinav/sensors/tum_dataset.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// A trajectory played `speed` times as fast: the same path, derivatives scaled by speed (rates) and speed²
/// (accelerations).
class TimeScaled : public sim::Trajectory {
 public:
  TimeScaled(const sim::Trajectory& base, double speed) : base_(base), speed_(speed) {}
  double duration() const override { return base_.duration() / speed_; }
  sim::KinematicState Evaluate(double t) const override {
    sim::KinematicState s = base_.Evaluate(t * speed_);
    s.v_w *= speed_;
    s.a_w *= speed_ * speed_;
    s.omega_b *= speed_;
    s.alpha_b *= speed_ * speed_;
    return s;
  }

 private:
  const sim::Trajectory& base_;
  double speed_;
};

struct Recording {
  std::vector<LiveFrame> frames;  ///< recorded stamps
  std::unique_ptr<sim::PoseSpline> motion;
  double native_hz = 0;
};

Recording load_recording(const fs::path& root, int n_frames) {
  Recording r;
  const TumDataset ds = load_tum_dataset(root);
  for (int i = 0; i < n_frames && i < static_cast<int>(ds.frames.size()); ++i)
    r.frames.push_back(LiveFrame{ds.frames[i].t_rgb, ds.frames[i].t_depth, load_rgb(ds.frames[i]), load_depth(ds.frames[i])});
  r.motion = std::make_unique<sim::PoseSpline>(read_tum_trajectory(root / "groundtruth.txt").poses, sim::PoseSplineOptions{});
  r.native_hz = (r.frames.size() - 1) / (1e-9 * static_cast<double>(r.frames.back().t_rgb - r.frames.front().t_rgb));
  return r;
}

struct Mode {
  bool imu = true, record = false;
  std::string name() const { return std::string(imu ? "imu" : "vo-only") + (record ? "+record" : ""); }
};

struct Trial {
  int hz = 0;
  double camera_hz = 0;  ///< achieved: frames handed over per second, first to last
  std::uint64_t frames = 0, dropped = 0, rec_dropped = 0, too_late = 0, failed = 0;
  double p50_ms = 0, p99_ms = 0, features_ms = 0, track_ms = 0;
  double wall_s = 0;
  bool sustained() const { return frames > 0 && dropped == 0 && rec_dropped == 0 && too_late == 0; }
};

double json_or(const nlohmann::json& j, double fallback) { return j.is_number() ? j.get<double>() : fallback; }

/// One real-time replay at hz through run_live.
Trial replay(const Recording& rec, const RunConfig& config, const Mode& mode, int hz) {
  const double speed = hz / rec.native_hz;
  const Timestamp t0 = rec.motion->t0();
  auto scaled = [&](Timestamp t) { return t0 + static_cast<Timestamp>(std::llround((t - t0) / speed)); };
  std::vector<LiveFrame> frames = rec.frames;  // images shared, stamps replaced
  for (LiveFrame& f : frames) f.t_rgb = scaled(f.t_rgb), f.t_depth = scaled(f.t_depth);
  std::vector<ImuSample> imu;
  if (mode.imu) {
    sim::ImuSynthOptions io;
    io.t0 = t0;
    io.rate_hz = config.pipeline.fusion.filter.imu.rate_hz;
    const TimeScaled body(*rec.motion, speed);
    for (const ImuSample& s : sim::synthesize_imu(body, config.pipeline.fusion.filter.imu, io))
      if (s.t >= frames.front().t_rgb - 1'000'000'000) imu.push_back(s);  // 1 s of IMU before the first frame
  }

  const Timestamp first = mode.imu ? std::min(imu.front().t, frames.front().t_rgb) : frames.front().t_rgb;
  const Clock::time_point wall0 = Clock::now() + std::chrono::milliseconds(200);
  auto due = [&](Timestamp t) { return wall0 + std::chrono::nanoseconds(t - first); };
  // Hands over item i when the wall clock reaches its stamp; waits at most the timeout, as a device read does.
  auto serve = [&](Timestamp t, std::chrono::milliseconds timeout) {
    if (Clock::now() + timeout < due(t)) {
      std::this_thread::sleep_for(timeout);
      return false;
    }
    std::this_thread::sleep_until(due(t));
    return true;
  };
  size_t next_frame = 0, next_imu = 0;
  Clock::time_point first_served, last_served;
  LiveSources sources;
  sources.camera_name = "fr1_xyz replay";
  sources.camera = [&](LiveFrame* f, std::vector<std::pair<Timestamp, Vec3>>*, std::chrono::milliseconds timeout) {
    if (next_frame == frames.size()) return SourceRead::End;
    if (!serve(frames[next_frame].t_rgb, timeout)) return SourceRead::Timeout;
    *f = frames[next_frame++];
    (next_frame == 1 ? first_served : last_served) = Clock::now();
    return SourceRead::Data;
  };
  if (mode.imu) {
    sources.imu_name = "semi-real IMU replay";
    sources.imu = [&](ImuSample* s, std::chrono::milliseconds timeout) {
      if (next_imu == imu.size()) {  // the camera ends the run
        std::this_thread::sleep_for(timeout);
        return SourceRead::Timeout;
      }
      if (!serve(imu[next_imu].t, timeout)) return SourceRead::Timeout;
      *s = imu[next_imu++];
      return SourceRead::Data;
    };
  }

  const PipelineConfig& p = config.pipeline;
  LiveRunOptions ro;  // as cli_live.cpp maps the RunConfig
  ro.pipeline.camera = p.camera;
  ro.pipeline.features = p.features;
  ro.pipeline.vo = p.vo;
  ro.pipeline.fusion = p.fusion;
  ro.pipeline.fusion.zupt = false;
  ro.pipeline.fusion.smooth = false;
  ro.pipeline.alignment = p.alignment;
  ro.calibration = p.calibration;
  ro.out = fs::temp_directory_path() / ("vinav_live_replay_bench_" + std::to_string(::getpid()));
  ro.record = mode.record;
  ro.status_line = false;
  fs::remove_all(ro.out);
  std::atomic<bool> stop{false};
  const LiveRunResult r = run_live(ro, sources, stop);
  fs::remove_all(ro.out);

  Trial t;
  t.hz = hz;
  const nlohmann::json& s = r.summary;
  t.frames = s["counts"]["camera_frames"].get<std::uint64_t>();
  t.camera_hz = (t.frames - 1) / std::chrono::duration<double>(last_served - first_served).count();
  t.wall_s = s["wall_s"].get<double>();
  t.dropped = r.status.counts.frames_dropped;
  t.too_late = r.status.counts.measurements_too_late;
  t.failed = r.status.counts.frames_failed;
  if (mode.record) t.rec_dropped = s["recording"]["frames_dropped"].get<std::uint64_t>();
  const nlohmann::json& lat = s["latency"];
  t.p50_ms = json_or(lat["ms_latency"]["median"], 0);
  t.p99_ms = json_or(lat["ms_latency"]["p99"], 0);
  t.features_ms = json_or(lat["ms_features"]["median"], 0);
  t.track_ms = json_or(lat["ms_track"]["median"], 0);
  return t;
}

/// Registers a finished trial as a benchmark (one iteration of its wall time) so that it shows in the benchmark
/// table with its counters. Trials run before, outside Google Benchmark: the bisection chooses each from the last.
void register_trial(const Mode& mode, const Trial& t) {
  const std::string name = "LiveReplay/" + mode.name() + "/hz:" + std::to_string(t.hz);
  benchmark::RegisterBenchmark(name.c_str(), [t](benchmark::State& state) {
    for (auto _ : state) state.SetIterationTime(t.wall_s);
    state.counters["camera_hz"] = t.camera_hz;
    state.counters["frames"] = static_cast<double>(t.frames);
    state.counters["dropped"] = static_cast<double>(t.dropped);
    state.counters["rec_dropped"] = static_cast<double>(t.rec_dropped);
    state.counters["too_late"] = static_cast<double>(t.too_late);
    state.counters["p50_ms"] = t.p50_ms;
    state.counters["p99_ms"] = t.p99_ms;
    state.counters["features_ms"] = t.features_ms;
    state.counters["track_ms"] = t.track_ms;
  })->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
}

struct Found {
  Mode mode;
  Trial best;            ///< highest sustained (hz 0: none)
  Trial first_failing;   ///< lowest tried that was not (hz 0: none up to max_hz)
};

Found bisect(const Recording& rec, const RunConfig& config, const Mode& mode, int max_hz) {
  Found f;
  f.mode = mode;
  int lo = 0, hi = max_hz + 1;  // lo sustained (0: none yet), hi not (max_hz + 1: not tried)
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    const Trial t = replay(rec, config, mode, mid);
    std::fprintf(stderr, "%s at %d Hz: %s\n", mode.name().c_str(), mid, t.sustained() ? "sustained" : "not sustained");
    register_trial(mode, t);
    if (t.sustained()) lo = mid, f.best = t;
    else hi = mid, f.first_failing = t;
  }
  return f;
}

std::vector<bool> choice(const std::string& v) {
  if (v == "both") return {false, true};
  return {v == "1"};
}

}  // namespace
}  // namespace vinav

int main(int argc, char** argv) {
  using namespace vinav;
  int n_frames = 300, max_hz = 30;
  std::string imu_choice = "both", record_choice = "both";
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* key) { return a.rfind(key, 0) == 0 ? a.substr(std::strlen(key)) : std::string(); };
    if (!value("--frames=").empty()) n_frames = std::atoi(value("--frames=").c_str());
    else if (!value("--max-hz=").empty()) max_hz = std::atoi(value("--max-hz=").c_str());
    else if (!value("--imu=").empty()) imu_choice = value("--imu=");
    else if (!value("--record=").empty()) record_choice = value("--record=");
    else rest.push_back(argv[i]);
  }
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  const fs::path root = test::shared_data_path("tum_fr1_xyz");
  if (!fs::exists(root / "rgb.txt")) {
    std::printf("live_replay_bench: no %s, nothing measured\n", root.string().c_str());
    return 0;
  }
  const Recording rec = load_recording(root, std::max(n_frames, 10));
  RunConfigFiles files;
  files.camera = test::data_path("../../config/cameras/tum_fr1.yaml");
  files.imu_noise = test::data_path("../../config/imus/xsens_mti.yaml");  // the paper's IMU, 100 Hz
  files.calibration = "identity";  // the semi-real IMU's body is the camera
  const RunConfig config = load_run_config(files);

  std::vector<Found> found;
  for (bool imu : choice(imu_choice))
    for (bool record : choice(record_choice)) found.push_back(bisect(rec, config, Mode{imu, record}, max_hz));

  benchmark::RunSpecifiedBenchmarks();
  std::printf("\nlive replay of %zu fr1_xyz frames (recorded at %.1f Hz), queue 2, IMU at %.0f Hz: highest camera rate "
              "with nothing dropped or too late (integer Hz up to %d)\n",
              rec.frames.size(), rec.native_hz, config.pipeline.fusion.filter.imu.rate_hz, max_hz);
  for (const Found& f : found) {
    if (f.best.hz == 0) {
      std::printf("  %-15s none sustained (at %d Hz: %llu dropped, %llu recorder dropped, %llu too late)\n",
                  f.mode.name().c_str(), f.first_failing.hz, static_cast<unsigned long long>(f.first_failing.dropped),
                  static_cast<unsigned long long>(f.first_failing.rec_dropped),
                  static_cast<unsigned long long>(f.first_failing.too_late));
      continue;
    }
    std::printf("  %-15s %2d Hz sustained: latency p50 %.1f ms, p99 %.1f ms (features %.1f ms, tracking %.1f ms median)",
                f.mode.name().c_str(), f.best.hz, f.best.p50_ms, f.best.p99_ms, f.best.features_ms, f.best.track_ms);
    if (f.first_failing.hz > 0)
      std::printf("; %d Hz: %llu dropped, %llu recorder dropped, %llu too late", f.first_failing.hz,
                  static_cast<unsigned long long>(f.first_failing.dropped),
                  static_cast<unsigned long long>(f.first_failing.rec_dropped),
                  static_cast<unsigned long long>(f.first_failing.too_late));
    std::printf("\n");
  }
  benchmark::Shutdown();
  return 0;
}
