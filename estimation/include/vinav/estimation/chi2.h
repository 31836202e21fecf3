// χ² distribution: CDF and quantile, for NIS/NEES gates and consistency bounds.
#pragma once

namespace vinav {

/// P(X <= x) for X ~ χ²(dof).
double chi2_cdf(double x, double dof);
/// The x with chi2_cdf(x, dof) = p, p in (0, 1).
double chi2_quantile(double p, double dof);

}  // namespace vinav
