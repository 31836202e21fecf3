// Monte-Carlo NEES bookkeeping shared by the consistency programs (graph_nees_accuracy, fusion_nees_accuracy):
// per-epoch sums over runs of the 15-D and 6-D pose NEES, the 3-D block NEES, and the average-NEES band summary
// they print and assert.
#pragma once

#include <cstdio>
#include <vector>

#include "vinav/estimation/nees.h"

namespace vinav::test {

struct NeesSums {
  std::vector<double> full, pose;     ///< per epoch (or keyframe), summed over runs
  double block[5] = {0, 0, 0, 0, 0};  ///< p, v, θ, b_g, b_a: 3-D NEES of each block, summed over runs and epochs
  int block_n = 0;

  /// Sizes the per-epoch sums on the first run.
  void start(size_t epochs) {
    if (full.empty()) full.assign(epochs, 0.0), pose.assign(epochs, 0.0);
  }
  /// Adds one epoch's error and covariance; with_blocks false leaves the 3-D block sums alone (e.g. a start epoch).
  void add(size_t epoch, const Vec15& err, const Mat15& P, bool with_blocks = true) {
    full[epoch] += nees(err, P);
    pose[epoch] += nees(err, P, pose_error_indices());
    if (!with_blocks) return;
    for (int b = 0; b < 5; ++b) block[b] += nees(err, P, {3 * b, 3 * b + 1, 3 * b + 2});
    ++block_n;
  }
  double block_mean(int b) const { return block_n ? block[b] / block_n : 0.0; }
};

/// The average NEES over `runs` per epoch against the 95 % band of the mean of `runs` χ²(dof), over the epochs
/// from `first` on.
struct NeesBandSummary {
  Chi2Band band;
  double mean = 0, inside = 0;  ///< mean of the averages; fraction of epochs whose average is inside the band
  int epochs = 0;
};
inline NeesBandSummary summarise_nees(const std::vector<double>& sums, int runs, int dof, size_t first = 0) {
  NeesBandSummary s;
  s.band = chi2_band_of_mean(dof, runs);
  int inside = 0;
  for (size_t e = first; e < sums.size(); ++e) {
    const double a = sums[e] / runs;
    inside += s.band.contains(a);
    s.mean += a;
    ++s.epochs;
  }
  if (s.epochs > 0) s.mean /= s.epochs, s.inside = static_cast<double>(inside) / s.epochs;
  return s;
}

/// "p 3.14 v 3.27 θ 3.08 b_g 4.27 b_a 100.71": the 3-D block means, printed after a label.
inline void print_block_nees(const NeesSums& s) {
  std::printf("p %.2f v %.2f θ %.2f b_g %.2f b_a %.2f", s.block_mean(0), s.block_mean(1), s.block_mean(2),
              s.block_mean(3), s.block_mean(4));
}

}  // namespace vinav::test
