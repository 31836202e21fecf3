// filter.png of a fusion run on the EuRoC excerpt: drawn from the epochs run_fusion returns; nothing without epochs.
#include "vinav/eval/report/fusion_plot.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "test_utils.h"
#include "vinav/eval/run/fusion_run.h"

namespace vinav {
namespace {

TEST(FusionPlot, DrawsTheEpochsOfARun) {
  const auto dir = std::filesystem::temp_directory_path() / "vinav_fusion_plot_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  RunConfig o = default_run_config();
  o.imu = test::data_path("euroc_30s/imu0.csv");
  o.poses = test::data_path("euroc_30s/fixes_1hz_seed1.tum");
  const FusionRunSummary s = run_fusion(o, dir);
  ASSERT_EQ(s.epoch_reports.size(), 30u);
  plot_filter_epochs(dir / "filter.png", s.epoch_reports, s.plot_title);
  const cv::Mat plot = cv::imread((dir / "filter.png").string());
  EXPECT_EQ(plot.cols, 1100);
  EXPECT_GT(plot.rows, 600);
  plot_filter_epochs(dir / "none.png", {}, "no epochs");
  EXPECT_FALSE(std::filesystem::exists(dir / "none.png"));
}

}  // namespace
}  // namespace vinav
