// JSON and plain-text tables of ATE / RPE results.
#include <fmt/format.h>

#include "vinav/eval/metrics/metrics.h"

namespace vinav {

nlohmann::json to_json(const ErrorStats& s) {
  return {{"pairs", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

nlohmann::json to_json(const AteResult& r) {
  nlohmann::json R = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) R.push_back({r.alignment.R(i, 0), r.alignment.R(i, 1), r.alignment.R(i, 2)});
  return {{"align", to_string(r.options.align)},
          {"max_difference_s", r.options.max_difference_s},
          {"offset_s", r.options.offset_s},
          {"scale", r.options.scale},
          {"gt_poses", r.gt_poses},
          {"est_poses", r.est_poses},
          {"compared_pose_pairs", r.pairs()},
          {"trans_m", to_json(r.trans)},
          {"alignment", {{"R", R}, {"t", {r.alignment.t.x(), r.alignment.t.y(), r.alignment.t.z()}},
                         {"scale", r.alignment.scale}}}};
}

nlohmann::json to_json(const RpeResult& r) {
  return {{"delta", r.options.delta},
          {"delta_unit", to_string(r.options.unit)},
          {"offset_s", r.options.offset_s},
          {"scale", r.options.scale},
          {"gt_poses", r.gt_poses},
          {"est_poses", r.est_poses},
          {"candidate_pairs", r.candidate_pairs},
          {"gt_max_difference_s", r.gt_max_difference_s},
          {"compared_pose_pairs", r.pairs()},
          {"trans_m", to_json(r.trans)},
          {"rot_deg", to_json(r.rot_deg)},
          {"rot_median_as_printed_by_evaluate_rpe_rad", r.rot_median_as_printed_by_script}};
}

namespace {
std::string header() {
  return fmt::format("{:<26} {:>6} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "metric", "pairs", "rmse", "mean",
                     "median", "std", "min", "max");
}
std::string row(const std::string& name, const ErrorStats& s) {
  return fmt::format("{:<26} {:>6} {:>10.6f} {:>10.6f} {:>10.6f} {:>10.6f} {:>10.6f} {:>10.6f}\n", name, s.count,
                     s.rmse, s.mean, s.median, s.std, s.min, s.max);
}
std::string delta_text(const RpeOptions& o) {
  return fmt::format("{:g} {}", o.delta, o.unit == DeltaUnit::Frames ? "frame" : "s");
}
}  // namespace

std::string format_table(const AteResult& r) {
  std::string s = fmt::format(
      "ATE: {} of {} estimate poses associated with {} groundtruth poses (|dt| < {:g} s, offset {:g} s), "
      "alignment {}{}\n",
      r.pairs(), r.est_poses, r.gt_poses, r.options.max_difference_s, r.options.offset_s, to_string(r.options.align),
      r.options.align == AlignMode::Sim3 ? fmt::format(" (scale {:.6f})", r.alignment.scale) : std::string());
  return s + header() + row("ATE trans (m)", r.trans);
}

std::string format_table(const RpeResult& r) {
  std::string s = fmt::format(
      "RPE (evaluate_rpe.py --fixed_delta): delta {}, {} of {} estimate pairs kept (groundtruth within {:.9f} s)\n",
      delta_text(r.options), r.pairs(), r.candidate_pairs, r.gt_max_difference_s);
  return s + header() + row("RPE " + delta_text(r.options) + " trans (m)", r.trans) +
         row("RPE " + delta_text(r.options) + " rot (deg)", r.rot_deg) +
         fmt::format("(evaluate_rpe.py prints the rotational median unconverted, in radians: {:.6f})\n",
                     r.rot_median_as_printed_by_script);
}

}  // namespace vinav
