// Error-state AFEKF: accumulation of Φ/Q, epochs with fading and robust Joseph updates, injection and reset.
#include "vinav/estimation/filter.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "vinav/estimation/chi2.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/interpolation.h"

namespace vinav {

bool RobustOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("huber_probability", huber_probability, Bounds::open(0.5, 1.0))
      .number("reject_probability", reject_probability, Bounds::open(huber_probability, 1.0),
              "above huber_probability")
      .number("no_rejection_after_coast_s", no_rejection_after_coast_s, Bounds::non_negative())
      .ok();
}

bool FilterOptions::IsValid(std::string* error) const {
  // Members' reasons come under their keys ("fading.rho: ..."): the config loader reports them at that key.
  return FieldCheck(error)
      .member("imu", imu)
      .member("sins", sins)
      .member("fading", fading)
      .member("robust", robust)
      .number("gyro_noise_scale", gyro_noise_scale, Bounds::positive())
      .number("accel_noise_scale", accel_noise_scale, Bounds::positive())
      .number("q_scale", q_scale, Bounds::positive())
      .integer("max_clones", max_clones, 1, 50)
      .integer("max_iterations", max_iterations, 1, 20)
      .ok();
}

const char* to_string(EpochReport::Outcome o) {
  switch (o) {
    case EpochReport::Outcome::Applied: return "applied";
    case EpochReport::Outcome::HuberWeighted: return "huber";
    case EpochReport::Outcome::Rejected: return "rejected";
    case EpochReport::Outcome::Coasting: return "coasting";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------------------------
// StateCovariance

void StateCovariance::reset(const Mat15& P0) { P_ = P0; }

void StateCovariance::propagate(const Mat15& Phi, const Mat15& Q, const Eigen::VectorXd& s) {
  const int n = dim();
  if (s.size() != n) throw std::invalid_argument("StateCovariance::propagate: scale size");
  Eigen::MatrixXd A = s.asDiagonal() * P_ * s.asDiagonal();
  Eigen::MatrixXd out(n, n);
  const Mat15 Pxx = A.topLeftCorner<15, 15>();
  out.topLeftCorner<15, 15>() = Phi * Pxx * Phi.transpose() + Q;
  if (n > 15) {
    out.topRightCorner(15, n - 15) = Phi * A.topRightCorner(15, n - 15);
    out.bottomLeftCorner(n - 15, 15) = out.topRightCorner(15, n - 15).transpose();
    out.bottomRightCorner(n - 15, n - 15) = A.bottomRightCorner(n - 15, n - 15);
  }
  P_.swap(out);
}

Eigen::VectorXd StateCovariance::correction(const Eigen::VectorXd& r, const Eigen::MatrixXd& H,
                                            const Eigen::MatrixXd& S) const {
  return P_ * H.transpose() * S.ldlt().solve(r);
}

Eigen::VectorXd StateCovariance::joseph_update(const Eigen::VectorXd& r, const Eigen::MatrixXd& H,
                                               const Eigen::MatrixXd& R, const Eigen::MatrixXd& S) {
  const int n = dim();
  const Eigen::MatrixXd PHt = P_ * H.transpose();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  const Eigen::MatrixXd K = ldlt.solve(PHt.transpose()).transpose();
  Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(n, n) - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  return K * r;
}

Eigen::MatrixXd StateCovariance::reset_jacobian(const Eigen::VectorXd& dx) {
  const int n = static_cast<int>(dx.size());
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(n, n);
  G.block<3, 3>(kPhi, kPhi) = so3_right_jacobian(dx.segment<3>(kPhi));
  for (int c = 15; c + 6 <= n; c += 6) G.block<3, 3>(c + 3, c + 3) = so3_right_jacobian(dx.segment<3>(c + 3));
  return G;
}

void StateCovariance::apply_reset(const Eigen::VectorXd& dx) {
  const Eigen::MatrixXd G = reset_jacobian(dx);
  P_ = G * P_ * G.transpose();
}

void StateCovariance::add_clone() { add_clone(Mat6::Identity(), Mat6::Zero()); }

void StateCovariance::add_clone(const Mat6& J_pose, const Mat6& own) {
  const int n = dim();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n + 6, n);
  J.topRows(n).setIdentity();
  J.block<6, 3>(n, kDp) = J_pose.leftCols<3>();
  J.block<6, 3>(n, kPhi) = J_pose.rightCols<3>();
  P_ = (J * P_ * J.transpose()).eval();
  P_.bottomRightCorner<6, 6>() += own;
}

void StateCovariance::add_clone_noise(int index, const Mat6& Q) {
  const int c = 15 + 6 * index;
  if (index < 0 || c + 6 > dim()) throw std::invalid_argument("StateCovariance::add_clone_noise: no such clone");
  P_.block<6, 6>(c, c) += Q;
}

void StateCovariance::remove_clone(int index) {
  const int n = dim(), c = 15 + 6 * index;
  if (index < 0 || c + 6 > n) throw std::invalid_argument("StateCovariance::remove_clone: no such clone");
  std::vector<int> keep;
  for (int i = 0; i < n; ++i)
    if (i < c || i >= c + 6) keep.push_back(i);
  Eigen::MatrixXd out(n - 6, n - 6);
  for (int a = 0; a < n - 6; ++a)
    for (int b = 0; b < n - 6; ++b) out(a, b) = P_(keep[a], keep[b]);
  P_.swap(out);
}

EpochReport::CovarianceStatus StateCovariance::symmetrize_and_check() {
  P_ = (0.5 * (P_ + P_.transpose())).eval();
  if (!P_.allFinite()) return EpochReport::CovarianceStatus::NotFinite;
  const Eigen::LLT<Eigen::MatrixXd> llt(P_);
  if (llt.info() == Eigen::Success) return EpochReport::CovarianceStatus::Ok;
  // Right after a clone the augmented P is singular by construction (the clone's rows copy the pose's), and an update
  // before much process noise has entered (a pseudo-measurement at or just after the clone's stamp) keeps it nearly
  // so: positive semi-definite to rounding is a valid covariance. Judged by the smallest eigenvalue, not by LDLT's
  // pivots, which near singularity are off by far more than the rounding (measured: a ground-vehicle update 0.1 ms
  // after a clone, smallest eigenvalue −4e-19, smallest pivot −4.8e-12 with the largest variance 6.8e-3). An
  // eigenvalue below −1e-12 × the largest variance is a real loss.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(P_, Eigen::EigenvaluesOnly);
  const double floor = -1e-12 * P_.diagonal().cwiseAbs().maxCoeff();
  return eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() >= floor
             ? EpochReport::CovarianceStatus::Ok
             : EpochReport::CovarianceStatus::NotPositiveDefinite;
}

// ---------------------------------------------------------------------------------------------------------------
// ErrorStateFilter

namespace {
// The down-weighting of an epoch with NIS above c (1 below it); see RobustOptions.
double robust_weight(const RobustOptions& o, double nis, double c) {
  if (!(nis > c)) return 1.0;
  return o.weight == RobustOptions::Weight::Huber ? std::sqrt(c / nis) : c / nis;
}
}  // namespace

ErrorStateFilter::ErrorStateFilter(FilterOptions options)
    : options_(options),
      sins_(with_bias_model(options.sins, options.imu)),
      noise_(ProcessNoise::from(options.imu, options.gyro_noise_scale, options.accel_noise_scale)),
      fading_(options.fading),
      fading_aux_(FadingOptions{}) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("FilterOptions: " + error);
  noise_.gyro_var_rate *= options_.q_scale;
  noise_.accel_var_rate *= options_.q_scale;
  noise_.bg_var_rate *= options_.q_scale;
  noise_.ba_var_rate *= options_.q_scale;
}

void ErrorStateFilter::initialize(const NavState& x0, const Mat15& P0, const ImuSample& first) {
  x_ = x0;
  x_.t = first.t;
  last_ = first;
  cov_.reset(P0);
  phi_acc_.setIdentity();
  q_acc_.setZero();
  clones_.clear();
  fading_.reset();
  fading_aux_.reset();
  last_rejected_ = false;
  mismatch_ = false;
  last_update_t_ = x_.t;
  initialized_ = true;
  if (log_) {
    log_->clear();
    log_prior(Mat15::Identity());
    log_posterior();
  }
}

void ErrorStateFilter::log_prior(const Mat15& phi) {
  TransitionRecord r;
  r.phi = phi;
  r.prior = x_;
  r.P_prior = cov_.matrix().topLeftCorner<15, 15>();
  log_->push_back(r);
}

void ErrorStateFilter::log_posterior() {
  log_->back().posterior = x_;
  log_->back().P_posterior = cov_.matrix().topLeftCorner<15, 15>();
}

void ErrorStateFilter::propagate(const ImuSample& s) {
  if (s.t <= last_.t) return;  // duplicate or older sample: nothing to integrate
  sins_.step(x_, last_, s, &step_);
  step_.apply_left(phi_acc_);
  step_.apply_left(q_acc_);
  q_acc_.transposeInPlace();
  step_.apply_left(q_acc_);  // Φ (Φ Q)ᵀ = Φ Q Φᵀ for symmetric Q
  noise_.add_step(step_.h, q_acc_);
  last_ = s;
}

void ErrorStateFilter::propagate_to(Timestamp t, const ImuSample& next) {
  if (t <= last_.t) return;
  if (t >= next.t) {
    propagate(next);
    return;
  }
  propagate(interpolate_imu(last_, next, t));
}

Mat15 ErrorStateFilter::covariance() const {
  const Mat15 P = cov_.matrix().topLeftCorner<15, 15>();
  return phi_acc_ * P * phi_acc_.transpose() + q_acc_;
}

Vec15 ErrorStateFilter::sigmas() const {
  return cov_.matrix().diagonal().head<15>().cwiseMax(0.0).cwiseSqrt();
}

void ErrorStateFilter::finish_epoch() {
  phi_acc_.setIdentity();
  q_acc_.setZero();
}

void ErrorStateFilter::add_clone() { add_clone(x_.pose(), Mat6::Identity(), Mat6::Zero()); }

void ErrorStateFilter::add_clone(const Pose& T, const Mat6& J, const Mat6& own) {
  if (log_) throw std::logic_error("ErrorStateFilter: the transition log (smoother) does not support clones");
  if (!phi_acc_.isIdentity(0.0) || !q_acc_.isZero(0.0)) {
    cov_.propagate(phi_acc_, q_acc_, Eigen::VectorXd::Ones(cov_.dim()));
    finish_epoch();
  }
  cov_.add_clone(J, own);
  clones_.push_back(to_stamped(x_.t, T));
  while (static_cast<int>(clones_.size()) > options_.max_clones) {
    cov_.remove_clone(0);
    clones_.erase(clones_.begin());
  }
}

void ErrorStateFilter::add_clone_noise(int index, const Mat6& Q) { cov_.add_clone_noise(index, Q); }

int ErrorStateFilter::find_clone(Timestamp t, Timestamp tol_ns) const {
  for (int i = static_cast<int>(clones_.size()) - 1; i >= 0; --i)
    if (std::llabs(clones_[i].t - t) <= tol_ns) return i;
  return -1;
}

void ErrorStateFilter::remove_clones_before(Timestamp t) {
  while (!clones_.empty() && clones_.front().t < t) {
    cov_.remove_clone(0);
    clones_.erase(clones_.begin());
  }
}

EpochReport ErrorStateFilter::coast() {
  cov_.propagate(phi_acc_, q_acc_, Eigen::VectorXd::Ones(cov_.dim()));
  if (log_) {
    log_prior(phi_acc_);
    log_posterior();  // coasting: the posterior is the prior
  }
  finish_epoch();
  EpochReport rep;
  rep.t = x_.t;
  rep.outcome = EpochReport::Outcome::Coasting;
  rep.covariance = cov_.symmetrize_and_check();
  rep.sigmas = sigmas();
  rep.prior_sigmas = rep.sigmas;
  return rep;
}

EpochReport ErrorStateFilter::update(const LinearMeasurement& m, const MeasurementModel& model) {
  return run_epoch(m, fading_, true, model);
}
EpochReport ErrorStateFilter::update_auxiliary(const LinearMeasurement& m) {
  return run_epoch(m, fading_aux_, false);
}

namespace {
// The clones moved by their part of a correction dx (15 + 6 per clone).
std::vector<StampedPose> moved_clones(std::vector<StampedPose> clones, const Eigen::VectorXd& dx) {
  for (size_t c = 0; c < clones.size(); ++c) {
    const Pose T = to_pose(clones[c]).boxplus(dx.segment<6>(15 + 6 * static_cast<int>(c)));
    clones[c].q = T.q;
    clones[c].p = T.p;
  }
  return clones;
}
}  // namespace

EpochReport ErrorStateFilter::run_epoch(const LinearMeasurement& m, FadingEstimator& fading, bool primary,
                                        const MeasurementModel& model) {
  const int n = error_dim(), dof = static_cast<int>(m.r.size());
  if (m.H.rows() != dof || m.H.cols() != n || m.R.rows() != dof || m.R.cols() != dof)
    throw std::invalid_argument("ErrorStateFilter::update: measurement sizes do not match the error state");
  if (!m.r.allFinite() || !m.H.allFinite() || !m.R.allFinite())
    throw std::invalid_argument("ErrorStateFilter::update: non-finite measurement");
  EpochReport rep;
  rep.t = x_.t;
  rep.dof = dof;

  // 1. Innovation statistics before fading. Φ and Q of the augmented state: clones do not move.
  const Eigen::MatrixXd& Pp = cov_.matrix();  // P⁺ of the previous epoch
  Eigen::MatrixXd HPhi(dof, n);
  HPhi.leftCols<15>() = m.H.leftCols<15>() * phi_acc_;
  if (n > 15) HPhi.rightCols(n - 15) = m.H.rightCols(n - 15);
  const Eigen::MatrixXd Hx = m.H.leftCols<15>();
  const Eigen::MatrixXd HQHt = Hx * q_acc_ * Hx.transpose();
  const Eigen::MatrixXd S0 = HPhi * Pp * HPhi.transpose() + HQHt + m.R;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt0(S0);
  rep.nis0 = m.r.dot(ldlt0.solve(m.r));

  const double c_huber = chi2_quantile(options_.robust.huber_probability, dof);
  const double c_reject = chi2_quantile(options_.robust.reject_probability, dof);
  // 2-3. Fading. The epoch enters V with a preliminary Huber weight from NIS₀ (the final weight needs λ).
  const double w0 =
      options_.robust.mode == RobustOptions::Mode::Huber ? robust_weight(options_.robust, rep.nis0, c_huber) : 1.0;
  std::vector<FadingGroup> groups(3);
  for (int i = 0; i < 3; ++i) {
    groups[0].states.push_back(kDp + i);
    groups[0].states.push_back(kPhi + i);
    groups[1].states.push_back(kDv + i);
  }
  for (int i = kBg; i < 15; ++i) groups[2].states.push_back(i);
  for (int i = 15; i < n; ++i) groups[0].states.push_back(i);
  Eigen::VectorXd lambdas = Eigen::VectorXd::Ones(3);
  if (primary) lambdas = fading.update_groups(m.r, S0, HQHt, m.R, HPhi, Pp, groups, w0);
  rep.lambdas = lambdas.head<3>();
  Eigen::VectorXd sqrt_scale = Eigen::VectorXd::Ones(n);
  // With clones (relative coupling) absolute position and yaw are unobservable: fading their block each epoch would
  // grow their variance geometrically (λᵏ) until P is numerically singular, so only velocity and biases fade then.
  const int first_faded = n > 15 ? 1 : 0;
  for (int g = first_faded; g < 3; ++g)
    for (int i : groups[g].states) sqrt_scale[i] = std::sqrt(lambdas[g]);
  if (first_faded > 0) rep.lambdas[0] = 1.0;  // report the factors applied, not the ones estimated

  // 4. Faded prediction, S and NIS.
  cov_.propagate(phi_acc_, q_acc_, sqrt_scale);
  if (log_) log_prior(phi_acc_);
  finish_epoch();
  rep.prior_sigmas = sigmas();
  const Eigen::MatrixXd& P = cov_.matrix();
  Eigen::MatrixXd S = m.H * P * m.H.transpose() + m.R;
  {
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
    rep.nis = m.r.dot(ldlt.solve(m.r));
    rep.log_det_s = ldlt.vectorD().array().log().sum();
  }

  // 5. Robust rule.
  Eigen::MatrixXd R = m.R;
  bool reject = false;
  switch (options_.robust.mode) {
    case RobustOptions::Mode::Off: break;
    case RobustOptions::Mode::HardGate: reject = rep.nis > c_reject; break;
    case RobustOptions::Mode::Huber:
      if (rep.nis > c_reject && last_rejected_ && options_.robust.gross_twice_is_mismatch) {
        mismatch_ = true;  // a second gross epoch in a row: the model is wrong, not the measurement
      }
      const bool after_coast = primary && options_.robust.no_rejection_after_coast_s > 0 &&
                               (x_.t - last_update_t_) * 1e-9 > options_.robust.no_rejection_after_coast_s;
      if (mismatch_) {
        // Applied as is until an epoch is consistent again: down-weighting would starve a too-small P.
      } else if (rep.nis > c_reject && !after_coast &&
                 (options_.robust.allow_consecutive_rejections || !last_rejected_)) {
        reject = true;
      } else if (rep.nis > c_huber) {
        rep.weight = robust_weight(options_.robust, rep.nis, c_huber);
        R = m.R / rep.weight;
        S = m.H * P * m.H.transpose() + R;
        rep.outcome = EpochReport::Outcome::HuberWeighted;
      }
      break;
  }
  last_rejected_ = reject;
  if (rep.nis <= c_huber) mismatch_ = false;
  if (reject) {
    rep.outcome = EpochReport::Outcome::Rejected;
    rep.covariance = cov_.symmetrize_and_check();
    rep.sigmas = sigmas();
    if (log_) log_posterior();
    return rep;
  }

  // 6. (Iterated) Joseph update, injection, reset, check.
  if (primary) last_update_t_ = x_.t;
  Eigen::VectorXd r = m.r;
  LinearMeasurement last;  // the last linearisation when iterated
  const Eigen::MatrixXd* H = &m.H;
  if (model && options_.max_iterations > 1) {
    // Gauss-Newton on ½|δx|²_P⁻ + ½|z ⊟ h(x̂⁻ ⊞ δx)|²_R from δx = dx: with h re-linearised there,
    // dx ← K (r + H dx). Converges in 2-3 linearisations when the prediction is off by a few degrees.
    Eigen::VectorXd dx = cov_.correction(r, *H, S);
    for (int it = 1; it < options_.max_iterations; ++it) {
      LinearMeasurement next_m = model(x_.boxplus(dx.head<15>()), moved_clones(clones_, dx));
      if (next_m.r.size() != dof || next_m.H.rows() != dof || next_m.H.cols() != n || next_m.R.rows() != dof ||
          next_m.R.cols() != dof || !next_m.r.allFinite() || !next_m.H.allFinite() || !next_m.R.allFinite())
        break;  // no usable linearisation there: the last one stands
      last = std::move(next_m);
      r = last.r + last.H * dx;
      R = last.R / rep.weight;
      S = last.H * P * last.H.transpose() + R;
      H = &last.H;
      ++rep.linearisations;
      const Eigen::VectorXd next = cov_.correction(r, *H, S);
      const double change = (next - dx).norm();
      dx = next;
      if (change < 1e-9) break;
    }
  }
  const Eigen::VectorXd dx = cov_.joseph_update(r, *H, R, S);
  x_ = x_.boxplus(dx.head<15>());
  clones_ = moved_clones(std::move(clones_), dx);
  cov_.apply_reset(dx);
  rep.covariance = cov_.symmetrize_and_check();
  rep.sigmas = sigmas();
  if (log_) log_posterior();
  return rep;
}

}  // namespace vinav
