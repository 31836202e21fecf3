// The full batch smoother (see batch_smoother.h).
#include "vinav/estimation/graph/batch_smoother.h"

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
  return c;
}

GraphSolveReport solve_batch_graph(FactorGraph& graph, const KeyframePlan& plan, const std::vector<ImuSample>& imu,
                                   const GraphOptions& o, const NavState& x0, const Mat15& P0) {
  add_start_keyframe(graph, plan, imu, x0, P0, o);
  for (size_t k = 1; k < plan.keyframes.size(); ++k) add_planned_keyframe(graph, plan, k, imu, o);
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
                      const GraphOptions& o, const NavState& x0, const Mat15& P0) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("GraphOptions: " + why);
  if (imu.empty()) throw std::invalid_argument("run_batch: empty IMU log");
  BatchOutput out;
  const KeyframePlan plan = plan_keyframes(measurements, x0.t, imu.back().t, o);
  out.counts = GraphCounts::of(plan);
  out.report.message = plan_degeneracy(plan, o);
  if (!out.report.message.empty()) return out;

  FactorGraph graph;
  out.report = solve_batch_graph(graph, plan, imu, o, x0, P0);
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
