// The full batch smoother (see batch_smoother.h).
#include "vinav/estimation/graph/batch_smoother.h"

#include <stdexcept>

#include "vinav/estimation/graph/graph_trajectory.h"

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
  add_start_keyframe(graph, plan, imu, x0, P0, o);
  for (size_t k = 1; k < plan.keyframes.size(); ++k) add_planned_keyframe(graph, plan, k, imu, o);
  out.report = graph.solve(o.solver);
  out.ok = out.report.usable;
  if (!out.ok) return out;
  for (std::int64_t id = graph.first_id(); id <= graph.last_id(); ++id) out.keyframes.push_back(graph.keyframe(id).state());
  out.gravity = graph.gravity();
  out.body = imu_rate_trajectory(imu, out.keyframes, o.sins, true,
                                 o.estimate_gravity_direction ? &out.gravity : nullptr, imu.back().t);
  return out;
}

}  // namespace vinav
