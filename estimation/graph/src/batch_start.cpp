// A moving VO run's start by a short batch (see batch_start.h).
#include "vinav/estimation/graph/batch_start.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "vinav/estimation/coupling.h"
#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/interpolation.h"

namespace vinav {

bool BatchStartOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("span_s", span_s, Bounds::positive())
      .integer("min_motions", min_motions, 1)
      .ok();
}

BatchStart batch_start(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                       const FusionOptions& filter, const NavState& x0, const Mat15& P0,
                       const BatchStartOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("BatchStartOptions: " + why);
  BatchStart out;
  if (imu.empty()) {
    out.message = "no IMU samples";
    return out;
  }
  const Timestamp td = static_cast<Timestamp>(std::llround(filter.coupling.td_s * 1e9));
  const Timestamp t_end = x0.t + static_cast<Timestamp>(std::llround(options.span_s * 1e9));
  // The window's motions: relative measurements as they are; absolute VO poses differenced between consecutive good
  // frames, with the VO's covariance of that motion when it gives one (PoseMeasurement::cov_motion), else
  // motion_between's (as the filter's relative coupling does). A VO restart ends the window.
  std::vector<PoseMeasurement> motions;
  std::size_t last = measurements.size();  // the window's last measurement (the filter's first)
  const PoseMeasurement* previous = nullptr;
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    const PoseMeasurement& m = measurements[i];
    if (m.t_cur + td < x0.t) continue;
    if (m.t_cur + td > t_end || (m.new_segment && last < measurements.size())) break;
    if (!m.ok()) {
      previous = nullptr;
      continue;
    }
    if (!m.is_absolute()) {
      motions.push_back(m);
    } else if (previous) {
      PoseMeasurement d = m;
      d.t_ref = previous->t_cur;
      Pose T;
      motion_between(to_pose(*previous), previous->cov, to_pose(m), m.cov, &T, &d.cov);
      if (m.cov_motion) d.cov = *m.cov_motion;
      d.q = T.q;
      d.p = T.p;
      motions.push_back(d);
    }
    previous = &m;
    last = i;
  }
  auto too_few = [&](int n) {
    char text[160];
    std::snprintf(text, sizeof text, "batch start: %d motion(s) from the start within %.2f s (needs %d)", n,
                  options.span_s, options.min_motions);
    out.message = text;
    return out;
  };
  if (static_cast<int>(motions.size()) < options.min_motions || last == measurements.size())
    return too_few(static_cast<int>(motions.size()));

  GraphOptions g = graph_options_for(filter);
  g.coupling.world_is_filter_world = false;
  g.keyframe_covariances = true;
  const BatchOutput b = run_batch(imu, motions, g, x0, P0);
  out.motions = b.counts.relative;  // a motion whose reference frame lies before the start is not in the graph
  if (out.motions < options.min_motions) return too_few(out.motions);
  if (!b.ok || b.covariances.size() != b.keyframes.size() || b.keyframes.empty()) {
    out.message = "batch start: not solved: " + (b.ok ? b.covariance_message : b.report.message);
    return out;
  }
  const Timestamp t_last = measurements[last].t_cur + td;
  if (std::llabs(b.keyframes.back().t - t_last) > 1'000'000) {
    out.message = "batch start: the window's last frame has no keyframe (its motion was not usable)";
    return out;
  }
  out.ok = true;
  out.x0 = b.keyframes.back();
  out.P0 = b.covariances.back();
  out.first_measurement = last;
  out.keyframes = b.keyframes;
  for (const StampedPose& p : b.body)
    if (p.t <= out.x0.t) out.body.push_back(p);
  out.iterations = b.report.iterations;
  char text[160];
  std::snprintf(text, sizeof text, "batch start: %d motions over %.2f s, %d iterations", out.motions,
                (out.x0.t - x0.t) * 1e-9, b.report.iterations);
  out.message = text;
  return out;
}

}  // namespace vinav
