// The estimators' NEES against the ground truth, the reference put in their world by the gauge (see
// compare_truth_nees.h).
#include "vinav/eval/report/compare_truth_nees.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "vinav/estimation/nees.h"
#include "vinav/eval/run/state_covariance_csv.h"
#include "vinav/sensors/enum_names.h"
#include "vinav/sensors/interpolation.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

namespace {

// The reference is interpolated between its neighbours, never across a longer gap (EuRoC's state_20hz is 50 ms).
constexpr Timestamp kMaxReferenceGap = 100'000'000;

struct Table {
  const char* file;
  const char* estimator;
};
constexpr Table kTables[] = {
    {"filter_covariance.csv", "filter (posterior after each epoch)"},
    {"batch_covariance.csv", "batch (keyframes)"},
    {"batch_filter_data_covariance.csv", "batch over the filter's data (keyframes)"},
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The world-frame yaw of a rotation (Z of its Z-Y-X angles): the one rotation the gauge may take away.
double yaw_of(const Quat& q) {
  const Mat3 R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

// The gauge that takes the reference into the estimator's world: x_est = Rz(yaw)·x_ref + p.
struct Gauge {
  Quat q = Quat::Identity();
  Vec3 p = Vec3::Zero();
  Pose apply(const StampedPose& ref) const { return Pose(q * ref.q, q * ref.p + p); }
};

// Rows at or before the gauge's epoch (within 1 ms: the batch's start keyframe) are held by the start prior: left out.
constexpr Timestamp kSameEpoch = 1'000'000;

EstimatorTruthNees one_table(const std::vector<StateWithCovariance>& rows, const TruthReference& ref, const Gauge& g,
                             std::optional<Timestamp> t_gauge, Timestamp t0) {
  EstimatorTruthNees out;
  out.rows = static_cast<int>(rows.size());
  size_t first = 0;
  if (t_gauge)
    while (first < rows.size() && rows[first].x.t <= *t_gauge + kSameEpoch) ++first, ++out.gauge_rows;
  const std::vector<int> pose = pose_error_indices(), position = {kDp, kDp + 1, kDp + 2},
                         attitude = {kPhi, kPhi + 1, kPhi + 2};
  std::vector<double> v_pose, v_pos, v_att;
  for (size_t k = first; k < rows.size(); ++k) {
    const auto r = interpolate_pose(ref.poses, rows[k].x.t, kMaxReferenceGap);
    if (!r) {
      ++out.outside;
      continue;
    }
    NavState truth = rows[k].x;  // velocity and biases as estimated: only the pose blocks are read
    const Pose T = g.apply(*r);
    truth.p = T.p;
    truth.q = T.q;
    const Vec15 e = truth.boxminus(rows[k].x);
    v_pose.push_back(nees(e, rows[k].P, pose));
    v_pos.push_back(nees(e, rows[k].P, position));
    v_att.push_back(nees(e, rows[k].P, attitude));
    out.pose_series.emplace_back((rows[k].x.t - t0) * 1e-9, v_pose.back());
  }
  out.blocks = {nees_block("pose [dp, dtheta]", 6, v_pose), nees_block("position dp", 3, v_pos),
                nees_block("attitude dtheta", 3, v_att)};
  return out;
}

}  // namespace

namespace {
constexpr EnumName<TruthGauge> kGaugeNames[] = {
    {TruthGauge::Auto, "auto"}, {TruthGauge::Start, "start"}, {TruthGauge::None, "none"}};
}  // namespace

std::optional<TruthGauge> parse_truth_gauge(const std::string& s) { return enum_from_name(kGaugeNames, s); }

std::string to_string(TruthGauge g) { return enum_to_name(kGaugeNames, g); }

std::string body_frame_refusal(const TruthReference& ref) {
  if (ref.state_csv) return "";
  const std::string f = lower(ref.frame);
  if (f.find("camera") == std::string::npos && (f.find("body") != std::string::npos || f.find("imu") != std::string::npos))
    return "";
  return fmt::format(
      "the reference {} is {} and the estimators' rows are the body B (IMU): give a body-frame reference (a "
      "simulated world's groundtruth_body.tum, a state CSV such as EuRoC's state_20hz.csv)",
      ref.name, ref.frame.empty() ? std::string("of no stated frame (no '# frame:' header)")
                                  : "in frame '" + ref.frame + "' (its '# frame:' header)");
}

TruthNees nees_against_truth(const std::filesystem::path& run, const TruthReference& ref, TruthGauge gauge,
                             const nlohmann::json& summary, Timestamp t0) {
  TruthNees out;
  if (std::string why = body_frame_refusal(ref); !why.empty()) {
    out.note = why;
    return out;
  }
  std::string why_gauge;
  if (gauge == TruthGauge::Auto) {
    const bool has = summary.is_object() && summary.contains("fusion") && summary["fusion"].contains("measurements");
    const std::string m = has ? summary["fusion"]["measurements"].get<std::string>() : "";
    gauge = m == "visual odometry" ? TruthGauge::Start : TruthGauge::None;
    why_gauge = !has ? " (auto: summary.json does not say what was fused)"
                : gauge == TruthGauge::Start ? " (auto: visual odometry, the world is the run's start)"
                                             : " (auto: pose fixes, already in the world)";
  }
  out.gauge = gauge;
  out.gauge_text =
      (gauge == TruthGauge::Start
           ? std::string("the reference moved into the run's world by the yaw and position of the run's start (4-DOF "
                         "start gauge: the first pose of fused.tum, else the first row of the filter's table; the tilt "
                         "is estimated and stays an error), rows at the start's epoch left out")
           : std::string("no alignment (the reference is taken as in the estimators' world)")) +
      why_gauge;
  std::vector<std::pair<const Table*, std::vector<StateWithCovariance>>> tables;
  for (const Table& t : kTables)
    if (std::filesystem::exists(run / t.file)) tables.emplace_back(&t, read_state_covariance_csv(run / t.file));
  if (tables.empty()) {
    out.note = fmt::format("no filter_covariance.csv or batch_covariance.csv in {} (vinav run writes "
                           "filter_covariance.csv for every fused run, batch_covariance.csv with --smoother batch)",
                           run.string());
    return out;
  }
  // One gauge for the run: its start, the prior every estimator of the run shares. Its pose is the first of fused.tum
  // (the filter's trajectory from the start, a batch start's states included: the filter's own first row may then be
  // seconds later and already carry estimated errors), else the first row of the filter's table (the first of the
  // others without it) that has a reference pose.
  Gauge g;
  std::optional<Timestamp> t_gauge;
  if (gauge == TruthGauge::Start) {
    std::vector<StampedPose> starts;
    if (std::filesystem::exists(run / "fused.tum")) {
      const std::vector<StampedPose> fused = read_tum_trajectory(run / "fused.tum").poses;
      if (!fused.empty()) starts.push_back(fused.front()), out.gauge_table = "fused.tum";
    }
    if (starts.empty()) {
      for (const StateWithCovariance& r : tables.front().second) starts.push_back({r.x.t, r.x.q, r.x.p});
      out.gauge_table = tables.front().first->file;
    }
    for (const StampedPose& s0 : starts) {
      const auto r0 = interpolate_pose(ref.poses, s0.t, kMaxReferenceGap);
      if (!r0) continue;
      g.q = Quat(Eigen::AngleAxisd(yaw_of(s0.q * r0->q.conjugate()), Vec3::UnitZ()));
      g.p = s0.p - g.q * r0->p;
      t_gauge = s0.t;
      out.gauge_yaw_shift << yaw_of(g.q), g.p;
      break;
    }
    if (!t_gauge) {
      out.note = "no pose of " + out.gauge_table + " at the start has a reference pose to fix the gauge";
      return out;
    }
  }
  for (const auto& [t, rows] : tables) {
    EstimatorTruthNees e = one_table(rows, ref, g, t_gauge, t0);
    e.table = t->file;
    e.estimator = t->estimator;
    out.estimators.push_back(std::move(e));
  }
  out.available = std::any_of(out.estimators.begin(), out.estimators.end(),
                              [](const EstimatorTruthNees& e) { return e.blocks[0].used > 0; });
  if (!out.available) out.note = "no row of any covariance table has a reference pose at its stamp";
  return out;
}

}  // namespace vinav
