// The live pipeline served in real time: real TUM fr1_xyz frames (../shared/data/tum_fr1_xyz, 100 frames) pushed at
// a fixed camera rate through LivePipeline (VO only; the IMU costs ~1 µs a sample, backend_bench), with and without
// a recording, as a Kinect source would push them. Counters: frames dropped by the front-end queue (capacity 2,
// drop-oldest), recorder drops, p50/p99 latency from arrival to the frame's pose, and the rate the front end
// achieved. "Sustained" means no frame dropped anywhere. The first 5 frames (warm-up) are not in the latencies.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include "test_utils.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/run/live_pipeline.h"
#include "vinav/eval/run/live_recorder.h"
#include "vinav/frontend/rgbd_images.h"
#include "vinav/sensors/tum_dataset.h"

namespace vinav {
namespace {

constexpr int kFrames = 100;
constexpr int kWarmup = 5;

struct Frames {
  CameraModel camera;
  std::vector<LiveFrame> frames;
  std::vector<cv::Mat> depth_u16;
  bool ok = false;
};

const Frames& frames() {
  static const Frames f = [] {
    Frames q;
    const auto root = test::shared_data_path("tum_fr1_xyz");
    if (!std::filesystem::exists(root / "rgb.txt")) return q;
    q.camera = load_camera(test::data_path("../../config/cameras/tum_fr1.yaml"));
    const TumDataset ds = load_tum_dataset(root);
    for (int i = 0; i < kFrames && i < static_cast<int>(ds.frames.size()); ++i) {
      LiveFrame lf{ds.frames[i].t_rgb, ds.frames[i].t_depth, load_rgb(ds.frames[i]), load_depth(ds.frames[i])};
      q.depth_u16.push_back(depth_to_u16(lf.depth, q.camera.depth_scale));
      q.frames.push_back(std::move(lf));
    }
    q.ok = true;
    return q;
  }();
  return f;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * v.size())) - 1)];
}

void BM_LiveReplay(benchmark::State& state) {
  const Frames& f = frames();
  if (!f.ok) return state.SkipWithError("no ../shared/data/tum_fr1_xyz");
  const double rate_hz = static_cast<double>(state.range(0));
  const bool record = state.range(1) != 0;
  for (auto _ : state) {
    LivePipelineOptions o;
    o.camera = f.camera;
    std::mutex m;
    std::vector<double> latency;
    LivePipeline::Callbacks cb;
    cb.on_frame = [&](const LiveFrameReport& r) {
      std::lock_guard<std::mutex> lock(m);
      latency.push_back(r.ms_latency);
    };
    const auto dir = std::filesystem::temp_directory_path() / ("vinav_live_bench_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::optional<LiveRecorder> recorder;
    if (record) {
      LiveRecorderOptions ro;
      ro.camera = f.camera;
      recorder.emplace(dir, ro);
    }
    LivePipeline live(o, cb);
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < f.frames.size(); ++i) {
      std::this_thread::sleep_until(t0 + period * static_cast<long>(i));
      if (recorder) recorder->add_frame(f.frames[i].t_rgb, f.frames[i].bgr, f.frames[i].t_depth, f.depth_u16[i]);
      live.push_frame(f.frames[i]);
    }
    live.finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::uint64_t rec_dropped = 0;
    if (recorder) {
      recorder->finish("benchmark done");
      rec_dropped = recorder->counts().frames_dropped;
    }
    std::filesystem::remove_all(dir);
    const LiveStatus st = live.status();
    std::vector<double> steady(latency.begin() + std::min<size_t>(kWarmup, latency.size()), latency.end());
    state.counters["rate_hz"] = rate_hz;
    state.counters["dropped"] = static_cast<double>(st.counts.frames_dropped);
    state.counters["rec_dropped"] = static_cast<double>(rec_dropped);
    state.counters["vo_hz"] = st.counts.frames_processed / wall;
    state.counters["p50_ms"] = percentile(steady, 0.5);
    state.counters["p99_ms"] = percentile(steady, 0.99);
    state.counters["sustained"] = (st.counts.frames_dropped == 0 && rec_dropped == 0) ? 1 : 0;
    std::printf("live replay %4.0f Hz %-12s dropped %3llu / %zu, recorder dropped %llu, latency p50 %.1f ms p99 %.1f ms\n",
                rate_hz, record ? "recording" : "no recording", static_cast<unsigned long long>(st.counts.frames_dropped),
                f.frames.size(), static_cast<unsigned long long>(rec_dropped), percentile(steady, 0.5),
                percentile(steady, 0.99));
  }
}
BENCHMARK(BM_LiveReplay)
    ->ArgsProduct({{2, 5, 10, 15, 20, 30}, {0, 1}})
    ->ArgNames({"hz", "record"})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace vinav
