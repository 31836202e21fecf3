// The run folder's state-and-covariance tables: filter_covariance.csv (the forward filter's posterior at each
// measurement epoch) and batch_covariance.csv (the Ceres batch's solution and marginal covariance at each keyframe),
// what `vinav compare` needs for the filter's NEES against the batch.
//
// Columns: `t` (IMU clock, s, 9 decimals), `px,py,pz,qx,qy,qz,qw` (T_w_b), `vx,vy,vz`, `bgx,bgy,bgz`, `bax,bay,baz`,
// then the upper triangle of the 15 × 15 covariance row by row, `c_i_j` for 0 ≤ i ≤ j < 15, of the vinav error state
// [δp, δv, φ, δb_g, δb_a] (R = R̂·Exp(φ); DESIGN.md "Perturbations").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vinav/estimation/sins.h"

namespace vinav {

struct StateWithCovariance {
  NavState x;
  Mat15 P = Mat15::Zero();
};

/// Writes the table atomically, with `# ` comment lines first (one per entry of comments).
void write_state_covariance_csv(const std::filesystem::path& path, const std::vector<StateWithCovariance>& rows,
                                const std::vector<std::string>& comments);
/// Throws InputError naming file, line and column for a missing file, a wrong header, a non-numeric or non-finite
/// cell, a quaternion whose norm is not 1 ± 1e-3, stamps not strictly increasing, or a covariance whose diagonal is
/// negative.
std::vector<StateWithCovariance> read_state_covariance_csv(const std::filesystem::path& path);

}  // namespace vinav
