// Tests of associate_stamps against a literal transcription of associate.py's algorithm.
#include "vinav/sensors/association.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

namespace vinav {
namespace {

// associate.py, line for line: every pair under the limit, sorted by (diff, a, b), greedy, then sorted by a.
std::vector<std::pair<double, double>> associate_py(std::vector<double> a, std::vector<double> b, double offset,
                                                    double max_difference) {
  std::vector<std::tuple<double, double, double>> potential;
  for (double x : a)
    for (double y : b)
      if (std::abs(x - (y + offset)) < max_difference) potential.emplace_back(std::abs(x - (y + offset)), x, y);
  std::sort(potential.begin(), potential.end());
  std::set<double> fa(a.begin(), a.end()), fb(b.begin(), b.end());
  std::vector<std::pair<double, double>> matches;
  for (const auto& [d, x, y] : potential)
    if (fa.count(x) && fb.count(y)) {
      fa.erase(x);
      fb.erase(y);
      matches.emplace_back(x, y);
    }
  std::sort(matches.begin(), matches.end());
  return matches;
}

std::vector<std::pair<double, double>> values(const std::vector<std::pair<int, int>>& idx, const std::vector<double>& a,
                                              const std::vector<double>& b) {
  std::vector<std::pair<double, double>> out;
  for (const auto& [i, j] : idx) out.emplace_back(a[i], b[j]);
  return out;
}

TEST(Association, GreedyIsNotNearestNeighbour) {
  // b=1.010 is nearest for both a=1.000 (0.010) and a=1.015 (0.005): the greedy pass gives it to 1.015, and 1.000
  // takes 0.985 (0.015) instead.
  const std::vector<double> a = {1.000, 1.015};
  const std::vector<double> b = {0.985, 1.010};
  const auto m = associate_stamps(a, b);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], std::make_pair(0, 0));
  EXPECT_EQ(m[1], std::make_pair(1, 1));
  EXPECT_EQ(values(m, a, b), associate_py(a, b, 0.0, 0.02));
}

TEST(Association, StrictLimitAndOffset) {
  const std::vector<double> a = {0.0, 1.0};
  const std::vector<double> b = {0.5, 10.0};
  EXPECT_TRUE(associate_stamps(a, b, 0.0, 0.5).empty());  // |0 - 0.5| = 0.5 is not < 0.5
  EXPECT_EQ(associate_stamps(a, b, 0.0, 0.5000001).size(), 1u);
  const auto m = associate_stamps(a, b, -9.0, 0.02);  // b + offset = 1.0
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0], std::make_pair(1, 1));
}

TEST(Association, TiesBrokenByAThenB) {
  // a=1.0 is exactly 0.25 from both b=0.75 and b=1.25: the smaller b wins the tie.
  const std::vector<double> a = {1.0};
  const std::vector<double> b = {1.25, 0.75};
  const auto m = associate_stamps(a, b, 0.0, 0.3);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].second, 1);
}

TEST(Association, MatchesTheScriptOnRandomStamps) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> jitter(-0.03, 0.03);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> a, b;
    double t = 1305031100.0;
    for (int i = 0; i < 120; ++i) {
      t += 0.01 + 0.03 * std::abs(jitter(rng));
      a.push_back(t);
      if (rng() % 5) b.push_back(t + jitter(rng));
    }
    std::shuffle(b.begin(), b.end(), rng);  // input order must not matter
    const double offset = trial % 2 ? 0.0 : jitter(rng);
    const auto m = associate_stamps(a, b, offset, 0.02);
    EXPECT_EQ(values(m, a, b), associate_py(a, b, offset, 0.02)) << "trial " << trial;
    for (size_t k = 1; k < m.size(); ++k) EXPECT_LT(a[m[k - 1].first], a[m[k].first]);
  }
}

TEST(Association, RejectsNonFinite) {
  EXPECT_THROW(associate_stamps({1.0, std::nan("")}, {1.0}), std::invalid_argument);
  EXPECT_THROW(associate_stamps({1.0}, {INFINITY}), std::invalid_argument);
}

}  // namespace
}  // namespace vinav
