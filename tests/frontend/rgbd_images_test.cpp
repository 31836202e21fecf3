// Tests of the RgbdFrame image decoding (load_rgb, load_depth) on the real 20-frame excerpt and on broken files.
#include "vinav/frontend/rgbd_images.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "temp_files.h"
#include "test_utils.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/tum_dataset.h"

namespace vinav {
namespace {

using test::TempDir;

TEST(RgbdImages, DecodeTheRealExcerpt) {
  const TumDataset ds = load_tum_dataset(test::data_path("tum_fr1_xyz_20"));
  ASSERT_FALSE(ds.frames.empty());
  const cv::Mat rgb = load_rgb(ds.frames[0]);
  EXPECT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.cols, 640);
  EXPECT_EQ(rgb.rows, 480);
  const cv::Mat depth = load_depth(ds.frames[0]);
  ASSERT_EQ(depth.type(), CV_32F);
  const cv::Mat raw = cv::imread(ds.frames[0].depth_path.string(), cv::IMREAD_UNCHANGED);
  int valid = 0;
  for (int v = 0; v < raw.rows; ++v)
    for (int u = 0; u < raw.cols; ++u) {
      const float z = depth.at<float>(v, u);
      ASSERT_FLOAT_EQ(z, raw.at<uint16_t>(v, u) / 5000.0f);
      if (z > 0) {
        ++valid;
        ASSERT_GT(z, 0.3f);
        ASSERT_LT(z, 6.0f);
      }
    }
  EXPECT_GT(valid, 640 * 480 / 2);
}

TEST(RgbdImages, DepthScaleIsApplied) {
  TumDatasetOptions o;
  o.depth_scale = 1000.0;
  const TumDataset ds = load_tum_dataset(test::data_path("tum_fr1_xyz_20"), o);
  const cv::Mat raw = cv::imread(ds.frames[3].depth_path.string(), cv::IMREAD_UNCHANGED);
  EXPECT_FLOAT_EQ(load_depth(ds.frames[3]).at<float>(240, 320), raw.at<uint16_t>(240, 320) / 1000.0f);
}

// load_rgb()/load_depth(): undecodable files, wrong size and wrong type are InputErrors naming the file.
TEST(RgbdImages, ImageErrors) {
  TempDir dir;
  RgbdFrame f;
  f.rgb_path = dir.write("garbage.png", "this is not a png at all");
  f.depth_path = f.rgb_path;
  EXPECT_THROW(load_rgb(f), InputError);
  try {
    load_depth(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), f.rgb_path);
    EXPECT_NE(std::string(e.what()).find("failed to decode"), std::string::npos) << e.what();
  }
  // Wrong size.
  f.rgb_path = dir.path() / "small.png";
  cv::imwrite(f.rgb_path.string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar(1, 2, 3)));
  try {
    load_rgb(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("320x240, expected 640x480"), std::string::npos) << e.what();
  }
  f.expected_width = 320;
  f.expected_height = 240;
  EXPECT_EQ(load_rgb(f).cols, 320);
  // Wrong type: an 8-bit image as depth, a 16-bit grey image as colour.
  f.depth_path = f.rgb_path;
  try {
    load_depth(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("16-bit single channel"), std::string::npos) << e.what();
  }
  f.rgb_path = dir.path() / "grey16.png";
  cv::imwrite(f.rgb_path.string(), cv::Mat(240, 320, CV_16UC1, cv::Scalar(1000)));
  EXPECT_THROW(load_rgb(f), InputError);
  f.depth_path = f.rgb_path;
  EXPECT_FLOAT_EQ(load_depth(f).at<float>(10, 10), 0.2f);
  // Missing.
  f.rgb_path = dir.path() / "gone.png";
  EXPECT_THROW(load_rgb(f), InputError);
}

}  // namespace
}  // namespace vinav
