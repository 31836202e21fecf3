// 3-point RANSAC with adaptive iteration count, depth-dependent threshold, refit and covariance.
#include "vinav/frontend/ransac.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "vinav/frontend/pose_covariance.h"
#include "vinav/sensors/field_check.h"

namespace vinav {

bool RansacOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("confidence", confidence, Bounds::open(0.0, 1.0))
      .integer("min_iterations", min_iterations, 1, 10000000)
      .integer("max_iterations", max_iterations, 1, 10000000)
      .rule("max_iterations", max_iterations >= min_iterations, "need min_iterations <= max_iterations")
      .number("inlier_sigmas", inlier_sigmas, Bounds::positive())
      .number("min_threshold_m", min_threshold_m, Bounds::non_negative())
      .integer("min_matches", min_matches, 3, 1000000)
      .integer("min_inliers", min_inliers, 3, 1000000)
      .number("min_sample_spread", min_sample_spread, Bounds::non_negative())
      .integer("refit_rounds", refit_rounds, 1, 100)
      .rule("refit.estimate_scale", !refit.estimate_scale, "the camera motion is rigid: must be false")
      .member("refit", refit)
      .ok();
}

namespace {

Pose to_pose(const SimilarityTransform& T) { return Pose(Quat(T.R), T.t); }

int count_inliers(const Pose& T, const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                  const std::vector<double>& thr2, std::vector<char>* mask, double* sq_sum) {
  int n = 0;
  double s = 0;
  const Mat3 R = T.q.toRotationMatrix();
  for (size_t i = 0; i < a.size(); ++i) {
    const double e2 = (a[i] - (R * b[i] + T.p)).squaredNorm();
    const bool in = e2 < thr2[i];
    if (mask) (*mask)[i] = in;
    if (in) ++n, s += e2;
  }
  if (sq_sum) *sq_sum = s;
  return n;
}

}  // namespace

RansacResult ransac_rigid_motion(const std::vector<Vec3>& x_ref_in, const std::vector<Vec3>& x_cur_in,
                                 const std::vector<double>& sigma_in, const RansacOptions& o) {
  RansacResult out;
  PoseMeasurement& m = out.measurement;
  auto fail = [&](PoseMeasurement::Status s, std::string reason) {
    m.status = s;
    m.reason = std::move(reason);
    m.q = Quat::Identity();
    m.p = Vec3::Zero();
    out.T_ref_cur = Pose();
    return out;
  };
  const size_t n_in = x_ref_in.size();
  out.inlier.assign(n_in, 0);
  m.matches = static_cast<int>(n_in);
  if (x_cur_in.size() != n_in || sigma_in.size() != n_in)
    return fail(PoseMeasurement::Status::TooFewMatches, "ransac: input sizes differ");
  // Keep finite pairs only; remember where they came from.
  std::vector<Vec3> a, b;
  std::vector<double> sig, thr2;
  std::vector<size_t> origin;
  for (size_t i = 0; i < n_in; ++i) {
    if (!x_ref_in[i].allFinite() || !x_cur_in[i].allFinite() || !(sigma_in[i] > 0) || !std::isfinite(sigma_in[i]))
      continue;
    a.push_back(x_ref_in[i]);
    b.push_back(x_cur_in[i]);
    sig.push_back(sigma_in[i]);
    const double t = std::max(o.inlier_sigmas * sigma_in[i], o.min_threshold_m);
    thr2.push_back(t * t);
    origin.push_back(i);
  }
  const int n = static_cast<int>(a.size());
  if (n < o.min_matches)
    return fail(PoseMeasurement::Status::TooFewMatches,
                "too few 3-D matches (" + std::to_string(n) + " < " + std::to_string(o.min_matches) + ")");
  if (points_collinear(b, 1e-3) || points_collinear(a, 1e-3))
    return fail(PoseMeasurement::Status::Degenerate, "degenerate geometry: all matched points are collinear");

  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  Pose best;
  int best_count = -1;
  double best_sq = 0;
  long needed = o.max_iterations;
  int it = 0, good_samples = 0;
  std::vector<Vec3> sa(3), sb(3);
  for (; it < o.max_iterations && (it < o.min_iterations || it < needed); ++it) {
    int i0 = pick(rng), i1 = pick(rng), i2 = pick(rng);
    if (i0 == i1 || i0 == i2 || i1 == i2) continue;
    // Thin triangles (nearly collinear samples) give an ill-determined rotation about their line.
    const Vec3 e1 = b[i1] - b[i0], e2 = b[i2] - b[i0];
    const double longest = std::max({e1.norm(), e2.norm(), (b[i2] - b[i1]).norm()});
    if (!(longest > 0) || e1.cross(e2).norm() / longest < o.min_sample_spread) continue;
    sa = {a[i0], a[i1], a[i2]};
    sb = {b[i0], b[i1], b[i2]};
    const AbsoluteOrientationResult fit = umeyama(sb, sa, false);
    if (!fit.ok) continue;
    ++good_samples;
    const Pose T = to_pose(fit.transform);
    double sq = 0;
    const int count = count_inliers(T, a, b, thr2, nullptr, &sq);
    if (count > best_count || (count == best_count && sq < best_sq)) {
      best_count = count;
      best_sq = sq;
      best = T;
      const double w = static_cast<double>(count) / n;
      const double denom = std::log(1.0 - std::pow(std::min(w, 1.0 - 1e-12), 3));
      needed = denom < 0 ? static_cast<long>(std::ceil(std::log(1.0 - o.confidence) / denom)) : o.max_iterations;
    }
  }
  out.iterations = it;
  if (good_samples == 0)
    return fail(PoseMeasurement::Status::Degenerate, "degenerate geometry: every sample was collinear");
  if (best_count < o.min_inliers)
    return fail(PoseMeasurement::Status::TooFewInliers,
                "too few RANSAC inliers (" + std::to_string(std::max(best_count, 0)) + " of " + std::to_string(n) +
                    " < " + std::to_string(o.min_inliers) + ")");
  // Refit on all inliers, re-select, refit.
  std::vector<char> mask(n, 0);
  count_inliers(best, a, b, thr2, &mask, nullptr);
  Pose T = best;
  std::vector<Vec3> ia, ib;
  std::vector<double> isig, w;
  for (int round = 0; round < o.refit_rounds; ++round) {
    ia.clear(), ib.clear(), isig.clear(), w.clear();
    for (int i = 0; i < n; ++i)
      if (mask[i]) ia.push_back(a[i]), ib.push_back(b[i]), isig.push_back(sig[i]), w.push_back(1.0 / (sig[i] * sig[i]));
    const AbsoluteOrientationResult fit = estimate_absolute_orientation(ib, ia, o.refit, w);
    if (!fit.ok) break;  // keep the previous (sample or earlier refit) hypothesis
    const Pose refit = to_pose(fit.transform);
    std::vector<char> new_mask(n, 0);
    const int count = count_inliers(refit, a, b, thr2, &new_mask, nullptr);
    if (count < o.min_inliers) break;
    T = refit;
    mask.swap(new_mask);
  }
  ia.clear(), ib.clear(), isig.clear();
  double sq = 0;
  for (int i = 0; i < n; ++i)
    if (mask[i]) {
      ia.push_back(a[i]), ib.push_back(b[i]), isig.push_back(sig[i]);
      out.inlier[origin[i]] = 1;
      sq += (a[i] - T * b[i]).squaredNorm();
    }
  m.inliers = static_cast<int>(ia.size());
  if (m.inliers < o.min_inliers)
    return fail(PoseMeasurement::Status::TooFewInliers, "too few RANSAC inliers after refit (" +
                                                            std::to_string(m.inliers) + ")");
  if (points_collinear(ib, 1e-3))
    return fail(PoseMeasurement::Status::Degenerate, "degenerate geometry: the inliers are collinear");
  const std::optional<Mat6> cov = rigid_fit_covariance(T, ia, ib, isig, true);
  if (!cov || !T.p.allFinite() || !T.q.coeffs().allFinite())
    return fail(PoseMeasurement::Status::Degenerate, "degenerate geometry: motion covariance is singular");
  out.T_ref_cur = T;
  out.rmse_m = std::sqrt(sq / m.inliers);
  m.q = T.q;
  m.p = T.p;
  m.cov = *cov;
  m.status = PoseMeasurement::Status::Ok;
  m.reason.clear();
  return out;
}

}  // namespace vinav
