// GraphKeyframe planning and the shared "add one keyframe with its factors" step (see keyframe_plan.h).
#include "vinav/estimation/graph/keyframe_plan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "vinav/estimation/chi2.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/interpolation.h"

namespace vinav {

bool GraphOptions::IsValid(std::string* error) const {
  std::string unsupported;
  const bool preintegrable = ImuPreintegration::IsSupported(sins, noise(), &unsupported);
  return FieldCheck(error)
      .member("imu", imu)
      .member("sins", sins)
      .member("coupling", coupling)
      .member("solver", solver)
      .number("gyro_noise_scale", gyro_noise_scale, Bounds::positive())
      .number("accel_noise_scale", accel_noise_scale, Bounds::positive())
      .rule("sins", preintegrable, unsupported)
      .number("imu.gyro_random_walk", imu.gyro_random_walk, Bounds::positive(), "the bias factors")
      .number("imu.accel_random_walk", imu.accel_random_walk, Bounds::positive(), "the bias factors")
      .number("keyframe_period_s", keyframe_period_s, Bounds::non_negative())
      .number("min_keyframe_gap_s", min_keyframe_gap_s, Bounds::positive())
      .rule("keyframe_period_s", keyframe_period_s == 0 || keyframe_period_s >= 2 * min_keyframe_gap_s,
            "must be 0 or >= 2 min_keyframe_gap_s")
      .number("huber_probability", huber_probability, Bounds::closed_open(0, 1))
      .integer("min_absolute_measurements", min_absolute_measurements, 0)
      .number("td_sigma_s", td_sigma_s, Bounds::positive())
      .number("td_bound_s", td_bound_s, Bounds::positive())
      .integer("repreintegration_passes", repreintegration_passes, 0)
      .ok();
}

GraphOptions graph_options_for(const FusionOptions& f) {
  GraphOptions g;
  g.imu = f.filter.imu;
  g.gyro_noise_scale = f.filter.gyro_noise_scale * std::sqrt(f.filter.q_scale);
  g.accel_noise_scale = f.filter.accel_noise_scale * std::sqrt(f.filter.q_scale);
  g.sins = f.filter.sins;
  g.coupling = f.coupling;
  // The same robust model as the filter's (config `filter.robust`): no loss when the filter applies every epoch
  // as is, else Huber at the filter's probability. The filter's gross-outlier rejection has no graph counterpart.
  g.huber_probability =
      f.filter.robust.mode == RobustOptions::Mode::Off ? 0.0 : f.filter.robust.huber_probability;
  return g;
}

double GraphOptions::huber_sigma() const {
  return huber_probability > 0 ? std::sqrt(chi2_quantile(huber_probability, 6)) : 0.0;
}

namespace {

Timestamp ns(double s) { return static_cast<Timestamp>(std::llround(s * 1e9)); }

// The planned keyframe within min_gap of t, or nullptr.
PlannedKeyframe* near(std::vector<PlannedKeyframe>& kfs, Timestamp t, Timestamp gap) {
  for (auto it = kfs.rbegin(); it != kfs.rend(); ++it)
    if (std::llabs(it->t - t) < gap) return &*it;
  return nullptr;
}

// The bias-corrected body rate at keyframe k (interpolated IMU), which the time-offset factors hold constant.
Vec3 body_rate(const std::vector<ImuSample>& imu, const GraphKeyframe& k) {
  const std::optional<ImuSample> s = interpolate_imu(imu, k.t);
  if (!s) throw std::invalid_argument("graph: no IMU sample around keyframe at " + std::to_string(k.t) + " ns");
  return s->gyro - k.state().bg;
}

// The factor of an absolute measurement on keyframe k (with td as a variable when the graph estimates it).
Factor absolute_factor(const FactorGraph& graph, std::int64_t k, const BodyPoseMeasurement& m,
                       const std::vector<ImuSample>& imu, const GraphOptions& o) {
  if (!graph.estimates_time_offset()) return absolute_pose_factor(k, m.T, m.cov, o.huber_sigma());
  return absolute_pose_td_factor(k, m.T, m.cov, o.huber_sigma(), o.coupling.td_s, body_rate(imu, graph.keyframe(k)));
}

}  // namespace

KeyframePlan plan_keyframes(const std::vector<PoseMeasurement>& measurements, Timestamp t0, Timestamp t_end,
                            const GraphOptions& o, const std::vector<double>* weights) {
  if (weights && weights->size() != measurements.size())
    throw std::invalid_argument("graph: " + std::to_string(weights->size()) + " measurement weights for " +
                                std::to_string(measurements.size()) + " measurements");
  if (weights && !std::all_of(weights->begin(), weights->end(), [](double w) { return w >= 0 && w <= 1; }))
    throw std::invalid_argument("graph: measurement weights must be in [0, 1]");
  KeyframePlan plan;
  plan.keyframes.push_back({t0, {}});
  const Timestamp td = ns(o.coupling.td_s), gap = ns(o.min_keyframe_gap_s), period = ns(o.keyframe_period_s);
  std::vector<const PoseMeasurement*> sorted;
  for (const PoseMeasurement& m : measurements) sorted.push_back(&m);
  std::stable_sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->t_cur < b->t_cur; });
  for (const PoseMeasurement* m : sorted) {
    if (m->status != PoseMeasurement::Status::Ok) {
      ++plan.skipped_status;
      continue;
    }
    const Timestamp t = m->t_cur + td;
    if (t < t0 || t > t_end) {
      ++plan.skipped_outside;
      continue;
    }
    const double weight = weights ? (*weights)[static_cast<size_t>(m - measurements.data())] : 1.0;
    BodyPoseMeasurement b;
    b.t_cur = t;
    b.t_ref = m->t_ref + td;
    if (m->is_absolute()) {
      if (!o.coupling.world_is_filter_world)
        throw std::invalid_argument(
            "graph: absolute camera poses must already be in W (coupling world_is_filter_world); VO in the paper's "
            "absolute mode needs the filter's anchoring, use relative coupling for VO in the graph");
      camera_to_body_absolute(to_pose(*m), m->cov, o.coupling.T_b_c, &b.T, &b.cov);
    } else {
      camera_to_body_relative(to_pose(*m), m->cov, o.coupling.T_b_c, &b.T, &b.cov);
      if (!near(plan.keyframes, b.t_ref, gap)) {
        ++plan.skipped_outside;  // its reference frame has no keyframe
        continue;
      }
    }
    // Periodic keyframes up to this measurement, then its own (or the previous one when closer than the gap).
    if (period > 0)
      while (plan.keyframes.back().t + period <= t - std::max(gap, period / 2))
        plan.keyframes.push_back({plan.keyframes.back().t + period, {}});
    if (t - plan.keyframes.back().t >= gap) plan.keyframes.push_back({t, {}});
    if (weight == 0) {
      ++plan.weighted_out;
      continue;
    }
    b.cov /= weight;
    plan.keyframes.back().measurements.push_back(b);
    ++(b.absolute() ? plan.absolute : plan.relative);
  }
  if (period > 0)
    while (plan.keyframes.back().t + period <= t_end) plan.keyframes.push_back({plan.keyframes.back().t + period, {}});
  return plan;
}

std::string plan_degeneracy(const KeyframePlan& plan, const GraphOptions& o) {
  if (plan.keyframes.size() < 2) return "degenerate: no measurement after the start (one keyframe only)";
  if (plan.relative == 0 && plan.absolute < o.min_absolute_measurements)
    return "degenerate: " + std::to_string(plan.absolute) + " absolute pose(s) and no relative ones (need " +
           std::to_string(o.min_absolute_measurements) + "): the trajectory would be IMU dead reckoning";
  return "";
}

void add_start_keyframe(FactorGraph& graph, const KeyframePlan& plan, const std::vector<ImuSample>& imu,
                        const NavState& x0, const Mat15& P0, const GraphOptions& o) {
  if (x0.t != plan.keyframes.front().t) throw std::invalid_argument("graph: the start state is not at the plan's start");
  graph.set_gravity(Sins(o.sins).gravity(x0.p), o.estimate_gravity_direction);
  graph.set_time_offset(o.coupling.td_s, o.estimate_td, o.td_bound_s);
  const std::int64_t k = graph.add_keyframe(x0);
  graph.add_factor(gaussian_prior_factor(k, x0, P0));
  if (o.estimate_td) graph.add_factor(time_offset_prior_factor(o.coupling.td_s, o.td_sigma_s));
  for (const BodyPoseMeasurement& m : plan.keyframes.front().measurements)
    if (m.absolute()) graph.add_factor(absolute_factor(graph, k, m, imu, o));
}

std::int64_t add_planned_keyframe(FactorGraph& graph, const KeyframePlan& plan, std::size_t k,
                                  const std::vector<ImuSample>& imu, const GraphOptions& o, bool pose_from_fix) {
  const PlannedKeyframe& pk = plan.keyframes.at(k);
  const std::int64_t i = graph.last_id();
  const NavState xi = graph.keyframe(i).state();
  const ProcessNoise noise = o.noise();
  const ImuPreintegration pre = preintegrate(imu, xi.t, pk.t, o.bias_sins(), noise, xi.bg, xi.ba);
  NavState xj = pre.predict(xi);
  for (const BodyPoseMeasurement& m : pk.measurements)
    if (pose_from_fix && m.absolute()) {
      xj.q = m.T.q;  // a fix is a better start than 1 s of dead reckoning from an unsolved state
      xj.p = m.T.p;
    }
  xj.t = pk.t;
  const std::int64_t j = graph.add_keyframe(xj);
  graph.add_factor(imu_factor(i, j, pre, o.imu_jacobians));
  graph.add_factor(bias_factor(i, j, pre.dt(), noise));
  const double huber = o.huber_sigma();
  const Timestamp gap = static_cast<Timestamp>(std::llround(o.min_keyframe_gap_s * 1e9));
  for (const BodyPoseMeasurement& m : pk.measurements) {
    if (m.absolute()) {
      graph.add_factor(absolute_factor(graph, j, m, imu, o));
      continue;
    }
    for (std::int64_t r = graph.last_id() - 1; r >= graph.first_id(); --r)
      if (std::llabs(graph.keyframe(r).t - m.t_ref) < gap) {
        graph.add_factor(graph.estimates_time_offset()
                             ? relative_pose_td_factor(r, j, m.T, m.cov, huber, o.coupling.td_s,
                                                       body_rate(imu, graph.keyframe(r)),
                                                       body_rate(imu, graph.keyframe(j)))
                             : relative_pose_factor(r, j, m.T, m.cov, huber));
        break;
      }
  }
  return j;
}

}  // namespace vinav
