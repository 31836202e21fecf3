// LivePipeline on a simulated world: frames and IMU pushed as a live source would (the front end lagging behind),
// and the online result compared with the offline run over the same data — VO poses and the fused trajectory
// must be identical (deterministic replay); plus the drop policy and latency bookkeeping.
#include "vinav/eval/run/live_pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <mutex>
#include <thread>

#include "vinav/eval/run/fusion_run.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/frontend/rgbd_images.h"
#include "vinav/sensors/imu_csv.h"
#include "vinav/sensors/sim/world_dataset.h"
#include "vinav/sensors/tum_dataset.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

namespace fs = std::filesystem;

/// A 2.4 s simulated run (10 Hz camera, 100 Hz IMU), made once per test program.
const fs::path& sim_world() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("vinav_live_pipeline_world_" + std::to_string(::getpid()));
    fs::remove_all(d);
    sim::SimWorldOptions o;
    o.camera_hz = 10.0;
    o.seed = 4;
    sim::write_sim_world(d, {{0.0, 0.0}, {0.6, 0.0}}, o);
    return d;
  }();
  return dir;
}

struct Loaded {
  std::vector<LiveFrame> frames;
  std::vector<ImuSample> imu;
};

Loaded load_world() {
  Loaded l;
  TumDatasetOptions o;
  for (const RgbdFrame& f : load_tum_dataset(sim_world(), o).frames)
    l.frames.push_back(LiveFrame{f.t_rgb, f.t_depth, load_rgb(f), load_depth(f)});
  l.imu = read_imu_csv(sim_world() / "imu.csv").samples;
  return l;
}

FusionOptions fusion_options(CouplingOptions::Mode mode) {
  FusionOptions fo;
  fo.filter.imu = sim::xsens_mti_noise();
  fo.coupling.T_b_c = sim::default_T_b_c();
  fo.coupling.mode = mode;
  return fo;
}

/// Pushes IMU samples in stamp order and each frame 30 ms after its stamp (camera delivery delay), as fast as
/// the machine goes, except that after each frame it lets the front end come within two frames: the filter
/// has to wait for late visual updates, and poses are published while the run goes on.
void push_live(LivePipeline& p, const Loaded& l) {
  size_t f = 0;
  for (const ImuSample& s : l.imu) {
    while (f < l.frames.size() && l.frames[f].t_rgb + 30'000'000 <= s.t) {
      p.push_frame(l.frames[f++]);
      while (p.status().counts.frames_processed + 2 < f) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    p.push_imu(s);
  }
  while (f < l.frames.size()) p.push_frame(l.frames[f++]);
  p.finish();
}

/// Online vs offline with the coupling model configured as mode (Auto: each side resolves it, to relative for VO).
void expect_online_equals_offline(CouplingOptions::Mode mode) {
  const Loaded l = load_world();
  ASSERT_GE(l.frames.size(), 20u);

  // Offline: `vinav run --dataset ... --imu ...` as library calls.
  RunConfig rc = default_run_config();
  rc.dataset = sim_world();
  rc.imu = sim_world() / "imu.csv";
  rc.pipeline.camera = sim::simulated_kinect_v1();
  rc.has_camera = true;
  rc.pipeline.imu = sim::xsens_mti_noise();
  rc.pipeline.fusion = fusion_options(mode);
  rc.pipeline.calibration.T_b_c = sim::default_T_b_c();
  rc.has_calibration = true;
  // The world is 2.4 s long: a batch start over 1 s (both sides alike) leaves the filter time to publish poses.
  rc.init_span_s = 1.0;
  sync_run_config(rc);
  const VoRunResult offline_vo = run_visual_odometry(rc);
  const fs::path out = sim_world() / (std::string("offline_run_") + to_string(mode));
  const bool relative = resolve_coupling_mode(mode, true, false) == CouplingOptions::Mode::Relative;
  const std::vector<PoseMeasurement> meas =
      relative ? offline_vo.relative_measurements() : offline_vo.absolute_measurements();
  run_fusion(rc, out, &meas);
  const TumTrajectory offline_fused = read_tum_trajectory(out / "fused.tum");

  // Online.
  LivePipelineOptions o;
  o.camera = rc.pipeline.camera;
  o.frame_queue = 1000;  // nothing dropped: the comparison needs every frame
  o.fuse = true;
  o.fusion = fusion_options(mode);
  o.max_lag_s = 1000;
  o.batch_start_span_s = rc.init_span_s;
  std::mutex m;
  std::vector<VoFrameResult> vo;
  std::vector<StampedPose> fused, published;
  LivePipeline::Callbacks cb;
  cb.on_frame = [&](const LiveFrameReport& r) {
    std::lock_guard<std::mutex> lock(m);
    vo.push_back(r.vo);
    EXPECT_GE(r.ms_latency, r.ms_track);
  };
  cb.on_fused = [&](const StampedPose& p) { fused.push_back(p); };
  cb.on_pose = [&](const StampedPose& p) { published.push_back(p); };
  LivePipeline live(o, cb);
  push_live(live, l);
  live.rethrow_worker_error();
  const LiveStatus st = live.status();
  EXPECT_EQ(st.counts.frames_dropped, 0u);
  EXPECT_EQ(st.counts.frames_processed, l.frames.size());
  EXPECT_EQ(st.counts.forced_advances, 0u);

  ASSERT_EQ(vo.size(), offline_vo.frames.size());
  for (size_t i = 0; i < vo.size(); ++i) {
    EXPECT_EQ(vo[i].t, offline_vo.frames[i].t);
    EXPECT_EQ(vo[i].absolute.status, offline_vo.frames[i].absolute.status);
    EXPECT_EQ((vo[i].absolute.p - offline_vo.frames[i].absolute.p).norm(), 0.0) << i;
  }
  // fused.tum holds 9 decimals: the online trajectory must agree to that (and stamp for stamp).
  ASSERT_EQ(fused.size(), offline_fused.poses.size()) << "init " << live.init_used();
  double worst = 0;
  for (size_t i = 0; i < fused.size(); ++i) {
    ASSERT_EQ(fused[i].t, offline_fused.poses[i].t) << i;
    worst = std::max(worst, (fused[i].p - offline_fused.poses[i].p).norm());
  }
  EXPECT_LT(worst, 2e-9) << "init " << live.init_used();
  // A moving start: with the relative coupling both sides begin with the batch start, the absolute one does not.
  EXPECT_EQ(live.init_used().find("batch start:") != std::string::npos, relative) << live.init_used();
  // The published pose runs at the IMU rate, ahead of the lagged filter (a prediction: it differs from the final
  // trajectory where later updates corrected it), from the filter's start on: after the batch start's span with
  // the relative coupling.
  const Timestamp t_start =
      l.imu.front().t + (relative ? static_cast<Timestamp>((rc.init_span_s + 0.5) * 1e9) : Timestamp{0});
  const auto after_start = std::count_if(l.imu.begin(), l.imu.end(), [&](const ImuSample& s) { return s.t > t_start; });
  EXPECT_GT(published.size(), 0.5 * static_cast<double>(after_start));
  for (size_t i = 1; i < published.size(); ++i) ASSERT_GT(published[i].t, published[i - 1].t);
}

TEST(LivePipeline, OnlineEqualsOfflineForVoAndFusion) { expect_online_equals_offline(CouplingOptions::Mode::Absolute); }

// The default coupling (Auto) is relative for VO offline: the live pipeline must resolve it the same way.
TEST(LivePipeline, OnlineEqualsOfflineWithTheDefaultCoupling) {
  expect_online_equals_offline(CouplingOptions::Mode::Auto);
}

TEST(LivePipeline, FullQueueDropsTheOldestFrameAndCountsIt) {
  const Loaded l = load_world();
  LivePipelineOptions o;
  o.camera = sim::simulated_kinect_v1();
  o.frame_queue = 1;
  std::vector<Timestamp> processed;
  LivePipeline::Callbacks cb;
  cb.on_frame = [&](const LiveFrameReport& r) { processed.push_back(r.vo.t); };
  LivePipeline live(o, cb);
  for (const LiveFrame& f : l.frames) live.push_frame(f);  // a burst far faster than the front end
  live.finish();
  const LiveStatus st = live.status();
  EXPECT_GT(st.counts.frames_dropped, 0u);
  EXPECT_EQ(st.counts.frames_processed + st.counts.frames_dropped, l.frames.size());
  EXPECT_EQ(processed.size(), st.counts.frames_processed);
  EXPECT_TRUE(std::is_sorted(processed.begin(), processed.end()));
  EXPECT_EQ(processed.back(), l.frames.back().t_rgb);  // the freshest frame is never the one dropped
}

TEST(LivePipeline, OptionsReportAModulesReasonUnderItsKey) {
  LivePipelineOptions o;
  std::string why;
  ASSERT_TRUE(o.IsValid(&why)) << why;
  o.fusion.filter.fading.rho = 2;
  EXPECT_TRUE(o.IsValid(&why)) << why;  // not fused: the filter is not used
  o.fuse = true;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "fusion.filter.fading.rho: expected a number in (0, 1), got 2");
  o = LivePipelineOptions{};
  o.vo.ransac.confidence = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "vo.ransac.confidence: expected a number in (0, 1), got 0");
  o = LivePipelineOptions{};
  o.frame_queue = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "frame_queue: expected an integer >= 1, got 0");
  o = LivePipelineOptions{};
  o.features.method = "surf";
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why.rfind("features.method: ", 0), 0u) << why;
}

}  // namespace
}  // namespace vinav
