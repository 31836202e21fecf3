// ATE as evaluate_ate.py: associate (associate.py), align positions (Horn/Umeyama), per-pair error statistics.
#include <cmath>
#include <stdexcept>

#include "vinav/eval/metrics/metrics.h"
#include "vinav/sensors/association.h"
#include "vinav/sensors/field_check.h"

namespace vinav {

bool AteOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("max_difference_s", max_difference_s, Bounds::positive())
      .number("offset_s", offset_s, Bounds::any())
      .number("scale", scale, Bounds::positive())
      .ok();
}

namespace {
void check_trajectory(const TumTrajectory& t, const char* which) {
  if (t.poses.size() != t.stamps_s.size())
    throw std::invalid_argument(std::string(which) + " trajectory: poses and stamps_s differ in length");
}
}  // namespace

AteResult compute_ate(const TumTrajectory& gt, const TumTrajectory& est, const AteOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ATE options: " + why);
  check_trajectory(gt, "groundtruth");
  check_trajectory(est, "estimate");
  AteResult r;
  r.options = options;
  r.gt_poses = static_cast<int>(gt.poses.size());
  r.est_poses = static_cast<int>(est.poses.size());
  r.matches = associate_stamps(gt.stamps_s, est.stamps_s, options.offset_s, options.max_difference_s);
  const int n = static_cast<int>(r.matches.size());
  if (n == 0)
    throw std::invalid_argument("ATE: no estimate stamp lies within " + std::to_string(options.max_difference_s) +
                                " s of a groundtruth stamp (offset " + std::to_string(options.offset_s) +
                                " s); wrong files or a time offset?");
  Eigen::Matrix3Xd model(3, n), data(3, n);
  for (int k = 0; k < n; ++k) {
    data.col(k) = gt.poses[r.matches[k].first].p;
    model.col(k) = est.poses[r.matches[k].second].p * options.scale;
  }
  try {
    r.alignment = align_points(model, data, options.align);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("ATE over " + std::to_string(n) + " associated pairs: " + e.what());
  }
  r.errors.resize(n);
  for (int k = 0; k < n; ++k)
    r.errors[k] = (r.alignment.scale * (r.alignment.R * model.col(k)) + r.alignment.t - data.col(k)).norm();
  r.trans = compute_stats(r.errors);
  return r;
}

AteResult compute_ate(const TumTrajectory& gt, const TumTrajectory& est, AlignMode align, double max_difference_s) {
  AteOptions o;
  o.align = align;
  o.max_difference_s = max_difference_s;
  return compute_ate(gt, est, o);
}

AteResult compute_ate(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est, AlignMode align,
                      double max_difference_s) {
  return compute_ate(make_tum_trajectory(gt), make_tum_trajectory(est), align, max_difference_s);
}

}  // namespace vinav
