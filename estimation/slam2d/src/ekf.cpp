// 2-D EKF-SLAM: prediction, gated nearest-neighbour association, fading, Cholesky batch update, augmentation.
#include "vinav/estimation/slam2d/ekf.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <stdexcept>
#include "vinav/sensors/enum_names.h"
#include "vinav/sensors/field_check.h"

namespace vinav::slam2d {

namespace {
constexpr EnumName<FadeBlocks> kFadeBlockNames[] = {
    {FadeBlocks::Whole, "whole"}, {FadeBlocks::Vehicle, "vehicle"}, {FadeBlocks::VehicleBlock, "vehicle-block"}};
}  // namespace

bool parse_fade_blocks(const std::string& text, FadeBlocks* blocks) {
  return parse_enum_name(kFadeBlockNames, text, blocks);
}

const char* to_string(FadeBlocks blocks) { return enum_to_name(kFadeBlockNames, blocks); }

bool FilterOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("gate_reject", gate_reject, Bounds::positive())
      .rule("gate_augment", gate_augment >= gate_reject && std::isfinite(gate_augment),
            "must be finite and >= gate_reject")
      .number("q_factor", q_factor, Bounds::positive())
      .number("r_factor", r_factor, Bounds::positive())
      .rule("fading.mode", fading.mode != FadingOptions::Mode::PerGroup,
            "2-D SLAM fading is single-factor; choose the blocks with fade_blocks")
      .member("fading", fading)
      .ok();
}

Ekf::Ekf(FilterOptions options, const Eigen::Matrix2d& Q, const Eigen::Matrix2d& R, double wheelbase)
    : options_(options),
      Q_(options.q_factor * Q),
      R_(options.r_factor * R),
      wheelbase_(wheelbase),
      x_(Eigen::VectorXd::Zero(3)),
      P_(Eigen::MatrixXd::Zero(3, 3)),
      fader_(options.fading) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("slam2d::Ekf: " + error);
  if (!(wheelbase > 0.0)) throw std::invalid_argument("slam2d::Ekf: wheelbase must be > 0");
  if (!Q_.allFinite() || !R_.allFinite() || Q_.determinant() <= 0.0 || R_.determinant() <= 0.0)
    throw std::invalid_argument("slam2d::Ekf: Q and R must be finite and positive definite");
}

void Ekf::predict(double v, double g, double dt) {
  Eigen::Matrix3d Fx;
  Eigen::Matrix<double, 3, 2> Fu;
  const Pose2 xv = predict_vehicle(x_.head<3>(), v, g, wheelbase_, dt, &Fx, &Fu);
  const Eigen::Matrix3d FuQFut = Fu * Q_ * Fu.transpose();
  const Eigen::Matrix3d Pvv = P_.topLeftCorner<3, 3>();
  P_.topLeftCorner<3, 3>() = Fx * Pvv * Fx.transpose() + FuQFut;
  const Eigen::Index nm = P_.cols() - 3;
  if (nm > 0) {
    P_.topRightCorner(3, nm) = (Fx * P_.topRightCorner(3, nm)).eval();
    P_.bottomLeftCorner(nm, 3) = P_.topRightCorner(3, nm).transpose();
  }
  Q_acc_ = Fx * Q_acc_ * Fx.transpose() + FuQFut;
  x_.head<3>() = xv;
}

void Ekf::association_scores(const RangeBearing& z, int j, double* nis, double* nd) const {
  Eigen::Matrix<double, 2, 3> Hv;
  Eigen::Matrix2d Hl;
  const Eigen::Index l = 3 + 2 * j;
  const RangeBearing zp = observe_landmark(x_.head<3>(), x_.segment<2>(l), &Hv, &Hl);
  Eigen::Vector2d v = z - zp;
  v.y() = wrap_angle(v.y());
  const Eigen::Matrix2d HvPvl_t = Hv * P_.block<3, 2>(0, l) * Hl.transpose();
  Eigen::Matrix2d S = Hv * P_.topLeftCorner<3, 3>() * Hv.transpose() + HvPvl_t + HvPvl_t.transpose() +
                      Hl * P_.block<2, 2>(l, l) * Hl.transpose() + R_;
  S = 0.5 * (S + S.transpose());
  const double det = S.determinant();
  if (!(det > 0.0) || !std::isfinite(det)) {
    *nis = std::numeric_limits<double>::infinity();
    *nd = std::numeric_limits<double>::infinity();
    return;
  }
  *nis = v.dot(S.inverse() * v);
  *nd = *nis + std::log(det);
}

ObservationOutcome Ekf::associate(const RangeBearing& z) const {
  ObservationOutcome out;
  double nbest = std::numeric_limits<double>::infinity(), outer = std::numeric_limits<double>::infinity();
  int jbest = -1;
  double nis_best = 0.0;
  for (int j = 0; j < num_landmarks(); ++j) {
    double nis, nd;
    association_scores(z, j, &nis, &nd);
    if (nis < options_.gate_reject && nd < nbest) {
      nbest = nd;
      jbest = j;
      nis_best = nis;
    } else if (nis < outer) {
      outer = nis;
    }
  }
  if (jbest >= 0) {
    out.kind = ObservationOutcome::Kind::Associated;
    out.slot = jbest;
    out.nis = nis_best;
  } else if (outer > options_.gate_augment) {
    out.kind = ObservationOutcome::Kind::NewLandmark;
  }
  return out;
}

double Ekf::fade(const Eigen::VectorXd& nu, const Eigen::MatrixXd& S0) {
  const Eigen::Index m = nu.size();
  const Eigen::LLT<Eigen::MatrixXd> llt(S0);
  if (llt.info() != Eigen::Success) throw std::runtime_error("slam2d::Ekf: S0 is not positive definite");
  const Eigen::MatrixXd Hv = H_.leftCols(3);
  const double dim = static_cast<double>(m);
  Eigen::MatrixXd RR = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index i = 0; i < m; i += 2) RR.block<2, 2>(i, i) = R_;
  const double nis0 = nu.dot(llt.solve(nu));
  const double q_bar = llt.solve(Hv * Q_acc_ * Hv.transpose()).trace() / dim;
  const double r_bar = llt.solve(RR).trace() / dim;
  double m_bar, known;
  if (options_.fade_blocks == FadeBlocks::Whole) {
    m_bar = 1.0 - q_bar - r_bar;  // tr(S0⁻¹ H Φ P⁺ Φᵀ Hᵀ)/m, since S0 = HΦP⁺ΦᵀHᵀ + H Q_acc Hᵀ + R
    known = q_bar;
  } else {
    const Eigen::Matrix3d phi_p_phi_vv = P_.topLeftCorner<3, 3>() - Q_acc_;
    m_bar = llt.solve(Hv * phi_p_phi_vv * Hv.transpose()).trace() / dim;
    known = 1.0 - r_bar - m_bar;  // H Q_acc Hᵀ plus the map block and the cross terms, not faded
  }
  if (!std::isfinite(nis0) || !std::isfinite(m_bar)) throw std::runtime_error("slam2d::Ekf: non-finite innovation");
  const Eigen::VectorXd nu1 = Eigen::VectorXd::Constant(1, std::sqrt(nis0 / dim));
  const Eigen::MatrixXd one = Eigen::MatrixXd::Constant(1, 1, 1.0);
  const double lambda = fader_.update(nu1, one, Eigen::MatrixXd::Constant(1, 1, known),
                                      Eigen::MatrixXd::Constant(1, 1, r_bar), Eigen::MatrixXd::Constant(1, 1, m_bar));
  if (lambda == 1.0) return 1.0;
  const Eigen::Index n = P_.rows();
  if (options_.fade_blocks == FadeBlocks::Whole) {
    P_ *= lambda;
    P_.topLeftCorner<3, 3>() -= (lambda - 1.0) * Q_acc_;
  } else if (options_.fade_blocks == FadeBlocks::VehicleBlock) {
    P_.topLeftCorner<3, 3>() = lambda * (P_.topLeftCorner<3, 3>() - Q_acc_) + Q_acc_;
  } else {
    const double s = std::sqrt(lambda);
    P_.topLeftCorner<3, 3>() = lambda * (P_.topLeftCorner<3, 3>() - Q_acc_) + Q_acc_;
    if (n > 3) {
      P_.topRightCorner(3, n - 3) *= s;
      P_.bottomLeftCorner(n - 3, 3) *= s;
    }
  }
  return lambda;
}

void Ekf::augment(const RangeBearing& z) {
  Eigen::Matrix<double, 2, 3> Gv;
  Eigen::Matrix2d Gz;
  const Point2 l = landmark_from_observation(x_.head<3>(), z, &Gv, &Gz);
  const Eigen::Index len = x_.size();
  x_.conservativeResize(len + 2);
  x_.segment<2>(len) = l;
  P_.conservativeResize(len + 2, len + 2);
  P_.block<2, 2>(len, len) = Gv * P_.topLeftCorner<3, 3>() * Gv.transpose() + Gz * R_ * Gz.transpose();
  P_.block(len, 0, 2, len) = Gv * P_.topRows(3).leftCols(len);  // vehicle and all existing landmarks
  P_.block(0, len, len, 2) = P_.block(len, 0, 2, len).transpose();
}

ScanReport Ekf::process_scan(const std::vector<Observation>& observations) {
  ScanReport rep;
  const int nz = static_cast<int>(observations.size());
  rep.outcomes.resize(nz);
  std::vector<int> assoc_obs, assoc_slot, new_obs;
  if (options_.known_association) {
    int next_slot = num_landmarks();
    for (int i = 0; i < nz; ++i) {
      const int id = observations[i].landmark_id;
      if (id < 0) throw std::invalid_argument("slam2d::Ekf: known association needs landmark ids");
      if (id >= static_cast<int>(known_slot_.size())) known_slot_.resize(id + 1, -1);
      ObservationOutcome& o = rep.outcomes[i];
      if (known_slot_[id] < 0) {
        o.kind = ObservationOutcome::Kind::NewLandmark;
        known_slot_[id] = next_slot++;
      } else {
        o.kind = ObservationOutcome::Kind::Associated;
        o.slot = known_slot_[id];
        double nd;
        association_scores(observations[i].z, o.slot, &o.nis, &nd);
      }
    }
  } else {
    for (int i = 0; i < nz; ++i) rep.outcomes[i] = associate(observations[i].z);
  }
  for (int i = 0; i < nz; ++i) {
    switch (rep.outcomes[i].kind) {
      case ObservationOutcome::Kind::Associated:
        assoc_obs.push_back(i);
        assoc_slot.push_back(rep.outcomes[i].slot);
        break;
      case ObservationOutcome::Kind::NewLandmark: new_obs.push_back(i); break;
      case ObservationOutcome::Kind::Discarded: ++rep.discarded; break;
    }
  }
  rep.associated = static_cast<int>(assoc_obs.size());
  rep.added = static_cast<int>(new_obs.size());

  if (!assoc_obs.empty()) {
    const Eigen::Index n = x_.size();
    const Eigen::Index m = 2 * static_cast<Eigen::Index>(assoc_obs.size());
    H_.setZero(m, n);
    Eigen::VectorXd nu(m);
    for (size_t k = 0; k < assoc_obs.size(); ++k) {
      Eigen::Matrix<double, 2, 3> Hv;
      Eigen::Matrix2d Hl;
      const Eigen::Index l = 3 + 2 * assoc_slot[k];
      const RangeBearing zp = observe_landmark(x_.head<3>(), x_.segment<2>(l), &Hv, &Hl);
      const Eigen::Index r = 2 * static_cast<Eigen::Index>(k);
      H_.block<2, 3>(r, 0) = Hv;
      H_.block<2, 2>(r, l) = Hl;
      nu.segment<2>(r) = observations[assoc_obs[k]].z - zp;
      nu[r + 1] = wrap_angle(nu[r + 1]);
    }
    auto innovation_cov = [&]() {
      PHt_.noalias() = P_ * H_.transpose();
      Eigen::MatrixXd S = H_ * PHt_;
      for (Eigen::Index i = 0; i < m; i += 2) S.block<2, 2>(i, i) += R_;
      return Eigen::MatrixXd(0.5 * (S + S.transpose()));
    };
    Eigen::MatrixXd S = innovation_cov();
    rep.lambda = fade(nu, S);
    if (rep.lambda != 1.0) S = innovation_cov();
    if (options_.keep_prior) prior_ = P_;
    const Eigen::LLT<Eigen::MatrixXd> llt(S);
    if (llt.info() != Eigen::Success)
      throw std::runtime_error("slam2d::Ekf: innovation covariance is not positive definite");
    // W1 = P Hᵀ L⁻ᵀ (S = L Lᵀ): x += W1 L⁻¹ ν, P -= W1 W1ᵀ.
    W1_ = llt.matrixL().solve(PHt_.transpose()).transpose();
    const Eigen::VectorXd white = llt.matrixL().solve(nu);
    rep.nis = white.squaredNorm();
    rep.nis_dof = static_cast<int>(m);
    x_.noalias() += W1_ * white;
    P_.noalias() -= W1_ * W1_.transpose();
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = i + 1; j < n; ++j) P_(i, j) = P_(j, i) = 0.5 * (P_(i, j) + P_(j, i));
    if (!x_.allFinite() || !P_.allFinite()) throw std::runtime_error("slam2d::Ekf: update produced non-finite state");
  }
  for (int i : new_obs) {
    rep.outcomes[i].slot = num_landmarks();
    augment(observations[i].z);
  }
  rep.epoch = !assoc_obs.empty() || !new_obs.empty();
  if (rep.epoch) Q_acc_.setZero();
  return rep;
}

}  // namespace vinav::slam2d
