// Long-run soak of the visual odometry: the 300 real fr1_xyz frames played forwards and backwards (0 … 299 … 1 …)
// for 10,000 frames at 30 Hz stamps through the pipelined runner of `vinav run`; prints, per block of 1,000 frames,
// resident memory (VmRSS, VmHWM), keyframes held, failed frames and ms per frame (wall and the tracker's median), so
// that a map or cache growing with time shows up as a slope. Run: make bench, or build/tests/vo_soak_bench
// [--frames N] [--max-keyframes K] (K = -1: the VO default).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "test_utils.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/tum_dataset.h"

namespace {

/// A field of /proc/self/status in MiB (VmRSS, VmHWM); -1 where it cannot be read.
double status_mib(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + ":", 0) == 0) return std::atof(line.c_str() + key.size() + 1) / 1024.0;
  return -1;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vinav;
  int n_frames = 10000, max_keyframes = -1;
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames") n_frames = std::atoi(argv[++i]);
    else if (a == "--max-keyframes") max_keyframes = std::atoi(argv[++i]);
  }
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (!std::filesystem::exists(root / "rgb.txt")) {
    std::printf("vo_soak_bench: no %s, nothing measured\n", root.string().c_str());
    return 0;
  }
  const TumDataset ds = load_tum_dataset(root);
  const int n = static_cast<int>(ds.frames.size());
  std::vector<RgbdFrame> frames;
  frames.reserve(static_cast<size_t>(n_frames));
  for (int k = 0; static_cast<int>(frames.size()) < n_frames; ++k) {
    const int period = 2 * (n - 1), p = k % period;
    RgbdFrame f = ds.frames[static_cast<size_t>(p < n ? p : period - p)];
    f.t_rgb = f.t_depth = static_cast<Timestamp>(k) * 1000000000LL / 30;  // 30 Hz stamps
    frames.push_back(f);
  }
  RunConfig o = default_run_config("default");
  o.pipeline.camera = load_camera(test::data_path("../../config/cameras/tum_fr1.yaml"));
  o.has_camera = true;
  if (max_keyframes >= 0) o.pipeline.vo.max_keyframes = max_keyframes;
  std::printf("vo_soak_bench: %d frames (fr1_xyz forwards and backwards), method default, max_keyframes %d, "
              "%zu bytes of run result per frame\n", n_frames, o.pipeline.vo.max_keyframes, sizeof(VoFrameResult));
  std::printf("%8s %10s %10s %10s %8s %14s %16s\n", "frames", "VmRSS MiB", "VmHWM MiB", "keyframes", "failed",
              "wall ms/frame", "median ms_total");
  using Clock = std::chrono::steady_clock;
  auto block_start = Clock::now();
  std::vector<double> block_ms;
  int failed = 0;
  run_visual_odometry_on(frames, o, [&](const VoFrameResult& r, int i, int total) {
    block_ms.push_back(r.stats.ms_total);
    failed += r.ok() ? 0 : 1;
    if ((i + 1) % 1000 != 0 && i + 1 != total) return;
    const double wall = std::chrono::duration<double, std::milli>(Clock::now() - block_start).count();
    std::printf("%8d %10.1f %10.1f %10d %8d %14.2f %16.2f\n", i + 1, status_mib("VmRSS"), status_mib("VmHWM"),
                r.stats.keyframes_in_map, failed, wall / block_ms.size(), median(block_ms));
    std::fflush(stdout);
    block_ms.clear();
    block_start = Clock::now();
  });
  return 0;
}
