// Tests of the IMU CSV reader/writer: the real EuRoC head (CRLF, ns), the plain seconds form, every bad input.
#include "vinav/sensors/imu_csv.h"

#include <gtest/gtest.h>

#include "bad_record_checks.h"
#include "temp_files.h"
#include "test_utils.h"
#include "vinav/sensors/gravity.h"

namespace vinav {
namespace {

using test::BadCase;
using test::expect_bad_line;
using test::expect_skipped_once;
using test::TempDir;

TEST(ImuCsv, ReadsRealEurocHeadWithCrlf) {
  const auto path = test::data_path("sensors/euroc_v1_01_imu0_head.csv");
  ASSERT_NE(test::read_file(path).find("\r\n"), std::string::npos);  // the excerpt really has CRLF
  const ImuLog log = read_imu_csv(path);
  EXPECT_TRUE(log.stamps_in_ns);
  ASSERT_EQ(log.samples.size(), 100u);
  EXPECT_EQ(log.samples.front().t, 1403715273262142976LL);
  EXPECT_EQ(log.samples.back().t, 1403715273757143040LL);
  EXPECT_DOUBLE_EQ(log.samples.front().gyro.x(), -0.0020943951023931952);
  EXPECT_DOUBLE_EQ(log.samples.front().accel.z(), -3.6938381666666662);
  for (size_t k = 1; k < log.samples.size(); ++k) {
    const auto dt = log.samples[k].t - log.samples[k - 1].t;
    EXPECT_NEAR(dt, 5000000, 1000);  // 200 Hz
  }
  EXPECT_NEAR(log.samples.front().accel.norm(), kStandardGravity, 0.2);  // about 1 g
}

TEST(ImuCsv, ReadsThePlainSecondsFormWithOrWithoutHeader) {
  TempDir dir;
  const std::string body =
      "0.000,0.1,0.2,0.3,0,0,9.81\n"
      "0.005, 0.1 ,0.2,0.3,0,0,9.81\n"
      "\n"
      "0.010000001,0.1,0.2,0.3,1e-3,0,9.81\n";
  for (const std::string& head : {std::string(""), std::string("t,wx,wy,wz,ax,ay,az\n"),
                                  std::string("# t [s], gyro, accel\n")}) {
    const ImuLog log = read_imu_csv(dir.write("plain.csv", head + body));
    EXPECT_FALSE(log.stamps_in_ns) << head;
    ASSERT_EQ(log.samples.size(), 3u) << head;
    EXPECT_EQ(log.samples[1].t, 5000000);
    EXPECT_EQ(log.samples[2].t, 10000001);
    EXPECT_EQ(log.samples[2].accel.x(), 1e-3);
    EXPECT_EQ(log.samples[0].gyro, Eigen::Vector3d(0.1, 0.2, 0.3));
  }
  // Seconds with a large epoch (TUM-style host stamps) stay exact.
  const ImuLog log = read_imu_csv(dir.write("epoch.csv", "1305031102.175304,0,0,0,0,0,9.8\n"));
  EXPECT_FALSE(log.stamps_in_ns);
  EXPECT_EQ(log.samples[0].t, 1305031102175304000LL);
}

TEST(ImuCsv, WriteReadRoundTripIsExact) {
  TempDir dir;
  std::vector<ImuSample> s(30);
  for (int i = 0; i < 30; ++i) {
    s[i].t = 1403715273262142976LL + i * 5000001LL;
    s[i].gyro = Eigen::Vector3d::Random();
    s[i].accel = Eigen::Vector3d::Random() * 20;
  }
  const auto p = dir.path() / "out.csv";
  write_imu_csv(p, s);
  const ImuLog log = read_imu_csv(p);
  EXPECT_TRUE(log.stamps_in_ns);
  ASSERT_EQ(log.samples.size(), s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(log.samples[i].t, s[i].t);
    EXPECT_EQ(log.samples[i].gyro, s[i].gyro);  // %.17g round-trips doubles exactly
    EXPECT_EQ(log.samples[i].accel, s[i].accel);
  }
  s[3].accel.y() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(write_imu_csv(dir.path() / "bad.csv", s), InputError);
}

TEST(ImuCsv, MissingFile) {
  try {
    read_imu_csv("/nonexistent/imu.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/imu.csv: file not found"), std::string::npos);
  }
}

TEST(ImuCsv, BadRecordsNameFileLineAndColumn) {
  const std::string header = "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\r\n";
  const std::string first = "1403715273262142976,0,0,0,0,0,9.8\r\n";
  const std::string last = "1403715273277142976,0,0,0,0,0,9.8\r\n";
  const std::vector<BadCase> cases = {
      {"1403715273267142976,0,0,0,0,9.8", "column 1: expected 7 comma-separated fields"},
      {"1403715273267142976,0,0,0,0,,9.8", "column 29: ay '' is not a number"},
      {"1403715273267142976,0,x1,0,0,0,9.8", "column 23: wy 'x1' is not a number"},
      {"1403715273267142976,0,0,NaN,0,0,9.8", "column 25: wz is 'NaN', expected a finite number"},
      {"1403715273267142976,0,0,0,-inf,0,9.8", "ax is '-inf'"},
      {"1403715273.267142976,0,0,0,0,0,9.8", "column 1: timestamp '1403715273.267142976' is not an integer of"},
      {"1403715273262142976,0,0,0,0,0,9.8", "column 1: timestamp 1403715273262142976 duplicates the stamp of line 2"},
      {"1403715273257142976,0,0,0,0,0,9.8", "is earlier than the stamp of line 2"},
  };
  for (const BadCase& c : cases) {
    TempDir dir;
    const auto p = dir.write("imu.csv", header + first + c.line + "\r\n" + last);
    expect_bad_line([&] { read_imu_csv(p); }, p, 3, c);
    const ImuLog log = read_imu_csv(p, BadRecordPolicy{true});
    expect_skipped_once(log.samples.size(), 2, log.skipped, p.string() + ":3: column", c);
  }
}

TEST(ImuCsv, SkipBadCountsEveryBadRecord) {
  TempDir dir;
  const auto p = dir.write("imu.csv",
                           "0.00,0,0,0,0,0,9.8\n"
                           "0.01,0,0,nan,0,0,9.8\n"
                           "0.02,0,0,0,0,0,9.8\n"
                           "0.02,0,0,0,0,0,9.8\n"
                           "0.015,0,0,0,0,0,9.8\n"
                           "0.03,0,0,0,0,0\n"
                           "0.04,0,0,0,0,0,9.8\n");
  const ImuLog log = read_imu_csv(p, BadRecordPolicy{true});
  EXPECT_EQ(log.samples.size(), 3u);
  EXPECT_EQ(log.skipped.skipped, 4);
  EXPECT_EQ(log.skipped.first_reason.rfind(p.string() + ":2:", 0), 0u);
}

}  // namespace
}  // namespace vinav
