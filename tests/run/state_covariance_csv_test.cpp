// filter_covariance.csv / batch_covariance.csv: a written table reads back exactly; bad tables are named by file,
// line and column.
#include "vinav/eval/run/state_covariance_csv.h"

#include <gtest/gtest.h>

#include "temp_files.h"
#include "vinav/sensors/errors.h"

namespace vinav {
namespace {

std::vector<StateWithCovariance> two_rows() {
  std::vector<StateWithCovariance> rows(2);
  for (int k = 0; k < 2; ++k) {
    NavState& x = rows[k].x;
    x.t = 1'403'715'275'012'143'104LL + k * 1'000'000'000LL;
    x.p = Vec3(1.5, -0.25, 0.125 * k);
    x.q = so3_exp(Vec3(0.1, -0.2, 0.3 + k));
    x.v = Vec3(0.3, 0.2, -0.1);
    x.bg = Vec3(1e-3, -2e-3, 3e-4);
    x.ba = Vec3(0.05, -0.02, 0.01);
    Eigen::Matrix<double, 15, 15> A = Eigen::Matrix<double, 15, 15>::Random();
    rows[k].P = A * A.transpose() * 1e-4 + Mat15::Identity() * 1e-6;
  }
  return rows;
}

TEST(StateCovarianceCsv, RoundTrip) {
  const test::TempDir tmp;
  const auto rows = two_rows();
  write_state_covariance_csv(tmp.path() / "c.csv", rows, {"a comment"});
  const auto back = read_state_covariance_csv(tmp.path() / "c.csv");
  ASSERT_EQ(back.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(back[k].x.t, rows[k].x.t);
    EXPECT_EQ(back[k].x.p, rows[k].x.p);
    EXPECT_LT(back[k].x.q.angularDistance(rows[k].x.q), 1e-12);
    EXPECT_EQ(back[k].x.ba, rows[k].x.ba);
    EXPECT_LT((back[k].P - rows[k].P).cwiseAbs().maxCoeff(), 1e-9 * rows[k].P.cwiseAbs().maxCoeff());
    EXPECT_EQ(back[k].P, back[k].P.transpose());
  }
}

TEST(StateCovarianceCsv, BadTablesAreNamed) {
  const test::TempDir tmp;
  write_state_covariance_csv(tmp.path() / "good.csv", two_rows(), {});
  const std::string good = test::read_file(tmp.path() / "good.csv");
  const size_t row2 = good.find('\n') + 1, row3 = good.find('\n', row2) + 1;
  auto expect_error = [&](const std::string& text, const std::string& what) {
    const auto p = tmp.write("bad.csv", text);
    try {
      read_state_covariance_csv(p);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error("t,px\n1,2\n", "bad.csv:1");                                 // wrong header
  std::string nan = good;
  const size_t px = nan.find(',', row2) + 1;
  nan.replace(px, nan.find(',', px) - px, "nan");  // px of the first row
  expect_error(nan, "bad.csv:2");
  expect_error(good.substr(0, row3 - 1) + ",1\n", "bad.csv:2");  // a field too many
  std::string swapped = good.substr(0, row2) + good.substr(row3) + good.substr(row2, row3 - row2);
  expect_error(swapped, "increase");
  std::string negative = good;
  const size_t c00 = [&] {  // the first row's c_0_0: field 18
    size_t p = row2;
    for (int i = 0; i < 17; ++i) p = negative.find(',', p) + 1;
    return p;
  }();
  negative.insert(c00, "-");
  expect_error(negative, "c_0_0 is negative");
  std::string quat = good;
  size_t qx = row2;
  for (int i = 0; i < 4; ++i) qx = quat.find(',', qx) + 1;
  quat.insert(qx, "3");
  expect_error(quat, "quaternion norm");
  expect_error("", "bad.csv");
}

}  // namespace
}  // namespace vinav
