// Tests of the TUM trajectory reader/writer: exact stamps, header, TUM-tool semantics, every bad input.
#include "vinav/sensors/tum_trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "bad_record_checks.h"
#include "temp_files.h"
#include "test_utils.h"
#include "vinav/sensors/time.h"

namespace vinav {
namespace {

using test::BadCase;
using test::expect_bad_line;
using test::expect_skipped_once;
using test::TempDir;

TEST(TumTrajectory, ReadsStampsExactlyAndAsTheDoublesTheTextParsesTo) {
  TempDir dir;
  const auto p = dir.write("a.tum",
                           "# frame: world_mocap\n"
                           "# timestamp tx ty tz qx qy qz qw\n"
                           "1305031101.1659 1.3800 0.6185 1.6972 0.6522 0.6187 -0.2952 -0.3236\n"
                           "\n"
                           "1305031102.175304000\t1,2,3 0 0 0 2\r\n");
  const TumTrajectory t = read_tum_trajectory(p);
  EXPECT_EQ(t.frame, "world_mocap");
  ASSERT_EQ(t.poses.size(), 2u);
  ASSERT_EQ(t.stamps_s.size(), 2u);
  EXPECT_EQ(t.poses[0].t, 1305031101165900000LL);
  EXPECT_EQ(t.poses[1].t, 1305031102175304000LL);
  EXPECT_EQ(t.stamps_s[0], std::strtod("1305031101.1659", nullptr));
  EXPECT_EQ(t.stamps_s[1], std::strtod("1305031102.175304000", nullptr));
  EXPECT_DOUBLE_EQ(t.poses[0].p.x(), 1.38);
  // Quaternion normalised, stored Hamilton w x y z from the file's x y z w.
  EXPECT_NEAR(t.poses[0].q.norm(), 1.0, 1e-15);
  EXPECT_NEAR(t.poses[1].q.w(), 1.0, 1e-15);
  EXPECT_EQ(t.poses[1].p, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(t.skipped.skipped, 0);
}

TEST(TumTrajectory, RealGroundtruthExcerpt) {
  const TumTrajectory t = read_tum_trajectory(test::data_path("tum_fr1_xyz_20/groundtruth.txt"));
  EXPECT_EQ(t.poses.size(), 277u);
  EXPECT_EQ(t.frame, "");
  EXPECT_EQ(format_ns_as_seconds(t.poses.front().t), "1305031101.165900000");
  EXPECT_EQ(format_ns_as_seconds(t.poses.back().t), "1305031103.925800000");
}

TEST(TumTrajectory, WriteReadRoundTrip) {
  TempDir dir;
  std::vector<StampedPose> poses;
  std::srand(7);
  for (int i = 0; i < 50; ++i) {
    StampedPose s;
    s.t = 1305031101000000000LL + i * 33333333LL + (i % 7);  // odd ns survive exactly
    s.q = Eigen::Quaterniond(Eigen::Vector4d::Random()).normalized();
    s.p = Eigen::Vector3d::Random() * 10.0;
    poses.push_back(s);
  }
  const auto p = dir.path() / "out.tum";
  write_tum_trajectory(p, poses, "world", "made by a test\nsecond comment line");
  const std::string text = test::read_file(p);
  EXPECT_EQ(text.rfind("# frame: world\n# made by a test\n# second comment line\n", 0), 0u) << text.substr(0, 200);
  EXPECT_FALSE(std::filesystem::exists(p.string() + ".tmp"));
  const TumTrajectory t = read_tum_trajectory(p);
  EXPECT_EQ(t.frame, "world");
  ASSERT_EQ(t.poses.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(t.poses[i].t, poses[i].t);
    EXPECT_EQ(t.stamps_s[i], tum_stamp_seconds(poses[i].t));
    EXPECT_LT((t.poses[i].p - poses[i].p).norm(), 1e-8);
    EXPECT_LT(t.poses[i].q.angularDistance(poses[i].q), 1e-10);
  }
  const TumTrajectory mem = make_tum_trajectory(poses, "world");
  EXPECT_EQ(mem.stamps_s, t.stamps_s);
}

TEST(TumTrajectory, WriteRefusesNaN) {
  TempDir dir;
  std::vector<StampedPose> poses(2);
  poses[1].t = 5;
  poses[1].p.x() = std::nan("");
  EXPECT_THROW(write_tum_trajectory(dir.path() / "x.tum", poses, "w"), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.tum"));
}

TEST(TumTrajectory, MissingFile) {
  try {
    read_tum_trajectory("/nonexistent/vinav/none.tum");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/vinav/none.tum: file not found"), std::string::npos);
  }
}

// Each bad line is reported with file and line number, and what is wrong with it.
TEST(TumTrajectory, MalformedLinesNameFileLineAndColumn) {
  const std::vector<BadCase> cases = {
      {"1.0 1 2 3 0 0 0", "expected 8 fields"},
      {"1.0 1 2 3 0 0 0 1 9", "expected 8 fields"},
      {"1.0x 1 2 3 0 0 0 1", "column 1: timestamp '1.0x' is not a decimal number"},
      {"1.0 1 abc 3 0 0 0 1", "column 7: ty 'abc' is not a number"},
      {"1.0 1 2 nan 0 0 0 1", "tz is 'nan', expected a finite number"},
      {"1.0 1 2 3 0 0 0 inf", "qw is 'inf'"},
      {"1.0 1 2 3 0 0 0 0", "zero norm"},
      {"0.5 1 2 3 0 0 0 1", "is earlier than the stamp of line 2"},
      {"0.9 1 2 3 0 0 0 1", "duplicates the stamp of line 2"},
  };
  for (const BadCase& c : cases) {
    TempDir dir;
    const auto p = dir.write("bad.tum", "# h\n0.9 0 0 0 0 0 0 1\n" + c.line + "\n1.5 0 0 0 0 0 0 1\n");
    expect_bad_line([&] { read_tum_trajectory(p); }, p, 3, c);
    // With skip_bad the line is skipped and counted, the rest is read.
    TumReadOptions o;
    o.policy.skip_bad = true;
    const TumTrajectory t = read_tum_trajectory(p, o);
    expect_skipped_once(t.poses.size(), 2, t.skipped, p.string() + ":3: ", c);
  }
}

TEST(TumTrajectory, TumToolSemanticsSortAndLaterDuplicateWins) {
  TempDir dir;
  const auto p = dir.write("u.tum",
                           "3.0 3 0 0 0 0 0 1\n"
                           "1.0 1 0 0 0 0 0 1\n"
                           "2.0 2 0 0 0 0 0 1\n"
                           "1.00 9 0 0 0 0 0 1\n");  // same double as "1.0": this later line wins
  EXPECT_THROW(read_tum_trajectory(p), InputError);
  TumReadOptions o;
  o.tum_tool_semantics = true;
  const TumTrajectory t = read_tum_trajectory(p, o);
  ASSERT_EQ(t.poses.size(), 3u);
  EXPECT_EQ(t.stamps_s, (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(t.poses[0].p.x(), 9.0);
  EXPECT_EQ(t.poses[1].p.x(), 2.0);
  EXPECT_EQ(t.poses[2].p.x(), 3.0);
  EXPECT_EQ(t.poses[0].t, 1000000000LL);
}

}  // namespace
}  // namespace vinav
