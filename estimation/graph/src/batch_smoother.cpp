// The full batch smoother (see batch_smoother.h).
#include "vinav/estimation/graph/batch_smoother.h"

#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <stdexcept>

#include "vinav/estimation/graph/graph_trajectory.h"
#include "vinav/estimation/graph/keyframe_covariance.h"

namespace vinav {

GraphCounts GraphCounts::of(const KeyframePlan& plan) {
  GraphCounts c;
  c.keyframes = static_cast<int>(plan.keyframes.size());
  c.imu_factors = c.keyframes - 1;
  c.absolute = plan.absolute;
  c.relative = plan.relative;
  c.skipped_status = plan.skipped_status;
  c.skipped_outside = plan.skipped_outside;
  c.weighted_out = plan.weighted_out;
  return c;
}

namespace {

// The start state nearest to t within 1 ms, or nullptr (start sorted by t).
const NavState* start_value_at(const std::vector<NavState>* start, Timestamp t) {
  if (!start || start->empty()) return nullptr;
  auto it = std::lower_bound(start->begin(), start->end(), t, [](const NavState& x, Timestamp s) { return x.t < s; });
  const NavState* best = nullptr;
  for (auto c : {it, it == start->begin() ? it : std::prev(it)})
    if (c != start->end() && std::llabs(c->t - t) <= 1'000'000 && (!best || std::llabs(c->t - t) < std::llabs(best->t - t)))
      best = &*c;
  return best;
}

}  // namespace

GraphSolveReport solve_batch_graph(FactorGraph& graph, const KeyframePlan& plan, const std::vector<ImuSample>& imu,
                                   const GraphOptions& o, const NavState& x0, const Mat15& P0,
                                   const std::vector<NavState>* start) {
  // A keyframe's start value is set before the next keyframe is added, so that its IMU factor is preintegrated at
  // these biases. The first keyframe's prior stays N(x0, P0) whatever its start value.
  auto start_from = [&](std::int64_t id, size_t k) {
    if (const NavState* s = start_value_at(start, plan.keyframes[k].t)) {
      NavState x = *s;
      x.t = plan.keyframes[k].t;
      graph.keyframe(id) = GraphKeyframe::from(x);
    }
  };
  add_start_keyframe(graph, plan, imu, x0, P0, o);
  start_from(graph.first_id(), 0);
  for (size_t k = 1; k < plan.keyframes.size(); ++k) start_from(add_planned_keyframe(graph, plan, k, imu, o), k);
  GraphSolveReport report = graph.solve(o.solver);
  for (int pass = 0; pass < o.repreintegration_passes && report.usable; ++pass) {
    // Each keyframe is set to its solution before the next is added, so that the next IMU factor is preintegrated
    // at the solved biases; the graph's gravity and td carry over as variables at their solved values.
    std::vector<GraphKeyframe> solved;
    for (std::int64_t id = graph.first_id(); id <= graph.last_id(); ++id) solved.push_back(graph.keyframe(id));
    const Vec3 g = graph.gravity();
    const double td = graph.time_offset();
    FactorGraph next;
    add_start_keyframe(next, plan, imu, x0, P0, o);
    next.set_gravity(g, o.estimate_gravity_direction);
    next.keyframe(next.first_id()) = solved[0];
    for (size_t k = 1; k < plan.keyframes.size(); ++k) {
      const std::int64_t j = add_planned_keyframe(next, plan, k, imu, o);
      next.keyframe(j) = solved[k];
    }
    next.set_time_offset_value(td);
    graph = std::move(next);
    report = graph.solve(o.solver);
  }
  return report;
}

BatchOutput run_batch(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                      const GraphOptions& o, const NavState& x0, const Mat15& P0, const std::vector<NavState>* start,
                      const std::vector<double>* weights) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("GraphOptions: " + why);
  if (imu.empty()) throw std::invalid_argument("run_batch: empty IMU log");
  BatchOutput out;
  const KeyframePlan plan = plan_keyframes(measurements, x0.t, imu.back().t, o, weights);
  out.counts = GraphCounts::of(plan);
  out.report.message = plan_degeneracy(plan, o);
  if (!out.report.message.empty()) return out;

  FactorGraph graph;
  out.report = solve_batch_graph(graph, plan, imu, o, x0, P0, start);
  out.ok = out.report.usable;
  if (!out.ok) return out;
  for (std::int64_t id = graph.first_id(); id <= graph.last_id(); ++id) out.keyframes.push_back(graph.keyframe(id).state());
  out.gravity = graph.gravity();
  if (o.keyframe_covariances) {
    KeyframeCovariances c = keyframe_marginal_covariances(graph);
    out.covariances = std::move(c.P);
    out.covariance_message = c.message;
  }
  out.body = imu_rate_trajectory(imu, out.keyframes, o.bias_sins(), true,
                                 o.estimate_gravity_direction ? &out.gravity : nullptr, imu.back().t);
  return out;
}

}  // namespace vinav
