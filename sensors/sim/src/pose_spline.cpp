// Smoothing B-spline through sampled poses: least-squares fit on position and on quaternion components.
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "vinav/sensors/field_check.h"
#include "vinav/sensors/sim/pose_spline.h"
#include "vinav/sensors/rigid_fit.h"

namespace vinav::sim {
namespace {

// Cardinal B-spline of degree p, support [0, p+1).
double cardinal_bspline(int p, double x) {
  if (p == 0) return (x >= 0.0 && x < 1.0) ? 1.0 : 0.0;
  return (x * cardinal_bspline(p - 1, x) + (p + 1 - x) * cardinal_bspline(p - 1, x - 1.0)) / p;
}

// blend(j, k): coefficient of u^k in the weight of control point (segment + j), u in [0, 1).
Eigen::MatrixXd blending_matrix(int p) {
  const int n = p + 1;
  Eigen::MatrixXd V(n, n), W(n, n);
  for (int r = 0; r < n; ++r) {
    const double u = (r + 0.5) / n;
    for (int k = 0; k < n; ++k) V(r, k) = std::pow(u, k);
    for (int j = 0; j < n; ++j) W(r, j) = cardinal_bspline(p, u + p - j);
  }
  // V * C = W, C(k, j): coefficient of u^k for control j.
  const Eigen::MatrixXd C = V.fullPivLu().solve(W);
  return C.transpose();
}

}  // namespace

bool PoseSplineOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .integer("degree", degree, 3, 7)
      .number("knot_spacing_s", knot_spacing_s, Bounds::open(0.0, 100.0))
      .number("smoothing_weight", smoothing_weight, Bounds::non_negative())
      .ok();
}

PoseSpline::PoseSpline(const std::vector<StampedPose>& poses, const PoseSplineOptions& options)
    : degree_(options.degree) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("pose spline options: " + why);
  const int p = degree_;
  if (static_cast<int>(poses.size()) < p + 2)
    throw std::invalid_argument("a pose spline of degree " + std::to_string(p) + " needs at least " +
                                std::to_string(p + 2) + " poses");
  for (size_t i = 1; i < poses.size(); ++i)
    if (poses[i].t <= poses[i - 1].t) throw std::invalid_argument("pose stamps must be strictly increasing");
  t0_ = poses.front().t;
  duration_ = static_cast<double>(poses.back().t - t0_) * 1e-9;
  segments_ = std::max(1, static_cast<int>(std::ceil(duration_ / options.knot_spacing_s - 1e-9)));
  spacing_ = duration_ / segments_;
  blend_ = blending_matrix(p);
  const int n_ctrl = segments_ + p;
  const int n_data = static_cast<int>(poses.size());

  // Sign-continuous quaternions (w, x, y, z).
  std::vector<Eigen::Vector4d> qs(n_data);
  for (int i = 0; i < n_data; ++i) {
    const Quat q = poses[i].q.normalized();
    qs[i] = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    if (i > 0 && qs[i].dot(qs[i - 1]) < 0.0) qs[i] = -qs[i];
  }

  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<size_t>(n_data) * (p + 1));
  Eigen::MatrixXd rhs_p(n_data, 3), rhs_q(n_data, 4);
  std::vector<int> per_segment(segments_, 0);
  for (int i = 0; i < n_data; ++i) {
    const double tau = static_cast<double>(poses[i].t - t0_) * 1e-9;
    int s = std::min(segments_ - 1, static_cast<int>(std::floor(tau / spacing_)));
    const double u = tau / spacing_ - s;
    ++per_segment[s];
    for (int j = 0; j <= p; ++j) {
      double w = 0, uk = 1;
      for (int k = 0; k <= p; ++k, uk *= u) w += blend_(j, k) * uk;
      trip.emplace_back(i, s + j, w);
    }
    rhs_p.row(i) = poses[i].p.transpose();
    rhs_q.row(i) = qs[i].transpose();
  }
  Eigen::SparseMatrix<double> A(n_data, n_ctrl);
  A.setFromTriplets(trip.begin(), trip.end());
  // Third-difference penalty, scaled by the data per control point so the weight does not depend on the rate.
  std::vector<Eigen::Triplet<double>> dtrip;
  const double w = std::sqrt(options.smoothing_weight * static_cast<double>(n_data) / n_ctrl);
  for (int r = 0; r + 3 < n_ctrl; ++r) {
    dtrip.emplace_back(r, r, -w);
    dtrip.emplace_back(r, r + 1, 3 * w);
    dtrip.emplace_back(r, r + 2, -3 * w);
    dtrip.emplace_back(r, r + 3, w);
  }
  Eigen::SparseMatrix<double> D(std::max(0, n_ctrl - 3), n_ctrl);
  D.setFromTriplets(dtrip.begin(), dtrip.end());
  Eigen::SparseMatrix<double> N = Eigen::SparseMatrix<double>(A.transpose() * A) +
                                  Eigen::SparseMatrix<double>(D.transpose() * D);
  // A tiny ridge keeps control points without data (long gaps with smoothing 0) determined.
  for (int i = 0; i < n_ctrl; ++i) N.coeffRef(i, i) += 1e-12 * n_data / n_ctrl;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(N);
  if (ldlt.info() != Eigen::Success) throw std::invalid_argument("pose spline fit: normal equations not solvable");
  const Eigen::MatrixXd cp = ldlt.solve(Eigen::MatrixXd(A.transpose() * rhs_p));
  const Eigen::MatrixXd cq = ldlt.solve(Eigen::MatrixXd(A.transpose() * rhs_q));
  if (!cp.allFinite() || !cq.allFinite()) throw std::invalid_argument("pose spline fit gave non-finite values");
  ctrl_p_ = cp.transpose();
  ctrl_q_ = cq.transpose();

  double se_p = 0, se_r = 0;
  for (int i = 0; i < n_data; ++i) {
    const KinematicState st = Evaluate(static_cast<double>(poses[i].t - t0_) * 1e-9);
    se_p += (st.p_w - poses[i].p).squaredNorm();
    const double ang = rotation_angle(st.q_w_b, poses[i].q);
    se_r += ang * ang;
  }
  rms_pos_ = std::sqrt(se_p / n_data);
  rms_rot_ = std::sqrt(se_r / n_data);
}

template <int D>
void PoseSpline::eval(const Eigen::Matrix<double, D, Eigen::Dynamic>& ctrl, double t, Eigen::Matrix<double, D, 1>* d0,
                      Eigen::Matrix<double, D, 1>* d1, Eigen::Matrix<double, D, 1>* d2) const {
  const int p = degree_;
  int s = std::min(segments_ - 1, std::max(0, static_cast<int>(std::floor(t / spacing_))));
  const double u = t / spacing_ - s;
  d0->setZero();
  d1->setZero();
  d2->setZero();
  for (int j = 0; j <= p; ++j) {
    double b0 = 0, b1 = 0, b2 = 0;
    for (int k = 0; k <= p; ++k) {
      const double c = blend_(j, k);
      b0 += c * std::pow(u, k);
      if (k >= 1) b1 += c * k * std::pow(u, k - 1);
      if (k >= 2) b2 += c * k * (k - 1) * std::pow(u, k - 2);
    }
    *d0 += b0 * ctrl.col(s + j);
    *d1 += (b1 / spacing_) * ctrl.col(s + j);
    *d2 += (b2 / (spacing_ * spacing_)) * ctrl.col(s + j);
  }
}

KinematicState PoseSpline::Evaluate(double t) const {
  t = std::clamp(t, 0.0, duration_);
  KinematicState st;
  eval<3>(ctrl_p_, t, &st.p_w, &st.v_w, &st.a_w);
  Eigen::Vector4d s, sd, sdd;
  eval<4>(ctrl_q_, t, &s, &sd, &sdd);
  const double n = s.norm();
  const double nd = s.dot(sd) / n;
  const double ndd = (sd.dot(sd) + s.dot(sdd)) / n - nd * nd / n;
  const Eigen::Vector4d q = s / n;
  const Eigen::Vector4d qd = sd / n - s * nd / (n * n);
  const Eigen::Vector4d qdd = sdd / n - 2.0 * sd * nd / (n * n) - s * ndd / (n * n) + 2.0 * s * nd * nd / (n * n * n);
  const Quat Q(q[0], q[1], q[2], q[3]);
  const Quat Qd(qd[0], qd[1], qd[2], qd[3]);
  const Quat Qdd(qdd[0], qdd[1], qdd[2], qdd[3]);
  st.q_w_b = Q;
  st.omega_b = 2.0 * (Q.conjugate() * Qd).vec();
  st.alpha_b = 2.0 * (Q.conjugate() * Qdd).vec();
  return st;
}

namespace {

struct RotationBiasFit {
  Mat3 R = Mat3::Identity();
  Vec3 b = Vec3::Zero();
  double rms = 0;
};

/// m ≈ R·f + b in least squares (the kernel's rigid fit), with its RMS residual.
RotationBiasFit fit_rotation_bias(const std::vector<Vec3>& f, const std::vector<Vec3>& m) {
  const RigidFitResult fit = fit_similarity(f, m, false);
  if (!fit.ok) throw std::invalid_argument("accelerometer frame fit: " + fit.reason);
  RotationBiasFit r;
  r.R = fit.transform.R;
  r.b = fit.transform.t;
  double se = 0;
  for (size_t i = 0; i < f.size(); ++i) se += (m[i] - r.R * f[i] - r.b).squaredNorm();
  r.rms = std::sqrt(se / f.size());
  return r;
}

// Centred moving average over window_s of values at times t (sorted), in place; 0 = no smoothing.
void moving_average(const std::vector<double>& t, std::vector<Vec3>* v, double window_s) {
  if (window_s <= 0 || v->empty()) return;
  const std::vector<Vec3> in = *v;
  size_t j0 = 0, j1 = 0;
  Vec3 sum = Vec3::Zero();
  for (size_t i = 0; i < t.size(); ++i) {
    while (j1 < t.size() && t[j1] <= t[i] + 0.5 * window_s) sum += in[j1++];
    while (t[j0] < t[i] - 0.5 * window_s) sum -= in[j0++];
    (*v)[i] = sum / static_cast<double>(j1 - j0);
  }
}

}  // namespace

AccelerometerFit fit_accelerometer(const Trajectory& traj, Timestamp t0,
                                   const std::vector<std::pair<Timestamp, Vec3>>& accel, double gravity,
                                   double max_offset_s, double step_s, double window_s) {
  const Vec3 g_w(0, 0, -gravity);
  AccelerometerFit best;
  best.rms = std::numeric_limits<double>::infinity();
  const int steps = (max_offset_s > 0 && step_s > 0) ? static_cast<int>(std::floor(max_offset_s / step_s + 1e-9)) : 0;
  for (int k = -steps; k <= steps; ++k) {
    const double off = k * step_s;
    std::vector<Vec3> f, fg, m;
    std::vector<double> ts;
    // Keep only measurements whose shifted time is inside the trajectory for every offset of the grid, so all
    // offsets are compared on the same samples.
    for (const auto& [t, a] : accel) {
      const double tt = static_cast<double>(t - t0) * 1e-9;
      if (tt - steps * step_s < 0 || tt + steps * step_s > traj.duration()) continue;
      const KinematicState st = traj.Evaluate(tt - off);
      f.push_back(st.q_w_b.conjugate() * (st.a_w - g_w));
      fg.push_back(st.q_w_b.conjugate() * (-g_w));
      m.push_back(a);
      ts.push_back(tt);
    }
    moving_average(ts, &f, window_s);
    moving_average(ts, &fg, window_s);
    moving_average(ts, &m, window_s);
    if (f.size() < 10) throw std::invalid_argument("fewer than 10 accelerometer samples inside the trajectory");
    const RotationBiasFit r = fit_rotation_bias(f, m);
    if (r.rms < best.rms) {
      best.samples = static_cast<int>(f.size());
      best.R_s_x = r.R;
      best.bias = r.b;
      best.rms = r.rms;
      best.time_offset_s = off;
      best.rms_gravity_only = fit_rotation_bias(fg, m).rms;
      Vec3 mean = Vec3::Zero();
      for (const auto& v : m) mean += v;
      mean /= m.size();
      double se = 0;
      for (const auto& v : m) se += (v - mean).squaredNorm();
      best.rms_about_mean = std::sqrt(se / m.size());
    }
  }
  return best;
}

}  // namespace vinav::sim
