// One VO step of vinav against OpenCV's cv::rgbd::RgbdOdometry::compute on the same real frame pair
// (../shared/data/tum_fr1_xyz frames 0 -> 1), in one process, on one thread (TBB and OpenCV); the ratios to
// RgbdOdometry are printed at the end.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>

#include "ratio_reporter.h"
#include "test_utils.h"
#include "vinav/frontend/rgbd_images.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/tum_dataset.h"

namespace vinav {
namespace {

struct Pair {
  CameraModel camera;
  cv::Mat rgb[2], grey[2], depth[2];
  Timestamp t[2] = {0, 0};
  bool ok = false;
};

const Pair& pair() {
  static const Pair p = [] {
    Pair q;
    const auto root = test::shared_data_path("tum_fr1_xyz");
    if (!std::filesystem::exists(root / "rgb.txt")) return q;
    q.camera = load_camera(test::data_path("../../config/cameras/tum_fr1.yaml"));
    const TumDataset ds = load_tum_dataset(root);
    for (int i = 0; i < 2; ++i) {
      q.rgb[i] = load_rgb(ds.frames[i]);
      cv::cvtColor(q.rgb[i], q.grey[i], cv::COLOR_BGR2GRAY);
      q.depth[i] = load_depth(ds.frames[i]);
      q.t[i] = ds.frames[i].t_rgb;
    }
    q.ok = true;
    return q;
  }();
  return p;
}

void BM_RgbdOdometry(benchmark::State& state) {
  const Pair& p = pair();
  if (!p.ok) return state.SkipWithError("no ../shared/data/tum_fr1_xyz");
  const cv::Matx33d K(p.camera.fx, 0, p.camera.cx, 0, p.camera.fy, p.camera.cy, 0, 0, 1);
  cv::Ptr<cv::rgbd::Odometry> odo = cv::rgbd::RgbdOdometry::create(cv::Mat(K));
  cv::Mat Rt;
  for (auto _ : state) {
    odo->compute(p.grey[1], p.depth[1], cv::Mat(), p.grey[0], p.depth[0], cv::Mat(), Rt);
    benchmark::DoNotOptimize(Rt.data);
  }
}
BENCHMARK(BM_RgbdOdometry)->Unit(benchmark::kMillisecond)->MinTime(2.0);

/// A full vinav VO step on frame 1 (features + matching + RANSAC + refinement) after frame 0 made the keyframe.
/// The step matches the keyframe's points around their projection at the predicted pose (at rest for the second
/// frame, as for every later one at constant velocity); *_FullMatching measures the fallback, descriptor matching.
void vo_step(benchmark::State& state, const std::string& method, bool features_included, bool full_matching = false) {
  const Pair& p = pair();
  if (!p.ok) return state.SkipWithError("no ../shared/data/tum_fr1_xyz");
  RunConfig run = default_run_config(method);
  PipelineConfig& c = run.pipeline;
  if (full_matching) c.vo.guided_initial_radius_px = 0;  // the fallback path: descriptor matching against the keyframe
  const auto extractor = make_feature_extractor(c.features);
  const FeatureSet f1 = extractor->extract(p.rgb[1]);
  int inliers = 0;
  // The odometry of the previous iteration is destroyed while the timer is paused: tearing down a map and an
  // extractor is not part of a step of a running odometry.
  std::optional<VisualOdometry> vo;
  std::optional<VoFrameResult> r;
  FeatureSet copy;
  for (auto _ : state) {
    state.PauseTiming();
    r.reset();
    vo.reset();
    vo.emplace(p.camera, c.vo, make_feature_extractor(c.features));
    vo->process(p.t[0], p.rgb[0], p.depth[0]);
    copy = f1;
    state.ResumeTiming();
    r = features_included ? vo->process(p.t[1], p.rgb[1], p.depth[1])
                          : vo->process_features(p.t[1], std::move(copy), p.depth[1]);
    inliers = r->stats.inliers;
    benchmark::DoNotOptimize(r->absolute.p.data());
  }
  state.counters["inliers"] = inliers;
}

void BM_VinavVoStep_Default(benchmark::State& s) { vo_step(s, "default", true); }
void BM_VinavVoStep_Sift(benchmark::State& s) { vo_step(s, "sift", true); }
void BM_VinavTrackingOnly_Default(benchmark::State& s) { vo_step(s, "default", false); }
void BM_VinavVoStep_Default_FullMatching(benchmark::State& s) { vo_step(s, "default", true, true); }
BENCHMARK(BM_VinavVoStep_Default)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_VinavVoStep_Default_FullMatching)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_VinavVoStep_Sift)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_VinavTrackingOnly_Default)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace vinav

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  // One thread for every contender: the goal is stated per core, and a shared machine disturbs it least.
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
  cv::setNumThreads(1);
  vinav::bench::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const std::string peer = "BM_RgbdOdometry";
  if (reporter.has(peer))
    for (const std::string& name : reporter.names()) {
      if (name == peer) continue;
      const double w = reporter.wall_ms(name), c = reporter.cpu_ms(name);
      std::printf("time ratio %s / RgbdOdometry::compute (one thread): wall %.3f (%.1f vs %.1f ms), CPU %.3f "
                  "(%.1f vs %.1f ms)\n", name.c_str(), w / reporter.wall_ms(peer), w, reporter.wall_ms(peer),
                  c / reporter.cpu_ms(peer), c, reporter.cpu_ms(peer));
    }
  benchmark::Shutdown();
  return 0;
}
