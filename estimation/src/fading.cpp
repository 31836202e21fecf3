// Adaptive fading factor: innovation covariance tracking and whitened trace ratios (DESIGN.md "AFEKF, precisely").
#include "vinav/estimation/fading.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include "vinav/sensors/enum_names.h"
#include "vinav/sensors/field_check.h"

namespace vinav {

bool FadingOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .rule("mode", mode == Mode::Off || mode == Mode::Single || mode == Mode::PerGroup, "unknown fading mode")
      .number("rho", rho, Bounds::open(0.0, 1.0))
      .number("beta", beta, Bounds::non_negative())
      .number("lambda_max", lambda_max, Bounds::at_least(1.0))
      .ok();
}

namespace {
constexpr EnumName<FadingOptions::Mode> kFadingNames[] = {{FadingOptions::Mode::Off, "off"},
                                                         {FadingOptions::Mode::Single, "single"},
                                                         {FadingOptions::Mode::PerGroup, "group"},
                                                         {FadingOptions::Mode::PerGroup, "per_group"}};
}  // namespace

bool parse_fading_mode(const std::string& text, FadingOptions::Mode* mode) {
  return parse_enum_name(kFadingNames, text, mode);
}

const char* to_string(FadingOptions::Mode mode) { return enum_to_name(kFadingNames, mode); }

std::vector<std::string> fading_mode_names() { return enum_value_names(kFadingNames); }

void FadingEstimator::track(const Eigen::VectorXd& nu, const Eigen::MatrixXd& S0, double weight) {
  if (nu.size() != S0.rows() || S0.rows() != S0.cols())
    throw std::invalid_argument("FadingEstimator: innovation and S0 sizes differ");
  if (!(weight > 0.0 && weight <= 1.0)) throw std::invalid_argument("FadingEstimator: weight must be in (0, 1]");
  if (!initialized_ || V_.rows() != nu.size()) {
    V_ = S0;
    initialized_ = true;
  }
  const double rho = options_.rho;
  if (options_.strong_tracking_memory) {
    V_ = (rho * V_ + weight * nu * nu.transpose()) / (rho + weight);
  } else {
    const double a = (1.0 - rho) * weight;
    V_ = (1.0 - a) * V_ + a * nu * nu.transpose();
  }
}

double FadingEstimator::ratio(const Eigen::MatrixXd& S0, const Eigen::MatrixXd& N, const Eigen::MatrixXd& M) const {
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S0);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return 1.0;
  const double tn = ldlt.solve(N).trace();
  const double tm = ldlt.solve(M).trace();
  if (!std::isfinite(tn) || !std::isfinite(tm) || tm <= 1e-12 * std::max(1.0, std::abs(tn))) return 1.0;
  return std::clamp(tn / tm, 1.0, options_.lambda_max);
}

double FadingEstimator::update(const Eigen::VectorXd& nu, const Eigen::MatrixXd& S0, const Eigen::MatrixXd& HQHt,
                               const Eigen::MatrixXd& R, const Eigen::MatrixXd& M, double weight) {
  track(nu, S0, weight);
  if (options_.mode == FadingOptions::Mode::Off) return 1.0;
  const Eigen::MatrixXd N = V_ - HQHt - options_.beta * R;
  return ratio(S0, N, M);
}

Eigen::VectorXd FadingEstimator::update_groups(const Eigen::VectorXd& nu, const Eigen::MatrixXd& S0,
                                               const Eigen::MatrixXd& HQHt, const Eigen::MatrixXd& R,
                                               const Eigen::MatrixXd& HPhi, const Eigen::MatrixXd& P_plus,
                                               const std::vector<FadingGroup>& groups, double weight) {
  const int m = static_cast<int>(nu.size());
  const int n = static_cast<int>(P_plus.rows());
  if (HPhi.rows() != m || HPhi.cols() != n || P_plus.cols() != n)
    throw std::invalid_argument("FadingEstimator::update_groups: HPhi / P_plus sizes do not match");
  for (const FadingGroup& g : groups)
    for (int i : g.states)
      if (i < 0 || i >= n) throw std::invalid_argument("FadingEstimator::update_groups: group outside the state");
  track(nu, S0, weight);
  Eigen::VectorXd lambdas = Eigen::VectorXd::Ones(static_cast<int>(groups.size()));
  if (options_.mode == FadingOptions::Mode::Off) return lambdas;
  const Eigen::MatrixXd M = HPhi * P_plus * HPhi.transpose();
  const Eigen::MatrixXd rest = V_ - HQHt - options_.beta * R;  // what the faded part has to explain
  if (options_.mode == FadingOptions::Mode::Single) {
    lambdas.setConstant(ratio(S0, rest, M));
    return lambdas;
  }
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    const FadingGroup& g = groups[gi];
    const int gs = static_cast<int>(g.states.size());
    Eigen::MatrixXd G(m, gs), Pg(gs, gs);
    for (int a = 0; a < gs; ++a) {
      G.col(a) = HPhi.col(g.states[a]);
      for (int b = 0; b < gs; ++b) Pg(a, b) = P_plus(g.states[a], g.states[b]);
    }
    const Eigen::MatrixXd Mg = G * Pg * G.transpose();
    std::vector<int> idx;
    for (int i = 0; i < m; ++i)
      if (Mg(i, i) >= 0.01 * S0(i, i)) idx.push_back(i);
    if (idx.empty()) continue;
    const int k = static_cast<int>(idx.size());
    Eigen::MatrixXd s(k, k), num(k, k), den(k, k);
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b) {
        s(a, b) = S0(idx[a], idx[b]);
        num(a, b) = rest(idx[a], idx[b]) - (M(idx[a], idx[b]) - Mg(idx[a], idx[b]));
        den(a, b) = Mg(idx[a], idx[b]);
      }
    lambdas[static_cast<int>(gi)] = ratio(s, num, den);
  }
  return lambdas;
}

void apply_group_fading(Eigen::MatrixXd& A, const std::vector<FadingGroup>& groups, const Eigen::VectorXd& lambdas) {
  if (static_cast<int>(groups.size()) != lambdas.size())
    throw std::invalid_argument("apply_group_fading: one lambda per group expected");
  Eigen::VectorXd s = Eigen::VectorXd::Ones(A.rows());
  for (size_t gi = 0; gi < groups.size(); ++gi)
    for (int i : groups[gi].states) s[i] = std::sqrt(lambdas[static_cast<int>(gi)]);
  A = s.asDiagonal() * A * s.asDiagonal();
}

}  // namespace vinav
