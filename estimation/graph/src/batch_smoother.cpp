// The full batch smoother (see batch_smoother.h).
#include "vinav/estimation/graph/batch_smoother.h"

#include <stdexcept>

#include "vinav/estimation/graph/graph_trajectory.h"

namespace vinav {

BatchOutput run_batch(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                      const GraphOptions& o, const NavState& x0, const Mat15& P0) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("GraphOptions: " + why);
  if (imu.empty()) throw std::invalid_argument("run_batch: empty IMU log");
  BatchOutput out;
  const KeyframePlan plan = plan_keyframes(measurements, x0.t, imu.back().t, o);
  out.counts.absolute = plan.absolute;
  out.counts.relative = plan.relative;
  out.counts.skipped_status = plan.skipped_status;
  out.counts.skipped_outside = plan.skipped_outside;
  out.report.message = plan_degeneracy(plan, o);
  if (!out.report.message.empty()) return out;

  FactorGraph graph;
  add_start_keyframe(graph, plan, x0, P0, o);
  for (size_t k = 1; k < plan.keyframes.size(); ++k) add_planned_keyframe(graph, plan, k, imu, o);
  out.counts.keyframes = static_cast<int>(graph.size());
  out.counts.imu_factors = graph.count(Factor::Kind::Imu);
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
