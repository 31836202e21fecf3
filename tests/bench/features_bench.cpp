// Speed of vinav's default extractor (grey, DoG, radial ring) against cv::SIFT detectAndCompute on the same real
// frames, in one process; the ratio is printed at the end, beside correct matches per pair of both (k -> k+5 pairs
// of tum_fr1_xyz judged as in tests/accuracy/features_accuracy.cpp), so speed is not bought by detecting less.
// The peer is cv::SIFT with its defaults, one detectAndCompute call on the grey image the VO gives it (BGR2GRAY of
// the same frame, converted before the clock starts); vinav's extractor takes the colour frame, as in the VO, and
// its time includes its own grey conversion.
// Run: make bench, or build-*/features_bench. Arg 0 = all threads, 1 = one thread (TBB and OpenCV).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cstdio>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <memory>
#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "../accuracy/feature_study.h"
#include "ratio_reporter.h"
#include "test_utils.h"

namespace vinav {
namespace {

const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> f = [] {
    std::vector<cv::Mat> v;
    const auto list = study::load_frames(test::shared_data_path("tum_fr1_xyz"));
    for (size_t i = 0; i < list.size() && v.size() < 10; i += 30) v.push_back(cv::imread(list[i].rgb));
    return v;
  }();
  return f;
}

const std::vector<cv::Mat>& grey_frames() {
  static const std::vector<cv::Mat> g = [] {
    std::vector<cv::Mat> v;
    for (const cv::Mat& f : frames()) {
      cv::Mat grey;
      cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
      v.push_back(grey);
    }
    return v;
  }();
  return g;
}

// Variants of vinav's descriptor beside the default: "fast" samples the disc on 25 x 25 instead of 35 x 35 points
// (about half the describe time), "q8" stores 8-bit components, "fast_q8" both.
std::shared_ptr<FeatureExtractor> extractor(const std::string& method) {
  FeatureOptions o;
  o.method = method;
  if (method == "fast" || method == "q8" || method == "fast_q8") {
    o.method = "radial";
    o.ring = radial_ring_options();
    if (method != "q8") o.ring.samples = 25;
    o.ring.quantise = method != "fast";
  }
  return std::shared_ptr<FeatureExtractor>(make_feature_extractor(o).release());
}
const char* const kOurs[] = {"default", "fast", "q8", "fast_q8"};

// Times detect(frame) -> keypoint count over the frames in turn, on one thread (Arg 1) or all (Arg 0).
template <typename Detect>
void time_over_frames(benchmark::State& state, const std::vector<cv::Mat>& f, Detect&& detect) {
  const int threads = state.range(0) == 1 ? 1 : cv::getNumberOfCPUs();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  const int cv_threads = cv::getNumThreads();
  cv::setNumThreads(threads);
  if (f.empty()) {
    state.SkipWithError("no frames in ../shared/data/tum_fr1_xyz");
    return;
  }
  size_t i = 0;
  double keypoints = 0;
  for (auto _ : state) keypoints += detect(f[i++ % f.size()]);
  cv::setNumThreads(cv_threads);
  state.counters["keypoints"] = keypoints / std::max<double>(1, state.iterations());
  state.counters["threads"] = threads;
}

void run(benchmark::State& state, const std::string& method) {
  const auto ex = extractor(method);
  time_over_frames(state, frames(), [&](const cv::Mat& frame) {
    const FeatureSet s = ex->extract(frame);
    benchmark::DoNotOptimize(s.descriptors.data);
    return s.keypoints.size();
  });
}

// The peer: cv::SIFT::create() defaults (upsampled first octave, 3 layers, contrast 0.04, edge 10, all features),
// one detectAndCompute (one pyramid for detection and description) per grey frame.
void BM_cv_sift(benchmark::State& state) {
  const cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  time_over_frames(state, grey_frames(), [&](const cv::Mat& grey) {
    std::vector<cv::KeyPoint> k;
    cv::Mat d;
    sift->detectAndCompute(grey, cv::noArray(), k, d);
    benchmark::DoNotOptimize(d.data);
    return k.size();
  });
}

void BM_vinav_default(benchmark::State& s) { run(s, "default"); }
void BM_vinav_fast(benchmark::State& s) { run(s, "fast"); }
void BM_vinav_q8(benchmark::State& s) { run(s, "q8"); }
void BM_vinav_fast_q8(benchmark::State& s) { run(s, "fast_q8"); }
BENCHMARK(BM_vinav_default)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_vinav_fast)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_vinav_q8)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_vinav_fast_q8)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_cv_sift)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace
}  // namespace vinav

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
#if defined(__GLIBC__)
  // cv::SIFT allocates ~60 MB of pyramid per call. With glibc's adaptive thresholds, whether those come back from the
  // heap or as fresh mmap'd pages (a page fault per 4 KB, every call) depends on what the process allocated before:
  // measured, SIFT alone took 90 ms per frame and 231-386 ms after vinav's benchmarks in the same process. Fixed
  // thresholds keep every contender's buffers on the heap, so each is timed at its own steady state.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
  vinav::bench::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  // Wall time for both thread settings; with one thread also CPU time, which a shared machine disturbs least.
  for (const char* variant : vinav::kOurs)
    for (const char* arg : {"/0", "/1"}) {
      const std::string ours = std::string("BM_vinav_") + variant;
      const std::string a = ours + arg, b = std::string("BM_cv_sift") + arg;
      if (!reporter.has(a) || !reporter.has(b)) continue;
      std::printf("time ratio %s / cv::SIFT (%s): wall %.3f (%.1f vs %.1f ms per frame)", ours.c_str(),
                  arg[1] == '1' ? "one thread" : "all threads", reporter.wall_ms(a) / reporter.wall_ms(b),
                  reporter.wall_ms(a), reporter.wall_ms(b));
      if (arg[1] == '1')
        std::printf(", CPU %.3f (%.1f vs %.1f ms)", reporter.cpu_ms(a) / reporter.cpu_ms(b), reporter.cpu_ms(a),
                    reporter.cpu_ms(b));
      std::printf("\n");
    }
  // Correct matches per pair on the same data, so the ratio is read at known matching quality.
  using namespace vinav;
  study::StudyOptions so;
  so.root = test::shared_data_path("tum_fr1_xyz");
  so.gaps = {5};
  so.angles.clear();
  so.verbose = false;
  for (int k = 0; k <= 285; k += 57) so.ks.push_back(k);
  std::vector<study::Method> methods;
  for (const char* variant : kOurs) methods.push_back({variant, extractor(variant)});
  methods.push_back({"sift", extractor("sift")});
  const study::StudyResult r = study::run_study(methods, so);
  const auto& t = r.by_gap.at(5);
  std::printf("correct matches per pair (k -> k+5, k = 0, 57, ..., 285; %d pairs):", t[0].pairs);
  for (size_t m = 0; m < methods.size(); ++m)
    std::printf("%s %s %.1f (precision %.3f)", m ? "," : "",
                m + 1 < methods.size() ? ("vinav " + methods[m].name).c_str() : "cv::SIFT", t[m].per_pair(t[m].correct),
                t[m].precision());
  std::printf("\n");
  benchmark::Shutdown();
  return 0;
}
