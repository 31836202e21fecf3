// Cost functors of the graph's factors and their linearisation in the vinav error state (see factors.h).
#include "vinav/estimation/graph/factors.h"

#include "factor_jets.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <stdexcept>

namespace vinav {
namespace {

using graph_detail::pose_p;
using graph_detail::pose_q;
using graph_detail::quat_exp;
using graph_detail::quat_log;
using graph_detail::V3;
using graph_detail::vec3;

// r = [w_g (b_g,j − f_g b_g,i); w_a (b_a,j − f_a b_a,i)]: f the bias decay over the interval (1: random walk), w 1/σ.
struct BiasCost {
  double wg, wa, fg, fa;
  template <typename X>
  bool operator()(const X* bg_i, const X* ba_i, const X* bg_j, const X* ba_j, X* r) const {
    for (int n = 0; n < 3; ++n) {
      r[n] = X(wg) * (bg_j[n] - X(fg) * bg_i[n]);
      r[3 + n] = X(wa) * (ba_j[n] - X(fa) * ba_i[n]);
    }
    return true;
  }
};

// r = A (x̄ ⊟ x) + b, A m × 15 (dynamic rows, so marginalisation priors of reduced rank fit too); with a time
// offset, A is m × 16 and the 16th error is td − td̄ (fifth block).
class LinearPriorCost final : public ceres::CostFunction {
 public:
  LinearPriorCost(const NavState& x_bar, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double td_bar)
      : x_bar_(x_bar), A_(A), b_(b), td_bar_(td_bar) {
    set_num_residuals(static_cast<int>(A.rows()));
    *mutable_parameter_block_sizes() = {7, 3, 3, 3};
    if (with_td()) mutable_parameter_block_sizes()->push_back(1);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    GraphKeyframe k;
    std::copy(x[0], x[0] + 7, k.pose.begin());
    std::copy(x[1], x[1] + 3, k.v.begin());
    std::copy(x[2], x[2] + 3, k.bg.begin());
    std::copy(x[3], x[3] + 3, k.ba.begin());
    const NavState s = k.state();
    const Vec15 d = x_bar_.boxminus(s);
    Eigen::Map<Eigen::VectorXd> out(residuals, A_.rows());
    out = A_.leftCols<kErrorDim>() * d + b_;
    if (with_td()) out += A_.col(kErrorDim) * (x[4][0] - td_bar_);
    if (!jacobians) return true;
    // ∂d/∂x: identity except the attitude, d_φ = Log(q̄ᵀ q): ∂d_φ/∂q = Jr⁻¹(d_φ) · ∂φ/∂q, with ∂φ/∂q the
    // pseudo-inverse of the lift ∂q/∂φ = ½ [w I + [q_v]×; −q_vᵀ] (its columns are orthogonal with norm ½, so the
    // pseudo-inverse is 4 × its transpose) — exact on the unit-quaternion sphere Ceres keeps the block on.
    const Eigen::Matrix<double, 3, 4> dphi_dq = 4.0 * quaternion_lift(x[0]).transpose();
    const Mat3 Jrinv = so3_right_jacobian_inverse(d.segment<3>(kPhi));
    const int m = static_cast<int>(A_.rows());
    if (jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>> J(jacobians[0], m, 7);
      J.leftCols<4>() = A_.middleCols<3>(kPhi) * Jrinv * dphi_dq;
      J.rightCols<3>() = A_.middleCols<3>(kDp);
    }
    const int cols[3] = {kDv, kBg, kBa};
    for (int n = 0; n < 3; ++n)
      if (jacobians[n + 1])
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(jacobians[n + 1], m, 3) =
            A_.middleCols<3>(cols[n]);
    if (with_td() && jacobians[4]) Eigen::Map<Eigen::VectorXd>(jacobians[4], m) = A_.col(kErrorDim);
    return true;
  }

 private:
  bool with_td() const { return A_.cols() == kErrorDim + 1; }
  NavState x_bar_;
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
  double td_bar_;
};

// [p_z − p;  Log(Rᵀ R_z)] for a measured T_w_b.
template <typename X>
Eigen::Matrix<X, 6, 1> absolute_error(const Eigen::Quaternion<X>& q, const V3<X>& p, const Quat& qz, const Vec3& pz) {
  Eigen::Matrix<X, 6, 1> e;
  e.template head<3>() = pz.cast<X>() - p;
  e.template tail<3>() = quat_log<X>(q.conjugate() * qz.cast<X>());
  return e;
}
// [p_z − R_iᵀ(p_j − p_i);  Log((R_iᵀR_j)ᵀ R_z)] for a measured T_bi_bj.
template <typename X>
Eigen::Matrix<X, 6, 1> relative_error(const Eigen::Quaternion<X>& qi, const V3<X>& pi, const Eigen::Quaternion<X>& qj,
                                      const V3<X>& pj, const Quat& qz, const Vec3& pz) {
  Eigen::Matrix<X, 6, 1> e;
  e.template head<3>() = pz.cast<X>() - qi.conjugate() * (pj - pi);
  e.template tail<3>() = quat_log<X>((qi.conjugate() * qj).conjugate() * qz.cast<X>());
  return e;
}
// The body pose δ later, to first order: p + v δ, R Exp(ω δ).
template <typename X>
void shifted_pose(const X* pose, const X* v, const Vec3& omega, const X& delta, Eigen::Quaternion<X>* q, V3<X>* p) {
  *p = pose_p(pose) + vec3(v) * delta;
  *q = pose_q(pose) * quat_exp<X>(omega.cast<X>() * delta);
}

struct AbsolutePoseCost {
  Quat qz;
  Vec3 pz;
  Mat6 S;
  template <typename X>
  bool operator()(const X* pose, X* residual) const {
    Eigen::Map<Eigen::Matrix<X, 6, 1>> out(residual);
    out = S.cast<X>() * absolute_error<X>(pose_q(pose), pose_p(pose), qz, pz);
    return true;
  }
};

struct RelativePoseCost {
  Quat qz;
  Vec3 pz;
  Mat6 S;
  template <typename X>
  bool operator()(const X* pose_i, const X* pose_j, X* residual) const {
    Eigen::Map<Eigen::Matrix<X, 6, 1>> out(residual);
    out = S.cast<X>() * relative_error<X>(pose_q(pose_i), pose_p(pose_i), pose_q(pose_j), pose_p(pose_j), qz, pz);
    return true;
  }
};

struct AbsolutePoseTdCost {
  Quat qz;
  Vec3 pz;
  Mat6 S;
  double td0;
  Vec3 omega;
  template <typename X>
  bool operator()(const X* pose, const X* v, const X* td, X* residual) const {
    Eigen::Quaternion<X> q;
    V3<X> p;
    shifted_pose(pose, v, omega, td[0] - X(td0), &q, &p);
    Eigen::Map<Eigen::Matrix<X, 6, 1>> out(residual);
    out = S.cast<X>() * absolute_error<X>(q, p, qz, pz);
    return true;
  }
};

struct RelativePoseTdCost {
  Quat qz;
  Vec3 pz;
  Mat6 S;
  double td0;
  Vec3 omega_i, omega_j;
  template <typename X>
  bool operator()(const X* pose_i, const X* v_i, const X* pose_j, const X* v_j, const X* td, X* residual) const {
    const X delta = td[0] - X(td0);
    Eigen::Quaternion<X> qi, qj;
    V3<X> pi, pj;
    shifted_pose(pose_i, v_i, omega_i, delta, &qi, &pi);
    shifted_pose(pose_j, v_j, omega_j, delta, &qj, &pj);
    Eigen::Map<Eigen::Matrix<X, 6, 1>> out(residual);
    out = S.cast<X>() * relative_error<X>(qi, pi, qj, pj, qz, pz);
    return true;
  }
};

struct TimeOffsetPriorCost {
  double td0, w;  // w = 1/σ
  template <typename X>
  bool operator()(const X* td, X* r) const {
    r[0] = X(w) * (td[0] - X(td0));
    return true;
  }
};

std::vector<FactorBlock> state_blocks(std::int64_t k) {
  return {{k, KeyframeBlock::Pose}, {k, KeyframeBlock::Velocity}, {k, KeyframeBlock::GyroBias},
          {k, KeyframeBlock::AccelBias}};
}

std::shared_ptr<ceres::LossFunction> huber(double sigma) {
  // HuberLoss(a) acts on s = |r|²: quadratic up to |r| = a.
  return sigma > 0 ? std::make_shared<ceres::HuberLoss>(sigma) : nullptr;
}

}  // namespace

std::int64_t Factor::first_keyframe() const {
  std::int64_t k = INT64_MAX;
  for (const FactorBlock& b : blocks)
    if (b.keyframe != kGraphBlock) k = std::min(k, b.keyframe);
  return k;
}
std::int64_t Factor::last_keyframe() const {
  std::int64_t k = kGraphBlock;
  for (const FactorBlock& b : blocks) k = std::max(k, b.keyframe);
  return k;
}

Eigen::MatrixXd sqrt_information(const Eigen::MatrixXd& covariance) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success || !covariance.allFinite())
    throw std::invalid_argument("factor covariance is not positive definite");
  // Σ = L Lᵀ → Σ⁻¹ = L⁻ᵀ L⁻¹, so S = L⁻¹ gives SᵀS = Σ⁻¹ (lower triangular).
  return llt.matrixL().solve(Eigen::MatrixXd::Identity(covariance.rows(), covariance.cols()));
}

Factor bias_factor(std::int64_t i, std::int64_t j, double dt_s, const ProcessNoise& noise) {
  if (!(dt_s > 0) || !(noise.bg_var_rate > 0) || !(noise.ba_var_rate > 0) || !(noise.bg_tau >= 0) ||
      !(noise.ba_tau >= 0))
    throw std::invalid_argument("bias factor needs dt > 0, positive bias densities and bias tau >= 0");
  auto* c = new BiasCost{1.0 / std::sqrt(ProcessNoise::bias_variance(noise.bg_var_rate, noise.bg_tau, dt_s)),
                         1.0 / std::sqrt(ProcessNoise::bias_variance(noise.ba_var_rate, noise.ba_tau, dt_s)),
                         ProcessNoise::bias_decay(noise.bg_tau, dt_s), ProcessNoise::bias_decay(noise.ba_tau, dt_s)};
  Factor f;
  f.kind = Factor::Kind::Bias;
  f.cost.reset(new ceres::AutoDiffCostFunction<BiasCost, 6, 3, 3, 3, 3>(c));
  f.blocks = {{i, KeyframeBlock::GyroBias}, {i, KeyframeBlock::AccelBias}, {j, KeyframeBlock::GyroBias},
              {j, KeyframeBlock::AccelBias}};
  return f;
}

Factor linear_prior_factor(std::int64_t k, const NavState& x_bar, const Eigen::MatrixXd& A,
                           const Eigen::VectorXd& b, std::optional<double> td_bar) {
  if (A.cols() != kErrorDim + (td_bar ? 1 : 0) || A.rows() != b.size() || A.rows() == 0)
    throw std::invalid_argument("linear prior: A must be m x 15 (m x 16 with a time offset) and b of size m > 0");
  Factor f;
  f.kind = Factor::Kind::Prior;
  f.cost = std::make_shared<LinearPriorCost>(x_bar, A, b, td_bar.value_or(0.0));
  f.blocks = state_blocks(k);
  if (td_bar) f.blocks.push_back({kGraphBlock, KeyframeBlock::TimeOffset});
  return f;
}

Factor gaussian_prior_factor(std::int64_t k, const NavState& mean, const Mat15& covariance) {
  return linear_prior_factor(k, mean, sqrt_information(covariance), Eigen::VectorXd::Zero(kErrorDim));
}

Factor absolute_pose_factor(std::int64_t k, const Pose& T_w_b, const Mat6& covariance, double huber_sigma) {
  auto* c = new AbsolutePoseCost{T_w_b.q, T_w_b.p, sqrt_information(covariance)};
  Factor f;
  f.kind = Factor::Kind::AbsolutePose;
  f.cost.reset(new ceres::AutoDiffCostFunction<AbsolutePoseCost, 6, 7>(c));
  f.loss = huber(huber_sigma);
  f.blocks = {{k, KeyframeBlock::Pose}};
  return f;
}

Factor relative_pose_factor(std::int64_t i, std::int64_t j, const Pose& T_bi_bj, const Mat6& covariance,
                            double huber_sigma) {
  auto* c = new RelativePoseCost{T_bi_bj.q, T_bi_bj.p, sqrt_information(covariance)};
  Factor f;
  f.kind = Factor::Kind::RelativePose;
  f.cost.reset(new ceres::AutoDiffCostFunction<RelativePoseCost, 6, 7, 7>(c));
  f.loss = huber(huber_sigma);
  f.blocks = {{i, KeyframeBlock::Pose}, {j, KeyframeBlock::Pose}};
  return f;
}

Factor absolute_pose_td_factor(std::int64_t k, const Pose& T_w_b, const Mat6& covariance, double huber_sigma,
                               double td0, const Vec3& omega_k) {
  auto* c = new AbsolutePoseTdCost{T_w_b.q, T_w_b.p, sqrt_information(covariance), td0, omega_k};
  Factor f;
  f.kind = Factor::Kind::AbsolutePose;
  f.cost.reset(new ceres::AutoDiffCostFunction<AbsolutePoseTdCost, 6, 7, 3, 1>(c));
  f.loss = huber(huber_sigma);
  f.blocks = {{k, KeyframeBlock::Pose}, {k, KeyframeBlock::Velocity}, {kGraphBlock, KeyframeBlock::TimeOffset}};
  return f;
}

Factor relative_pose_td_factor(std::int64_t i, std::int64_t j, const Pose& T_bi_bj, const Mat6& covariance,
                               double huber_sigma, double td0, const Vec3& omega_i, const Vec3& omega_j) {
  auto* c = new RelativePoseTdCost{T_bi_bj.q, T_bi_bj.p, sqrt_information(covariance), td0, omega_i, omega_j};
  Factor f;
  f.kind = Factor::Kind::RelativePose;
  f.cost.reset(new ceres::AutoDiffCostFunction<RelativePoseTdCost, 6, 7, 3, 7, 3, 1>(c));
  f.loss = huber(huber_sigma);
  f.blocks = {{i, KeyframeBlock::Pose}, {i, KeyframeBlock::Velocity}, {j, KeyframeBlock::Pose},
              {j, KeyframeBlock::Velocity}, {kGraphBlock, KeyframeBlock::TimeOffset}};
  return f;
}

Factor time_offset_prior_factor(double td0, double sigma_s) {
  if (!(sigma_s > 0)) throw std::invalid_argument("time offset prior: sigma must be > 0");
  Factor f;
  f.kind = Factor::Kind::TimeOffsetPrior;
  f.cost.reset(new ceres::AutoDiffCostFunction<TimeOffsetPriorCost, 1, 1>(new TimeOffsetPriorCost{td0, 1.0 / sigma_s}));
  f.blocks = {{kGraphBlock, KeyframeBlock::TimeOffset}};
  return f;
}

LinearizedFactor linearize_blocks(const Factor& f, const std::vector<const GraphKeyframe*>& kf,
                                  const std::vector<int>& col, int columns, const double* gravity, const double* td) {
  const int m = f.cost->num_residuals();
  const size_t nb = f.blocks.size();
  std::vector<const double*> params(nb);
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac(nb);
  std::vector<double*> jac_ptr(nb);
  for (size_t n = 0; n < nb; ++n) {
    const KeyframeBlock b = f.blocks[n].block;
    if (b == KeyframeBlock::Gravity && !gravity)
      throw std::invalid_argument("linearize: the factor reads gravity and none was given");
    if (b == KeyframeBlock::TimeOffset && !td)
      throw std::invalid_argument("linearize: the factor reads the time offset and none was given");
    params[n] = b == KeyframeBlock::Gravity ? gravity : b == KeyframeBlock::TimeOffset ? td : kf[n]->block(b);
    jac[n].resize(m, GraphKeyframe::block_size(f.blocks[n].block));
    jac_ptr[n] = jac[n].data();
  }
  LinearizedFactor out;
  out.r.resize(m);
  if (!f.cost->Evaluate(params.data(), out.r.data(), jac_ptr.data()))
    throw std::runtime_error("factor evaluation failed");
  out.J = Eigen::MatrixXd::Zero(m, columns);
  for (size_t n = 0; n < nb; ++n) {
    if (f.blocks[n].block == KeyframeBlock::Gravity) continue;  // held constant here
    if (col[n] < 0) throw std::invalid_argument("linearize: a factor reads a keyframe outside the given set");
    if (f.blocks[n].block == KeyframeBlock::TimeOffset) {
      out.J.col(col[n]) += jac[n].col(0);
      continue;
    }
    out.J.middleCols(col[n], kErrorDim) += jac[n] * ambient_lift(*kf[n], f.blocks[n].block);
  }
  if (f.loss) {
    // IRLS weight of the robust loss at this residual (the first-order part of Ceres' corrector).
    double rho[3];
    f.loss->Evaluate(out.r.squaredNorm(), rho);
    const double w = std::sqrt(std::max(rho[1], 0.0));
    out.r *= w;
    out.J *= w;
  }
  return out;
}

}  // namespace vinav
