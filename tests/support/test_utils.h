// Shared test helpers: paths to test data and one central-difference Jacobian checker (basalt's test_jacobian idea).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <gtest/gtest.h>
#include <string>
#include <utility>
#include <vector>

namespace vinav::test {

inline std::filesystem::path data_path(const std::string& relative) {
  return std::filesystem::path(VINAV_TEST_DATA_DIR) / relative;
}
inline std::filesystem::path shared_data_path(const std::string& relative) {
  return std::filesystem::path(VINAV_SHARED_DATA) / relative;
}

/// The reason an options struct's IsValid gives, "" when it is valid: a rule's text in one expression.
template <typename T>
std::string why_invalid(const T& options) {
  std::string why;
  return options.IsValid(&why) ? "" : why;
}

/// Central-difference Jacobian of f at x0, where the increment is applied by plus(x0, dx).
template <typename X>
Eigen::MatrixXd numeric_jacobian(const std::function<Eigen::VectorXd(const X&)>& f,
                                 const std::function<X(const X&, const Eigen::VectorXd&)>& plus, const X& x0,
                                 int dim, double step = 1e-6) {
  const Eigen::VectorXd f0 = f(x0);
  Eigen::MatrixXd J(f0.size(), dim);
  for (int i = 0; i < dim; ++i) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(dim);
    d[i] = step;
    J.col(i) = (f(plus(x0, d)) - f(plus(x0, -d))) / (2.0 * step);
  }
  return J;
}

/// Expects an analytic Jacobian to agree with the numeric one to tol (max abs difference).
inline void expect_jacobian_near(const std::string& name, const Eigen::MatrixXd& analytic,
                                 const Eigen::MatrixXd& numeric, double tol = 1e-6) {
  ASSERT_EQ(analytic.rows(), numeric.rows()) << name;
  ASSERT_EQ(analytic.cols(), numeric.cols()) << name;
  const double err = (analytic - numeric).cwiseAbs().maxCoeff();
  EXPECT_LT(err, tol) << name << ": analytic\n" << analytic << "\nnumeric\n" << numeric;
}

/// The defaults of an options struct are valid, and each mutation makes IsValid fail with a message naming its key.
template <class Options>
void expect_options_validation(const std::vector<std::pair<std::string, std::function<void(Options&)>>>& bad) {
  std::string why;
  EXPECT_TRUE(Options{}.IsValid(&why)) << why;
  for (const auto& [key, mutate] : bad) {
    Options o{};
    mutate(o);
    std::string message;
    EXPECT_FALSE(o.IsValid(&message)) << key;
    EXPECT_NE(message.find(key), std::string::npos) << "'" << message << "' should name " << key;
  }
}

}  // namespace vinav::test
