// state CSV reader: the EuRoC excerpt, and errors naming file, line and column.
#include "vinav/sensors/state_csv.h"

#include <gtest/gtest.h>

#include <fstream>

#include "test_utils.h"

namespace vinav {
namespace {

TEST(StateCsv, ReadsTheEurocExcerpt) {
  const auto s = read_state_csv(test::data_path("euroc_30s/state_20hz.csv"));
  ASSERT_EQ(s.size(), 620u);
  // First row of the excerpt, checked against the file.
  EXPECT_GT(s.front().t, 1403715273500000000LL);
  for (size_t i = 1; i < s.size(); ++i) EXPECT_NEAR((s[i].t - s[i - 1].t) * 1e-9, 0.05, 1e-6);
  EXPECT_NEAR(s.front().q.norm(), 1.0, 1e-12);
  EXPECT_NEAR(s.front().bg.z(), 0.077, 0.002);  // gyro bias z, README: 0.0758…0.0770
  const auto n = nearest_state(s, s[10].t + 20'000'000, 30'000'000);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(n->t, s[10].t);
  EXPECT_FALSE(nearest_state(s, s.back().t + 100'000'000, 30'000'000).has_value());
}

TEST(StateCsv, BadRowsNameFileLineAndColumn) {
  const auto path = std::filesystem::temp_directory_path() / "vinav_state_bad.csv";
  {
    std::ofstream o(path);
    o << "#time(ns),px,py,pz,qw,qx,qy,qz,vx,vy,vz,bwx,bwy,bwz,bax,bay,baz\n";
    o << "100,0,0,0,1,0,0,0,0,0,0,0,0,0,0,0,0\n";
    o << "200,0,0,0,1,0,0,0,0,nan,0,0,0,0,0,0,0\n";
  }
  try {
    read_state_csv(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("column"), std::string::npos);
  }
  SkipReport rep;
  const auto s = read_state_csv(path, BadRecordPolicy{true}, &rep);
  EXPECT_EQ(s.size(), 1u);
  EXPECT_EQ(rep.skipped, 1);
  EXPECT_THROW(read_state_csv("/nonexistent/state.csv"), InputError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace vinav
