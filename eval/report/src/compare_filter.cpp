// The filter against the smoothers of its run folder: differences over time and NEES (see compare_filter.h).
#include "vinav/eval/report/compare_filter.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "vinav/estimation/nees.h"
#include "vinav/eval/run/state_covariance_csv.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

namespace {

constexpr double kDeg = 180.0 / M_PI;
constexpr Timestamp kStampTolerance = 1'000'000;  // 1 ms: the same epoch or IMU sample in both files

// Index pairs (a, b) of the stamps that agree within the tolerance; both sequences sorted.
template <class A, class B, class StampA, class StampB>
std::vector<std::pair<size_t, size_t>> same_stamps(const A& a, const B& b, StampA ta, StampB tb) {
  std::vector<std::pair<size_t, size_t>> out;
  size_t j = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    while (j < b.size() && tb(b[j]) < ta(a[i]) - kStampTolerance) ++j;
    if (j < b.size() && std::llabs(tb(b[j]) - ta(a[i])) <= kStampTolerance) out.emplace_back(i, j++);
  }
  return out;
}

FilterDifference difference(const std::vector<StampedPose>& filter, const std::filesystem::path& smoother,
                            Timestamp t0) {
  FilterDifference d;
  d.smoother = smoother.filename().string();
  const std::vector<StampedPose> s = read_tum_trajectory(smoother).poses;
  const auto pairs = same_stamps(filter, s, [](const StampedPose& p) { return p.t; },
                                 [](const StampedPose& p) { return p.t; });
  double sp = 0, sa = 0;
  for (const auto& [i, j] : pairs) {
    const double dp = (filter[i].p - s[j].p).norm(), da = kDeg * rotation_angle(filter[i].q, s[j].q);
    d.series.emplace_back((filter[i].t - t0) * 1e-9, dp, da);
    sp += dp * dp, sa += da * da;
    d.pos_max = std::max(d.pos_max, dp), d.att_max_deg = std::max(d.att_max_deg, da);
  }
  d.samples = static_cast<int>(pairs.size());
  if (d.samples > 0) d.pos_rmse = std::sqrt(sp / d.samples), d.att_rmse_deg = std::sqrt(sa / d.samples);
  return d;
}

// e and C seen from the filter: z = L⁻¹e with P_f = LLᵀ, decomposed along the eigenvectors v_k of W = L⁻¹ C L⁻ᵀ
// (ascending shares λ_k: C's part of the filter's variance in that direction), and each direction L·v_k in the
// state's coordinates scaled by the filter's σ per component (to name the component that dominates it).
struct Whitened {
  bool ok = false;  ///< P_f positive definite
  Eigen::VectorXd share, comp;
  Eigen::MatrixXd dir;
};
Whitened whiten(const Eigen::MatrixXd& Pf, const Eigen::MatrixXd& C, const Eigen::VectorXd& e) {
  Whitened w;
  const Eigen::LLT<Eigen::MatrixXd> L(Pf);
  if (L.info() != Eigen::Success) return w;
  const Eigen::MatrixXd Li = L.matrixL().solve(Eigen::MatrixXd::Identity(Pf.rows(), Pf.cols()));
  const Eigen::MatrixXd W = Li * C * Li.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (W + W.transpose()));
  w.ok = true;
  w.share = es.eigenvalues();
  w.comp = es.eigenvectors().transpose() * (Li * e);
  w.dir = Pf.diagonal().cwiseSqrt().cwiseInverse().asDiagonal() * (Eigen::MatrixXd(L.matrixL()) * es.eigenvectors());
  return w;
}

const char* const kComponentNames[15] = {"dp_x",    "dp_y",    "dp_z",    "dv_x",    "dv_y",
                                         "dv_z",    "dtheta_x", "dtheta_y", "dtheta_z", "dbg_x",
                                         "dbg_y",   "dbg_z",   "dba_x",   "dba_y",   "dba_z"};

// Accumulates one block's informed-subspace NEES over the epochs.
struct SubspaceSum {
  double nees = 0;
  int epochs = 0, dof = 0, inside = 0;
  std::vector<int> dropped = std::vector<int>(15, 0);  // by state component
  void add(const Whitened& w, const std::vector<int>& idx, double min_fraction) {
    double sum = 0;
    int d = 0;
    for (int k = 0; k < w.share.size(); ++k) {
      if (w.share[k] >= min_fraction) {
        sum += w.comp[k] * w.comp[k] / w.share[k], ++d;
        continue;
      }
      Eigen::Index top = 0;
      w.dir.col(k).cwiseAbs().maxCoeff(&top);
      ++dropped[idx[top]];
    }
    if (d == 0) return;
    nees += sum, dof += d, ++epochs;
    inside += chi2_band_of_mean(d).contains(sum);
  }
  SubspaceNees result(const std::string& name, int block_dof) const {
    SubspaceNees s;
    s.name = name;
    s.dof = block_dof;
    s.epochs = epochs;
    s.dof_kept = dof;
    if (dof > 0) {
      const Chi2Band band = chi2_band_of_mean(1, dof);  // χ²(Σd) / Σd
      s.per_dof = nees / dof, s.per_dof_lo = band.lo, s.per_dof_hi = band.hi;
      s.inside = static_cast<double>(inside) / epochs;
    }
    for (int i = 0; i < 15; ++i)
      if (dropped[i] > 0) s.dropped.emplace_back(kComponentNames[i], dropped[i]);
    return s;
  }
};

}  // namespace

std::vector<FilterDifference> filter_differences(const std::filesystem::path& run, std::int64_t t0) {
  std::vector<FilterDifference> out;
  if (!std::filesystem::exists(run / "fused.tum")) return out;
  const std::vector<StampedPose> filter = read_tum_trajectory(run / "fused.tum").poses;
  for (const char* f : {"batch.tum", "window_lag.tum"})
    if (std::filesystem::exists(run / f)) out.push_back(difference(filter, run / f, t0));
  return out;
}

FilterNees filter_nees_against_batch(const std::filesystem::path& run, std::int64_t t0, double min_fraction) {
  FilterNees r;
  r.min_fraction = min_fraction;
  for (const char* f : {"filter_covariance.csv", "batch_covariance.csv"})
    if (!std::filesystem::exists(run / f)) {
      r.note = std::string("no ") + f + " in the folder (vinav run --smoother batch writes it)";
      return r;
    }
  r.batch_table = std::filesystem::exists(run / "batch_filter_data_covariance.csv") ? "batch_filter_data_covariance.csv"
                                                                                  : "batch_covariance.csv";
  const auto filter = read_state_covariance_csv(run / "filter_covariance.csv");
  const auto batch = read_state_covariance_csv(run / r.batch_table);
  const auto pairs = same_stamps(filter, batch, [](const StateWithCovariance& s) { return s.x.t; },
                                 [](const StateWithCovariance& s) { return s.x.t; });
  r.matched = static_cast<int>(pairs.size());
  struct Spec {
    const char* name;
    std::vector<int> idx;
  };
  const std::vector<Spec> specs = {{"pose [dp, dtheta]", pose_error_indices()},
                                   {"position dp", {kDp, kDp + 1, kDp + 2}},
                                   {"attitude dtheta", {kPhi, kPhi + 1, kPhi + 2}},
                                   {"full state (15)", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14}}};
  std::vector<std::vector<double>> values(specs.size());
  std::vector<int> left_out(specs.size(), 0);
  std::vector<SubspaceSum> subspace(specs.size());
  for (const auto& [i, j] : pairs) {
    const Vec15 e = filter[i].x.boxminus(batch[j].x);
    const Mat15 C = filter[i].P - batch[j].P;
    for (size_t s = 0; s < specs.size(); ++s) {
      const std::vector<int>& idx = specs[s].idx;
      const Whitened w = whiten(filter[i].P(idx, idx), C(idx, idx), e(idx));
      if (w.ok) subspace[s].add(w, idx, min_fraction);
      if (!w.ok || w.share[0] < min_fraction) {
        ++left_out[s];
        continue;
      }
      values[s].push_back(nees(e, C, idx));
      if (s == 0) r.pose_series.emplace_back((filter[i].x.t - t0) * 1e-9, values[0].back());
    }
  }
  r.used = static_cast<int>(values[0].size());
  for (size_t s = 0; s < specs.size(); ++s)
    r.subspace.push_back(subspace[s].result(specs[s].name, static_cast<int>(specs[s].idx.size())));
  if (r.matched == 0) {
    r.note = "no filter epoch has a batch keyframe at its stamp";
    return r;
  }
  if (left_out[0] > 0)
    r.note = fmt::format("{} of {} epochs left out of the pose NEES: P_f − P_s holds less than {:.0f} % of the "
                         "filter's variance in some direction there (the later data hardly moved the estimate, e.g. "
                         "the last epoch)",
                         left_out[0], r.matched, 100 * min_fraction);
  if (r.used == 0 && r.subspace[0].epochs == 0) return r;
  r.available = true;
  for (size_t s = 0; s < specs.size(); ++s)
    r.blocks.push_back(nees_block(specs[s].name, static_cast<int>(specs[s].idx.size()), values[s]));
  return r;
}

NeesBlock nees_block(const std::string& name, int dof, const std::vector<double>& values) {
  NeesBlock b;
  b.name = name;
  b.dof = dof;
  b.used = static_cast<int>(values.size());
  const Chi2Band one = chi2_band_of_mean(b.dof);
  b.lo = one.lo, b.hi = one.hi;
  if (b.used == 0) return b;
  const Chi2Band mean = chi2_band_of_mean(b.dof, b.used);
  b.mean_lo = mean.lo, b.mean_hi = mean.hi;
  int inside = 0;
  for (double v : values) b.mean += v, inside += one.contains(v);
  b.mean /= b.used;
  b.inside = static_cast<double>(inside) / b.used;
  return b;
}

std::string robust_data_note(const nlohmann::json& s) {
  if (!s.contains("fusion") || !s["fusion"].contains("counts")) return "";
  const nlohmann::json& c = s["fusion"]["counts"];
  const int rejected = c.value("rejected", 0), weighted = c.value("huber_weighted", 0), epochs = c.value("epochs", 0);
  double graph_p = -1;  // unknown (a folder written before the graph recorded it)
  if (s["fusion"].contains("graph")) graph_p = s["fusion"]["graph"].value("huber_probability", -1.0);
  if (rejected + weighted == 0 && graph_p <= 0) return "";
  const std::string graph = graph_p > 0   ? fmt::format("by its own Huber loss on its residuals (p = {:g})", graph_p)
                            : graph_p == 0 ? std::string("as they are (no robust loss)")
                                           : std::string("by its own robust loss, if any");
  return fmt::format(
      "The filter rejected {} and down-weighted {} of its {} epochs (by its NIS); the batch weighed the same "
      "measurements {}. P_f − P_s holds for the same data in both: where they weighed a measurement differently, the "
      "NEES mixes that disagreement with the filter's consistency",
      rejected, weighted, epochs, graph);
}

}  // namespace vinav
