// A moving visual-odometry run's start by a short batch: the first seconds of motions and IMU solved together, so the
// filter starts from the velocity, tilt and gyro bias they determine (and their covariance) instead of a guess.
//
// Why: a body moving at the start gives the filter only a levelled guess (v = 0 with σ 0.3 m/s, tilt from the mean
// specific force with σ 5°). The EKF linearises its first relative updates at that guess and comes out
// over-confident: Monte-Carlo pose NEES 66.6 against 6 after such a start, 5.1 for the batch over the same data
// (filter_batch_nees_accuracy). A Gauss-Newton solve over the first seconds relinearises where the EKF cannot; the
// filter then starts at the window's last keyframe from the batch's marginal there, with no measurement used twice
// (the filter is handed the measurements from that keyframe on).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/graph_options.h"

namespace vinav {

struct BatchStartOptions {
  double span_s = 3.0;  ///< the batch covers the measurements within this span of the start (IMU clock)
  int min_motions = 2;  ///< fewer relative motions inside the span: no batch start (the filter starts as before)
  bool IsValid(std::string* error) const;
};

struct BatchStart {
  bool ok = false;
  std::string message;               ///< why not, or what was solved (for the run's log)
  NavState x0;                       ///< the filter's start: the batch's state at its last keyframe
  Mat15 P0 = Mat15::Identity();      ///< its marginal covariance there
  /// The first measurement the filter is given (index into the measurements): the one at x0's stamp, which only
  /// starts the filter's chain (a clone, or the absolute coupling's anchor).
  std::size_t first_measurement = 0;
  std::vector<NavState> keyframes;   ///< the batch's states from the run's start to x0 (output before the filter)
  std::vector<StampedPose> body;     ///< T_w_b at the IMU rate through them
  int motions = 0;                   ///< relative motions in the batch
  int iterations = 0;
};

/// Whether a run starts by the batch when nobody asked for it (vinav run --init auto, vinav live): a start with no
/// static window, no reference and no pose fixes (moving_start), with the relative or the offset coupling. The
/// absolute coupling keeps the levelled guess: measured worse with the batch at 30 Hz (README "The batch start").
/// The offset coupling with the batch: 1 Hz worlds mean ATE 2.05 → 1.05 cm, fr1_xyz 2.49-3.13 → 1.39-1.51 cm, 30 Hz
/// 1.81 → 2.06 cm (README "The VO world's offset as a filter state").
inline bool batch_start_by_default(bool moving_start, CouplingOptions::Mode coupling) {
  return moving_start && (coupling == CouplingOptions::Mode::Relative || coupling == CouplingOptions::Mode::Offset);
}

/// The first options.span_s of a VO run (measurements sorted by t_cur, relative motions or absolute VO poses, which
/// become motions between consecutive good frames) solved as a batch from x0 with prior N(x0, P0) and the filter's
/// noise model, robust loss and coupling (graph_options_for(filter)). The P0 returned is the marginal as it is: the
/// position and heading it carries are relative to the world the batch started in (its prior, the gauge), which stays
/// the filter's world. ok = false (message says why; nothing else set) with too few motions or an unusable solve.
BatchStart batch_start(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                       const FusionOptions& filter, const NavState& x0, const Mat15& P0,
                       const BatchStartOptions& options);

}  // namespace vinav
