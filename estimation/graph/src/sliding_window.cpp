// The sliding-window smoother (see sliding_window.h).
#include "vinav/estimation/graph/sliding_window.h"

#include <stdexcept>

#include "vinav/sensors/field_check.h"

#include "vinav/estimation/graph/graph_trajectory.h"

namespace vinav {

bool WindowOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .integer("size", size, 2)
      .number("marginalization.eigen_floor", marginalization.eigen_floor, Bounds::open(0, 1))
      .ok();
}

SlidingWindow::SlidingWindow(const GraphOptions& graph, const WindowOptions& window, const KeyframePlan& plan,
                             const NavState& x0, const Mat15& P0)
    : options_(graph), window_(window), plan_(plan), x0_(x0), P0_(P0) {
  std::string why;
  if (!graph.IsValid(&why)) throw std::invalid_argument("GraphOptions: " + why);
  if (!window.IsValid(&why)) throw std::invalid_argument("WindowOptions: " + why);
  if (graph.estimate_gravity_direction)
    throw std::invalid_argument("GraphOptions: estimate_gravity_direction is for the batch; the window keeps g fixed");
}

bool SlidingWindow::step(const std::vector<ImuSample>& imu) {
  if (next_ >= plan_.keyframes.size()) return false;
  // The start keyframe here, where the IMU is known (the time-offset factors read its rate).
  if (graph_.empty()) add_start_keyframe(graph_, plan_, imu, x0_, P0_, options_);
  // The IMU prediction from the solved newest state is the better start here (a fix's pose with a predicted
  // velocity makes an inconsistent start that costs Levenberg-Marquardt a dozen iterations).
  add_planned_keyframe(graph_, plan_, next_++, imu, options_, false);
  report_ = graph_.solve(options_.solver);
  if (static_cast<int>(graph_.size()) > window_.size) {
    left_.push_back(graph_.keyframe(graph_.first_id()).state());
    graph_.marginalize_oldest(window_.marginalization);
  }
  return true;
}

void SlidingWindow::flush() {
  for (std::int64_t id = graph_.first_id(); id <= graph_.last_id(); ++id) left_.push_back(graph_.keyframe(id).state());
}

WindowOutput run_window(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                        const GraphOptions& o, const WindowOptions& w, const NavState& x0, const Mat15& P0) {
  if (imu.empty()) throw std::invalid_argument("run_window: empty IMU log");
  WindowOutput out;
  const KeyframePlan plan = plan_keyframes(measurements, x0.t, imu.back().t, o);
  out.counts = GraphCounts::of(plan);
  out.message = plan_degeneracy(plan, o);
  if (!out.message.empty()) return out;
  SlidingWindow window(o, w, plan, x0, P0);
  out.newest.push_back(x0);
  while (window.step(imu)) {
    const GraphSolveReport& r = window.last_report();
    if (!r.usable) {
      out.message = "window solve at keyframe " + std::to_string(window.next() - 1) + " failed: " + r.message;
      return out;
    }
    out.solve_seconds.push_back(r.seconds);
    out.newest.push_back(window.newest());
    if (o.estimate_td) out.td_s.push_back(r.td_s);
  }
  out.td_sigma_s = window.last_report().td_sigma_s;
  window.flush();
  out.lag = window.left();
  out.body = imu_rate_trajectory(imu, out.newest, o.bias_sins(), false, nullptr, imu.back().t);
  out.body_lag = imu_rate_trajectory(imu, out.lag, o.bias_sins(), true, nullptr, imu.back().t);
  out.ok = true;
  return out;
}

}  // namespace vinav
