// Tests of the TUM RGB-D folder reader on the real 20-frame excerpt and on broken copies of it.
#include "vinav/sensors/tum_dataset.h"

#include <gtest/gtest.h>

#include "temp_files.h"
#include "test_utils.h"
#include "vinav/sensors/time.h"

namespace vinav {
namespace {

using test::TempDir;

const std::filesystem::path kExcerpt = test::data_path("tum_fr1_xyz_20");

TEST(TumDataset, LoadsTheRealExcerpt) {
  const TumDataset ds = load_tum_dataset(kExcerpt);
  ASSERT_EQ(ds.frames.size(), 20u);
  EXPECT_EQ(ds.unpaired_rgb, 0);
  EXPECT_EQ(ds.unpaired_depth, 0);
  EXPECT_EQ(format_ns_as_seconds(ds.frames.front().t_rgb), "1305031102.175304000");
  EXPECT_EQ(format_ns_as_seconds(ds.frames.front().t_depth), "1305031102.160407000");
  EXPECT_EQ(format_ns_as_seconds(ds.frames.back().t_rgb), "1305031102.911185000");
  EXPECT_EQ(format_ns_as_seconds(ds.frames.back().t_depth), "1305031102.926851000");
  for (size_t k = 0; k < ds.frames.size(); ++k) {
    EXPECT_LT(std::abs(ds.frames[k].t_rgb - ds.frames[k].t_depth), 20000000) << k;
    if (k) {
      EXPECT_GT(ds.frames[k].t_rgb, ds.frames[k - 1].t_rgb);
    }
  }
  ASSERT_TRUE(ds.groundtruth.has_value());
  EXPECT_EQ(ds.groundtruth->poses.size(), 277u);
  EXPECT_EQ(ds.accelerometer.size(), 1381u);
  EXPECT_EQ(format_ns_as_seconds(ds.accelerometer.front().t), "1305031101.161629000");
  EXPECT_NEAR(ds.accelerometer.front().accel.norm(), 9.82, 0.05);  // gravity, m/s^2

}

TEST(TumDataset, DepthScaleAndAssociationWindowAreOptions) {
  TumDatasetOptions o;
  o.depth_scale = 1000.0;
  const TumDataset ds = load_tum_dataset(kExcerpt, o);
  EXPECT_DOUBLE_EQ(ds.frames[3].depth_scale, 1000.0);
  o.max_difference_s = 0.005;  // tighter window: fewer pairs, the rest counted as unpaired
  const TumDataset tight = load_tum_dataset(kExcerpt, o);
  EXPECT_LT(tight.frames.size(), 20u);
  EXPECT_EQ(tight.unpaired_rgb, 20 - static_cast<int>(tight.frames.size()));
  EXPECT_EQ(tight.unpaired_depth, tight.unpaired_rgb);
  o.depth_scale = -1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "depth_scale: expected a number > 0, got -1");
  EXPECT_THROW(load_tum_dataset(kExcerpt, o), InputError);
  o = TumDatasetOptions();
  o.height = -1;  // 0 is allowed: not checked
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "height: expected an integer >= 0, got -1");
}

/// A copy of the excerpt's text files with absolute image paths, so that single lines can be broken.
struct BrokenCopy {
  TempDir dir;
  std::string rgb, depth, gt, acc;
  BrokenCopy() {
    rgb = test::read_file(kExcerpt / "rgb.txt");
    depth = test::read_file(kExcerpt / "depth.txt");
    gt = test::read_file(kExcerpt / "groundtruth.txt");
    acc = test::read_file(kExcerpt / "accelerometer.txt");
    std::filesystem::copy(kExcerpt / "rgb", dir.path() / "rgb");
    std::filesystem::copy(kExcerpt / "depth", dir.path() / "depth");
  }
  std::filesystem::path write() {
    dir.write("rgb.txt", rgb);
    dir.write("depth.txt", depth);
    dir.write("groundtruth.txt", gt);
    dir.write("accelerometer.txt", acc);
    return dir.path();
  }
};

/// Replaces the n-th line (1-based) of text.
std::string replace_line(const std::string& text, int n, const std::string& line) {
  size_t start = 0;
  for (int k = 1; k < n; ++k) start = text.find('\n', start) + 1;
  const size_t end = text.find('\n', start);
  return text.substr(0, start) + line + text.substr(end);
}

void expect_input_error(const std::filesystem::path& root, const std::string& file, int line,
                        const std::string& needle) {
  try {
    load_tum_dataset(root);
    ADD_FAILURE() << "no error, expected " << needle;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), root / file) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(TumDataset, MissingFolderAndFiles) {
  EXPECT_THROW(load_tum_dataset("/nonexistent/vinav_tum"), InputError);
  BrokenCopy c;
  const auto root = c.write();
  std::filesystem::remove(root / "depth.txt");
  expect_input_error(root, "depth.txt", 0, "file not found");
  c.write();
  std::filesystem::remove(root / "groundtruth.txt");
  std::filesystem::remove(root / "accelerometer.txt");
  const TumDataset ds = load_tum_dataset(root);  // both optional
  EXPECT_EQ(ds.frames.size(), 20u);
  EXPECT_FALSE(ds.groundtruth.has_value());
  EXPECT_TRUE(ds.accelerometer.empty());
}

TEST(TumDataset, BadLinesNameFileAndLine) {
  struct Case {
    std::string BrokenCopy::*text;  ///< which file of the copy to break
    const char* file;
    int line;
    const char* replacement;
    const char* needle;
  };
  const Case cases[] = {
      {&BrokenCopy::rgb, "rgb.txt", 6, "1305031102.275326", "expected 2 fields"},
      {&BrokenCopy::depth, "depth.txt", 5, "13050311O2.226738 depth/1305031102.226738.png", "is not a decimal number"},
      {&BrokenCopy::rgb, "rgb.txt", 7, "1305031102.175304 rgb/1305031102.175304.png",  // back in time
       "is earlier than the stamp of line 6"},
      {&BrokenCopy::rgb, "rgb.txt", 5, "1305031102.175304 rgb/1305031102.175304.png", "duplicates the stamp of line 4"},
      {&BrokenCopy::rgb, "rgb.txt", 9, "1305031102.375329 rgb/missing.png", "rgb/missing.png not found"},
      {&BrokenCopy::acc, "accelerometer.txt", 10, "1305031101.168000 0.09 nan -5.93", "'nan' is not finite"},
      {&BrokenCopy::gt, "groundtruth.txt", 12, "1305031101.2559 1.3800 0.6185 1.6972 0.6522 0.6187 -0.2952",
       "expected 8 fields"},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(std::string(k.file) + ":" + std::to_string(k.line));
    BrokenCopy c;
    c.*k.text = replace_line(c.*k.text, k.line, k.replacement);
    expect_input_error(c.write(), k.file, k.line, k.needle);
  }
}

TEST(TumDataset, SkipBadCountsAndGoesOn) {
  BrokenCopy c;
  c.rgb = replace_line(c.rgb, 9, "1305031102.375329 rgb/missing.png");
  c.acc = replace_line(c.acc, 10, "1305031101.168000 0.09 inf -5.93");
  const auto root = c.write();
  TumDatasetOptions o;
  o.policy.skip_bad = true;
  const TumDataset ds = load_tum_dataset(root, o);
  EXPECT_EQ(ds.skipped.skipped, 2);
  EXPECT_NE(ds.skipped.first_reason.find("rgb.txt:9:"), std::string::npos) << ds.skipped.first_reason;
  EXPECT_EQ(ds.frames.size(), 19u);
  EXPECT_EQ(ds.unpaired_depth, 1);
  EXPECT_EQ(ds.accelerometer.size(), 1380u);
}

TEST(TumDataset, GroundtruthDuplicateStampAsTheTumTools) {
  BrokenCopy c;
  c.gt = replace_line(c.gt, 13, "1305031101.2459 9 9 9 0 0 0 1");  // line 12 has 1305031101.2459
  const auto root = c.write();
  const TumDataset ds = load_tum_dataset(root);
  EXPECT_EQ(ds.groundtruth->poses.size(), 276u);
  EXPECT_EQ(ds.groundtruth->poses[8].p.x(), 9.0);  // the later line wins
  TumDatasetOptions strict;
  strict.groundtruth_tum_tool_semantics = false;
  EXPECT_THROW(load_tum_dataset(root, strict), InputError);
}

}  // namespace
}  // namespace vinav
