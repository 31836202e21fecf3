// The factor graph as a Ceres problem, its solve and the Schur-complement marginalisation (see factor_graph.h).
#include "vinav/estimation/graph/factor_graph.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "vinav/sensors/field_check.h"

namespace vinav {

bool GraphSolverOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .integer("max_iterations", max_iterations, 1)
      .number("function_tolerance", function_tolerance, Bounds::positive())
      .number("gradient_tolerance", gradient_tolerance, Bounds::positive())
      .number("parameter_tolerance", parameter_tolerance, Bounds::positive())
      .integer("num_threads", num_threads, 1)
      .ok();
}

std::string sparse_backend() {
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) return "SUITE_SPARSE";
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) return "EIGEN_SPARSE";
  return "";
}

std::int64_t FactorGraph::add_keyframe(const NavState& x) {
  if (!keyframes_.empty() && x.t <= keyframes_.back().t)
    throw std::invalid_argument("factor graph: keyframe stamps must increase (" + std::to_string(x.t) +
                                " ns after " + std::to_string(keyframes_.back().t) + " ns)");
  keyframes_.push_back(GraphKeyframe::from(x));
  return last_id();
}

const GraphKeyframe& FactorGraph::keyframe(std::int64_t id) const {
  if (id < first_id_ || id > last_id())
    throw std::out_of_range("factor graph: keyframe " + std::to_string(id) + " is not in the graph");
  return keyframes_[static_cast<size_t>(id - first_id_)];
}
GraphKeyframe& FactorGraph::keyframe(std::int64_t id) {
  return const_cast<GraphKeyframe&>(static_cast<const FactorGraph&>(*this).keyframe(id));
}

void FactorGraph::set_gravity(const Vec3& g, bool estimate_direction) {
  gravity_ = {g.x(), g.y(), g.z()};
  estimate_gravity_ = estimate_direction;
}

void FactorGraph::set_time_offset(double td, bool estimate, double bound_s) {
  if (!std::isfinite(td) || (estimate && !(bound_s > 0)))
    throw std::invalid_argument("factor graph: time offset must be finite and its bound > 0");
  td_[0] = td_center_ = td;
  td_bound_ = bound_s;
  estimate_td_ = estimate;
}

double* FactorGraph::block(const FactorBlock& b) {
  if (b.block == KeyframeBlock::Gravity) return gravity_.data();
  if (b.block == KeyframeBlock::TimeOffset) return td_.data();
  return keyframe(b.keyframe).block(b.block);
}

void FactorGraph::add_factor(Factor f) {
  for (const FactorBlock& b : f.blocks)
    if (b.keyframe != kGraphBlock) keyframe(b.keyframe);  // throws for an unknown keyframe
  factors_.push_back(std::move(f));
}

int FactorGraph::count(Factor::Kind kind) const {
  return static_cast<int>(std::count_if(factors_.begin(), factors_.end(), [&](const Factor& f) { return f.kind == kind; }));
}

GraphSolveReport FactorGraph::solve(const GraphSolverOptions& o) {
  GraphSolveReport report;
  std::string why;
  if (!o.IsValid(&why)) {
    report.message = why;
    return report;
  }
  if (keyframes_.empty()) {
    report.message = "empty graph";
    return report;
  }
  if (count(Factor::Kind::Prior) == 0) {
    report.message = "no prior factor: the gauge (position, yaw) is free, the problem is singular";
    return report;
  }
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>> pose_manifold;
  for (GraphKeyframe& k : keyframes_) {
    problem.AddParameterBlock(k.pose.data(), 7, &pose_manifold);
    problem.AddParameterBlock(k.v.data(), 3);
    problem.AddParameterBlock(k.bg.data(), 3);
    problem.AddParameterBlock(k.ba.data(), 3);
  }
  ceres::SphereManifold<3> sphere;
  problem.AddParameterBlock(gravity_.data(), 3);
  if (estimate_gravity_)
    problem.SetManifold(gravity_.data(), &sphere);
  else
    problem.SetParameterBlockConstant(gravity_.data());
  problem.AddParameterBlock(td_.data(), 1);
  if (estimate_td_) {
    problem.SetParameterLowerBound(td_.data(), 0, td_center_ - td_bound_);
    problem.SetParameterUpperBound(td_.data(), 0, td_center_ + td_bound_);
  } else {
    problem.SetParameterBlockConstant(td_.data());
  }
  std::vector<double*> blocks;
  for (const Factor& f : factors_) {
    blocks.clear();
    for (const FactorBlock& b : f.blocks) blocks.push_back(block(b));
    problem.AddResidualBlock(f.cost.get(), f.loss.get(), blocks);
  }

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.gradient_tolerance = o.gradient_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.num_threads = o.num_threads;
  so.logging_type = ceres::SILENT;
  std::string note;
  if (o.linear_solver == GraphSolverOptions::LinearSolver::DenseCholesky) {
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  } else if (sparse_backend() == "SUITE_SPARSE") {
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  } else if (sparse_backend() == "EIGEN_SPARSE") {
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
    note = "this Ceres has no SuiteSparse: Eigen's sparse Cholesky used instead; ";
  } else {
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    note = "this Ceres has no sparse linear algebra: dense Cholesky used (slow for long runs); ";
  }
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  bool finite = true;
  for (const GraphKeyframe& k : keyframes_)
    for (KeyframeBlock b : {KeyframeBlock::Pose, KeyframeBlock::Velocity, KeyframeBlock::GyroBias,
                            KeyframeBlock::AccelBias})
      for (int n = 0; n < GraphKeyframe::block_size(b); ++n) finite = finite && std::isfinite(k.block(b)[n]);
  finite = finite && std::isfinite(td_[0]);
  report.usable = summary.IsSolutionUsable() && finite;
  report.message = note + summary.message + (finite ? "" : " (non-finite estimate)");
  report.linear_solver = std::string(ceres::LinearSolverTypeToString(summary.linear_solver_type_used));
  if (summary.linear_solver_type_used == ceres::SPARSE_NORMAL_CHOLESKY)
    report.linear_solver +=
        std::string(" (") + ceres::SparseLinearAlgebraLibraryTypeToString(so.sparse_linear_algebra_library_type) + ")";
  report.iterations = static_cast<int>(summary.iterations.size());
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  if (estimate_td_) {
    report.td_s = td_[0];
    if (report.usable) {
      // σ of td from the Gauss-Newton covariance at the solution (all other variables marginalised).
      ceres::Covariance::Options co;
      co.num_threads = o.num_threads;
      ceres::Covariance cov(co);
      const std::vector<std::pair<const double*, const double*>> want = {{td_.data(), td_.data()}};
      double var = 0;
      if (cov.Compute(want, &problem) && cov.GetCovarianceBlock(td_.data(), td_.data(), &var) && var >= 0)
        report.td_sigma_s = std::sqrt(var);
    }
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

void schur_marginal_prior(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, int m, double floor,
                          Eigen::MatrixXd* A, Eigen::VectorXd* b) {
  const int n = static_cast<int>(H.rows()) - m;
  auto floored_inverse = [&](const Eigen::MatrixXd& S) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (S + S.transpose()));
    const double cut = floor * std::max(es.eigenvalues().maxCoeff(), 0.0);
    Eigen::VectorXd inv = es.eigenvalues().unaryExpr([&](double l) { return l > cut && l > 0 ? 1.0 / l : 0.0; });
    return Eigen::MatrixXd(es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose());
  };
  const Eigen::MatrixXd Hmm_inv = floored_inverse(H.topLeftCorner(m, m));
  const Eigen::MatrixXd Hrm = H.bottomLeftCorner(n, m);
  const Eigen::MatrixXd Hs = H.bottomRightCorner(n, n) - Hrm * Hmm_inv * Hrm.transpose();
  const Eigen::VectorXd gs = g.tail(n) - Hrm * Hmm_inv * g.head(m);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Hs + Hs.transpose()));
  const double cut = floor * std::max(es.eigenvalues().maxCoeff(), 0.0);
  std::vector<int> kept;
  for (int i = 0; i < n; ++i)
    if (es.eigenvalues()[i] > cut && es.eigenvalues()[i] > 0) kept.push_back(i);
  A->resize(static_cast<int>(kept.size()), n);
  b->resize(static_cast<int>(kept.size()));
  for (size_t r = 0; r < kept.size(); ++r) {
    const double l = es.eigenvalues()[kept[r]];
    const Eigen::VectorXd v = es.eigenvectors().col(kept[r]);
    A->row(static_cast<int>(r)) = std::sqrt(l) * v.transpose();
    (*b)[static_cast<int>(r)] = v.dot(gs) / std::sqrt(l);
  }
}

void FactorGraph::marginalize_oldest(const MarginalizationOptions& o) {
  if (keyframes_.size() < 2) throw std::logic_error("marginalize_oldest: needs at least two keyframes");
  if (estimate_gravity_) throw std::logic_error("marginalize_oldest: gravity must be held constant in a window");
  const std::int64_t m = first_id_, next = m + 1;
  const std::vector<std::int64_t> ids = {m, next};
  const int n = 2 * kErrorDim + (estimate_td_ ? 1 : 0);  // [oldest, next, td]
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  std::vector<Factor> remaining;
  for (Factor& f : factors_) {
    if (f.first_keyframe() != m) {
      remaining.push_back(std::move(f));
      continue;
    }
    if (f.last_keyframe() > next)
      throw std::logic_error("marginalize_oldest: a factor links the oldest keyframe to one beyond the next");
    const LinearizedFactor lin =
        linearize(f, ids, [&](std::int64_t id) -> const GraphKeyframe& { return keyframe(id); }, gravity_.data(),
                  estimate_td_ ? td_.data() : nullptr);
    H += lin.J.transpose() * lin.J;
    g += lin.J.transpose() * lin.r;
  }
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  schur_marginal_prior(H, g, kErrorDim, o.eigen_floor, &A, &b);
  factors_ = std::move(remaining);
  const NavState x_bar = keyframe(next).state();
  keyframes_.pop_front();
  ++first_id_;
  if (A.rows() > 0)
    factors_.push_back(linear_prior_factor(next, x_bar, A, b, estimate_td_ ? std::optional<double>(td_[0]) : std::nullopt));
}

}  // namespace vinav
