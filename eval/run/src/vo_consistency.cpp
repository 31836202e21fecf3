// NEES of VO absolute poses and relative motions against groundtruth.
#include "vinav/eval/run/vo_consistency.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "vinav/estimation/nees.h"
#include "vinav/sensors/interpolation.h"

namespace vinav {

NeesStats nees_stats(std::vector<double> nees, int dof) {
  NeesStats s;
  s.samples = static_cast<int>(nees.size());
  if (nees.empty()) return s;
  const Chi2Band band = chi2_band_of_mean(dof);
  for (double v : nees) {
    s.mean += v;
    s.inside_band += band.contains(v) ? 1 : 0;
    s.above_band += v > band.hi ? 1 : 0;
  }
  s.mean /= s.samples;
  s.inside_band /= s.samples;
  s.above_band /= s.samples;
  std::nth_element(nees.begin(), nees.begin() + nees.size() / 2, nees.end());
  s.median = nees[nees.size() / 2];
  return s;
}

namespace {

double nees_of(const Vec6& e, const Mat6& cov) {
  const Eigen::LDLT<Mat6> ldlt(cov);
  if (ldlt.info() != Eigen::Success) return NAN;
  return e.dot(ldlt.solve(e));
}

struct GoodFrame {
  Timestamp t;
  Pose T_w_c, T_true;  // T_true in the VO world
  ChainLink link;
};

}  // namespace

VoConsistency vo_consistency(const std::vector<VoFrameResult>& frames, const std::vector<StampedPose>& gt,
                             double delta_s, double scale, double max_gap_s, bool keyframes_exact,
                             std::vector<RelativeNeesSample>* relative_samples, double keyframe_shared_fraction) {
  const Timestamp max_gap = static_cast<Timestamp>(max_gap_s * 1e9);
  KeyframeChain chain(keyframe_shared_fraction);
  std::vector<GoodFrame> good;
  auto absolute_cov = [&](const ChainLink& l) {
    if (!keyframes_exact || l.keyframe < 0) return chain.absolute_covariance(l);
    return compose_covariance(chain.keyframe_pose(l.keyframe), Mat6::Zero(), l.T_kf_c, l.cov_kf_c);
  };
  std::optional<Pose> T_gt0_inv;
  for (const VoFrameResult& f : frames) {
    if (!f.ok()) continue;
    ChainLink link = f.link;
    if (link.keyframe >= 0) link.cov_kf_c *= scale;
    const Pose T_w_c(f.absolute.q, f.absolute.p);
    chain.add(link, T_w_c, f.link.keyframe < 0 ? f.link.cov_kf_c : Mat6::Zero());
    const auto g = interpolate_pose(gt, f.t, max_gap);
    if (!g) continue;
    if (!T_gt0_inv) {
      // The VO world's origin is the first good frame; without truth there, no absolute NEES at all.
      if (f.link.keyframe >= 0) continue;
      T_gt0_inv = to_pose(*g).inverse();
    }
    good.push_back(GoodFrame{f.t, T_w_c, *T_gt0_inv * to_pose(*g), link});
  }
  std::vector<double> abs_nees, rel_nees;
  const Timestamp delta = static_cast<Timestamp>(delta_s * 1e9);
  for (size_t i = 0; i < good.size(); ++i) {
    const GoodFrame& a = good[i];
    if (a.link.keyframe >= 0) {  // the origin itself is exact by definition
      const double n = nees_of(a.T_w_c.boxminus(a.T_true), absolute_cov(a.link));
      if (std::isfinite(n)) abs_nees.push_back(n);
    }
    auto j = std::lower_bound(good.begin() + static_cast<long>(i) + 1, good.end(), a.t + delta,
                              [](const GoodFrame& g, Timestamp t) { return g.t < t; });
    if (j == good.end() || j->t - a.t > 2 * delta) continue;
    const Pose est = a.T_w_c.inverse() * j->T_w_c, truth = a.T_true.inverse() * j->T_true;
    Mat6 cov = chain.relative_covariance(a.link, j->link);
    if (keyframes_exact) {
      Mat6 A = Mat6::Identity();
      A.topLeftCorner<3, 3>() = a.T_w_c.q.toRotationMatrix().transpose();
      cov = A * absolute_cov(j->link) * A.transpose();
    }
    const Vec6 e = est.boxminus(truth);
    const double n = nees_of(e, cov);
    if (!std::isfinite(n)) continue;
    rel_nees.push_back(n);
    if (relative_samples)
      relative_samples->push_back({a.t, j->t, e, cov, n, a.link.keyframe, j->link.keyframe, truth});
  }
  return VoConsistency{nees_stats(abs_nees), nees_stats(rel_nees)};
}

}  // namespace vinav
