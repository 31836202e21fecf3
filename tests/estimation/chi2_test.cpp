// χ² CDF/quantile against tabulated values.
#include "vinav/estimation/chi2.h"

#include <gtest/gtest.h>

namespace vinav {
namespace {

TEST(Chi2, QuantilesMatchTables) {
  EXPECT_NEAR(chi2_quantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(chi2_quantile(0.99, 6), 16.811894, 1e-5);
  EXPECT_NEAR(chi2_quantile(0.975, 3), 9.348404, 1e-5);
  EXPECT_NEAR(chi2_quantile(0.025, 3), 0.215795, 1e-5);
  EXPECT_NEAR(chi2_quantile(0.5, 2), 1.386294, 1e-5);
  // Gross-outlier threshold of the robust update, 6 dof at 1 - 1e-9 (6 dof).
  EXPECT_NEAR(chi2_quantile(1.0 - 1e-9, 6), 53.344573, 1e-4);  // closed form e^-y(1+y+y²/2) = 1e-9
}

TEST(Chi2, CdfInvertsQuantile) {
  for (double dof : {1.0, 2.0, 6.0, 15.0, 300.0})
    for (double p : {0.01, 0.3, 0.9, 0.999}) EXPECT_NEAR(chi2_cdf(chi2_quantile(p, dof), dof), p, 1e-9);
}

}  // namespace
}  // namespace vinav
