// RPE as evaluate_rpe.py --fixed_delta: its pairing on the estimate, nearest groundtruth within 2× median spacing,
// Err = (E_j⁻¹E_i)⁻¹·(G_j⁻¹G_i).
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "vinav/eval/metrics/metrics.h"
#include "vinav/sensors/field_check.h"

namespace vinav {

const char* to_string(DeltaUnit unit) { return unit == DeltaUnit::Frames ? "f" : "s"; }

std::optional<DeltaUnit> parse_delta_unit(std::string_view text) {
  if (text == "f" || text == "frames") return DeltaUnit::Frames;
  if (text == "s" || text == "seconds") return DeltaUnit::Seconds;
  return std::nullopt;
}

bool RpeOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("delta", delta, Bounds::positive())
      .rule("delta", unit != DeltaUnit::Frames || delta == std::floor(delta), "in frames must be an integer")
      .number("offset_s", offset_s, Bounds::any())
      .number("scale", scale, Bounds::positive())
      .ok();
}

int find_closest_index(const std::vector<double>& L, double t) {
  // Literal transcription of the scripts' bisection (it is not always the true nearest on ties).
  size_t beginning = 0, end = L.size();
  double difference = std::abs(L[0] - t);
  size_t best = 0;
  while (beginning < end) {
    const size_t middle = (end + beginning) / 2;
    if (std::abs(L[middle] - t) < difference) {
      difference = std::abs(L[middle] - t);
      best = middle;
    }
    if (t == L[middle]) return static_cast<int>(middle);
    if (L[middle] > t)
      end = middle;
    else
      beginning = middle + 1;
  }
  return static_cast<int>(best);
}

namespace {

struct Rigid {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};
Rigid to_rigid(const StampedPose& p) { return Rigid{p.q.normalized().toRotationMatrix(), p.p}; }
/// a⁻¹·b
Rigid ominus(const Rigid& a, const Rigid& b) { return Rigid{a.R.transpose() * b.R, a.R.transpose() * (b.t - a.t)}; }

void check_sorted(const TumTrajectory& t, const char* which) {
  if (t.poses.size() != t.stamps_s.size())
    throw std::invalid_argument(std::string(which) + " trajectory: poses and stamps_s differ in length");
  if (t.poses.empty()) throw std::invalid_argument(std::string("RPE: the ") + which + " trajectory is empty");
  for (size_t k = 1; k < t.stamps_s.size(); ++k)
    if (!(t.stamps_s[k] > t.stamps_s[k - 1]))
      throw std::invalid_argument(std::string("RPE: the ") + which + " stamps must be strictly increasing (index " +
                                  std::to_string(k) + ")");
}

}  // namespace

RpeResult compute_rpe(const TumTrajectory& gt, const TumTrajectory& est, const RpeOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("RPE options: " + why);
  check_sorted(gt, "groundtruth");
  check_sorted(est, "estimate");
  const std::vector<double>& sg = gt.stamps_s;
  const std::vector<double>& se = est.stamps_s;
  const int N = static_cast<int>(se.size());
  RpeResult r;
  r.options = options;
  r.gt_poses = static_cast<int>(sg.size());
  r.est_poses = N;

  // The script's overlap check: mutual nearest stamps; it only fails with fewer than 2.
  std::set<double> overlap;
  for (double t : se) {
    const double t_gt = sg[find_closest_index(sg, t + options.offset_s)];
    overlap.insert(se[find_closest_index(se, t_gt - options.offset_s)]);
  }
  if (overlap.size() < 2)
    throw std::invalid_argument("RPE: the estimate and groundtruth stamps overlap in fewer than 2 stamps");

  std::vector<double> index_est(N);
  for (int i = 0; i < N; ++i) index_est[i] = options.unit == DeltaUnit::Frames ? static_cast<double>(i) : se[i];
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < N; ++i) {
    const int j = find_closest_index(index_est, index_est[i] + options.delta);
    if (j != N - 1) pairs.emplace_back(i, j);  // the script's test: the last pose never ends a pair
  }
  r.candidate_pairs = static_cast<int>(pairs.size());

  if (sg.size() < 2) throw std::invalid_argument("RPE: the groundtruth needs at least 2 poses");
  std::vector<double> gaps(sg.size() - 1);
  for (size_t k = 1; k < sg.size(); ++k) gaps[k - 1] = sg[k] - sg[k - 1];
  std::sort(gaps.begin(), gaps.end());
  const size_t h = gaps.size() / 2;
  const double median_gap = gaps.size() % 2 ? gaps[h] : (gaps[h - 1] + gaps[h]) / 2.0;
  r.gt_max_difference_s = 2.0 * median_gap;

  for (const auto& [i, j] : pairs) {
    const double s0 = se[i] + options.offset_s, s1 = se[j] + options.offset_s;
    const int g0 = find_closest_index(sg, s0);
    const int g1 = find_closest_index(sg, s1);
    if (std::abs(sg[g0] - s0) > r.gt_max_difference_s || std::abs(sg[g1] - s1) > r.gt_max_difference_s) continue;
    Rigid A = ominus(to_rigid(est.poses[j]), to_rigid(est.poses[i]));
    A.t *= options.scale;
    const Rigid B = ominus(to_rigid(gt.poses[g1]), to_rigid(gt.poses[g0]));
    const Rigid err = ominus(A, B);
    const double c = std::clamp((err.R.trace() - 1.0) / 2.0, -1.0, 1.0);
    r.pairs_est.emplace_back(i, j);
    r.trans_errors.push_back(err.t.norm());
    r.rot_errors_rad.push_back(std::acos(c));
  }
  if (r.pairs_est.empty())
    throw std::invalid_argument("RPE: no pose pair with groundtruth within " + std::to_string(r.gt_max_difference_s) +
                                " s of both ends (delta " + std::to_string(options.delta) + " " +
                                to_string(options.unit) + ", " + std::to_string(r.candidate_pairs) + " candidates)");
  r.trans = compute_stats(r.trans_errors);
  const ErrorStats rot_rad = compute_stats(r.rot_errors_rad);
  constexpr double kDeg = 180.0 / M_PI;
  r.rot_deg = rot_rad;
  r.rot_deg.rmse *= kDeg;
  r.rot_deg.mean *= kDeg;
  r.rot_deg.median *= kDeg;
  r.rot_deg.std *= kDeg;
  r.rot_deg.min *= kDeg;
  r.rot_deg.max *= kDeg;
  r.rot_median_as_printed_by_script = rot_rad.median;
  return r;
}

RpeResult compute_rpe(const TumTrajectory& gt, const TumTrajectory& est, double delta, DeltaUnit unit) {
  RpeOptions o;
  o.delta = delta;
  o.unit = unit;
  return compute_rpe(gt, est, o);
}

RpeResult compute_rpe(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est, double delta,
                      DeltaUnit unit) {
  return compute_rpe(make_tum_trajectory(gt), make_tum_trajectory(est), delta, unit);
}

}  // namespace vinav
