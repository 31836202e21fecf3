// run_live: source threads, the live pipeline, the run folder written while running, the recording, the status
// line and summary.json.
#include "vinav/eval/run/live_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

#include "vinav/eval/run/live_recorder.h"
#include "vinav/eval/run/run_folder.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/time.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

bool LiveRunOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .member("", pipeline)  // its reasons name their own keys ("vo.ransac.confidence: ...")
      .rule("out", !out.empty(), "the run folder must be given")
      .integer("max_frames", max_frames, 0)
      .number("duration_s", duration_s, Bounds::non_negative())
      .ok();
}

namespace {

using Clock = std::chrono::steady_clock;

/// Median and 99th percentile (nearest rank), as stage_timings_json reports the offline stages.
nlohmann::json median_p99(std::vector<double> v) {
  if (v.empty()) return nullptr;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  const size_t rank = static_cast<size_t>(std::ceil(0.99 * n));
  return nlohmann::json{{"median", median}, {"p99", v[std::max<size_t>(rank, 1) - 1]}};
}

struct Latencies {
  std::vector<double> queue, features, handoff, track, fusion, total;
  void add(const LiveFrameReport& r) {
    queue.push_back(r.ms_queue);
    features.push_back(r.ms_features);
    handoff.push_back(r.ms_handoff);
    track.push_back(r.ms_track);
    fusion.push_back(r.ms_fusion);
    total.push_back(r.ms_latency);
  }
  nlohmann::json json() const {
    return {{"ms_queue", median_p99(queue)},     {"ms_features", median_p99(features)},
            {"ms_handoff", median_p99(handoff)}, {"ms_track", median_p99(track)},
            {"ms_fusion", median_p99(fusion)},   {"ms_latency", median_p99(total)}};
  }
};

}  // namespace

LiveRunResult run_live(const LiveRunOptions& o, const LiveSources& sources, const std::atomic<bool>& stop) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("vinav live: " + why);
  if (!sources.camera) throw std::invalid_argument("vinav live: no camera source");
  LivePipelineOptions po = o.pipeline;
  po.fuse = static_cast<bool>(sources.imu);
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec || !fs::is_directory(o.out)) throw InputError(o.out, 0, "cannot create the run folder: " + ec.message());

  FramesCsvWriter frames_csv(o.out / "frames.csv");
  // Appended and flushed pose by pose: a run that is killed keeps every pose written so far.
  TumTrajectoryWriter vo_tum(o.out / "vo.tum", "camera C in the VO world (T_w_c), vinav live");
  std::optional<TumTrajectoryWriter> fused_tum;
  if (po.fuse) fused_tum.emplace(o.out / "fused.tum", "body (IMU) B in world W, vinav live (lagged filter)");
  std::ofstream latency_csv(o.out / "latency.csv", std::ios::binary | std::ios::trunc);
  latency_csv << "t,status,ms_queue,ms_features,ms_handoff,ms_track,ms_fusion,ms_latency,applied\n";
  std::optional<LiveRecorder> recorder;
  if (o.record) {
    LiveRecorderOptions ro;
    ro.camera = po.camera;
    ro.calibration = o.calibration;
    ro.imu = po.fuse;
    ro.accelerometer = true;
    recorder.emplace(o.out / "recording", ro);
  }

  std::mutex out_mutex;  // the run-folder files and the latency record
  Latencies latencies;
  LivePipeline::Callbacks cb;
  cb.on_frame = [&](const LiveFrameReport& r) {
    std::lock_guard<std::mutex> lock(out_mutex);
    frames_csv.append(r.vo);
    if (r.vo.ok()) vo_tum.append(StampedPose{r.vo.t, r.vo.absolute.q, r.vo.absolute.p});
    char buf[256];
    std::snprintf(buf, sizeof buf, ",%s,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%d\n", to_string(r.vo.absolute.status), r.ms_queue,
                  r.ms_features, r.ms_handoff, r.ms_track, r.ms_fusion, r.ms_latency, r.applied ? 1 : 0);
    latency_csv << format_ns_as_seconds(r.vo.t) << buf << std::flush;
    latencies.add(r);
  };
  cb.on_fused = [&](const StampedPose& p) {
    std::lock_guard<std::mutex> lock(out_mutex);
    fused_tum->append(p);
  };
  LivePipeline pipeline(po, cb);

  // Source threads. The first one to end or fail says why the run ended.
  std::atomic<bool> halt{false};
  std::mutex end_mutex;
  std::string ended;
  bool device_failed = false;
  auto end_run = [&](const std::string& why_ended, bool failed) {
    std::lock_guard<std::mutex> lock(end_mutex);
    if (ended.empty()) {
      ended = why_ended;
      device_failed = failed;
    }
    halt = true;
  };
  std::atomic<std::uint64_t> camera_frames{0}, imu_samples{0};
  const double depth_scale = po.camera.depth_scale;
  std::thread camera_thread([&] {
    std::vector<std::pair<Timestamp, Vec3>> accel;
    try {
      while (!halt && !stop) {
        LiveFrame f;
        accel.clear();
        auto record_accel = [&] {
          if (recorder)
            for (const auto& [t, a] : accel) recorder->add_accel(t, a);
        };
        SourceRead r;
        try {
          r = sources.camera(&f, &accel, std::chrono::milliseconds(100));
        } catch (...) {
          record_accel();  // readings that came with the failing call are kept too
          throw;
        }
        record_accel();
        if (r == SourceRead::End) return end_run(sources.camera_name + ": end of stream", false);
        if (r == SourceRead::Timeout) continue;
        // The front end sees the depth exactly as a replay of the recording decodes it.
        const cv::Mat u16 = depth_to_u16(f.depth, depth_scale);
        f.depth = u16_to_depth(u16, depth_scale);
        if (recorder) recorder->add_frame(f.t_rgb, f.bgr, f.t_depth, u16);
        pipeline.push_frame(std::move(f));
        const std::uint64_t n = ++camera_frames;
        if (o.max_frames > 0 && n >= static_cast<std::uint64_t>(o.max_frames)) return end_run("frame limit", false);
      }
    } catch (const std::exception& e) {
      end_run(e.what(), true);
    }
  });
  std::thread imu_thread;
  if (sources.imu) {
    imu_thread = std::thread([&] {
      try {
        while (!halt && !stop) {
          ImuSample s;
          const SourceRead r = sources.imu(&s, std::chrono::milliseconds(100));
          if (r == SourceRead::End) return end_run(sources.imu_name + ": end of stream", false);
          if (r == SourceRead::Timeout) continue;
          if (recorder) recorder->add_imu(s);
          pipeline.push_imu(s);
          ++imu_samples;
        }
      } catch (const std::exception& e) {
        end_run(e.what(), true);
      }
    });
  }

  // Status line twice a second until something ends the run.
  const Clock::time_point t0 = Clock::now();
  Clock::time_point last_status = t0;
  std::uint64_t last_frames = 0, last_imu = 0, last_processed = 0;
  while (!halt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const Clock::time_point now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    if (stop) end_run("stopped by signal", false);
    if (o.duration_s > 0 && elapsed >= o.duration_s) end_run("duration limit", false);
    const double dt = std::chrono::duration<double>(now - last_status).count();
    if (o.status_line && dt >= 0.5) {
      const LiveStatus st = pipeline.status();
      const std::uint64_t f = camera_frames, m = imu_samples;
      std::fprintf(stderr,
                   "\rvinav live %6.1f s | camera %4.1f Hz | imu %5.1f Hz | vo %4.1f Hz | dropped %llu | failed %llu | "
                   "lag %.2f s | pose %+.3f %+.3f %+.3f   ",
                   elapsed, (f - last_frames) / dt, (m - last_imu) / dt, (st.counts.frames_processed - last_processed) / dt,
                   static_cast<unsigned long long>(st.counts.frames_dropped),
                   static_cast<unsigned long long>(st.counts.frames_failed), st.lag_s, st.pose.p.x(), st.pose.p.y(),
                   st.pose.p.z());
      last_frames = f;
      last_imu = m;
      last_processed = st.counts.frames_processed;
      last_status = now;
    }
  }
  if (o.status_line) std::fprintf(stderr, "\n");
  camera_thread.join();
  if (imu_thread.joinable()) imu_thread.join();
  pipeline.finish();
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();

  LiveRunResult result;
  result.ended = ended;
  result.device_failed = device_failed;
  result.status = pipeline.status();
  nlohmann::json recording = nullptr;
  if (recorder) {
    recorder->finish(ended);
    const LiveRecorderCounts rc = recorder->counts();
    recording = {{"folder", (o.out / "recording").string()},
                 {"frames", rc.frames},
                 {"frames_dropped", rc.frames_dropped},
                 {"imu_samples", rc.imu_samples},
                 {"accelerometer_samples", rc.accel_samples}};
  }
  const LiveCounts& c = result.status.counts;
  nlohmann::json& s = result.summary;
  s["vinav_version"] = VINAV_VERSION;
  s["ended"] = ended;
  s["device_failed"] = device_failed;
  s["sources"] = {{"camera", sources.camera_name}, {"imu", sources.imu ? nlohmann::json(sources.imu_name) : nullptr}};
  if (sources.camera_counts) s["source_counts"]["camera"] = sources.camera_counts();
  s["wall_s"] = wall_s;
  s["counts"] = {{"camera_frames", camera_frames.load()},
                 {"frames_processed", c.frames_processed},
                 {"frames_dropped", c.frames_dropped},
                 {"frames_failed", c.frames_failed},
                 {"imu_samples", c.imu_in},
                 {"imu_out_of_order", c.imu_out_of_order},
                 {"epochs", c.epochs},
                 {"measurements_too_late", c.measurements_too_late},
                 {"measurements_before_start", c.measurements_before_start},
                 {"forced_advances", c.forced_advances}};
  s["rates_hz"] = {{"camera", wall_s > 0 ? camera_frames.load() / wall_s : 0.0},
                   {"vo", wall_s > 0 ? c.frames_processed / wall_s : 0.0},
                   {"imu", wall_s > 0 ? c.imu_in / wall_s : 0.0}};
  s["latency"] = latencies.json();
  s["filter_init"] = pipeline.init_used();
  s["recording"] = recording;
  write_file_atomically(o.out / "summary.json", s.dump(2) + "\n");
  pipeline.rethrow_worker_error();
  return result;
}

}  // namespace vinav
