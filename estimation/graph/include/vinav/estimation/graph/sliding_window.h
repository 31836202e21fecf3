// Sliding-window smoother: the newest N keyframes in a Ceres problem, solved after each new keyframe, the oldest
// marginalised into a linear prior (FactorGraph::marginalize_oldest). Outputs the newest state after every solve
// (causal) and the state leaving the window (fixed lag, N − 1 keyframes behind).
#pragma once

#include <vector>

#include "vinav/estimation/graph/batch_smoother.h"

namespace vinav {

struct WindowOptions {
  int size = 10;                        ///< N keyframes
  MarginalizationOptions marginalization;
  bool IsValid(std::string* error) const;
};

/// The window as a streaming estimator over a plan (keyframe by keyframe).
class SlidingWindow {
 public:
  SlidingWindow(const GraphOptions& graph, const WindowOptions& window, const KeyframePlan& plan,
                const NavState& x0, const Mat15& P0);
  /// Adds plan keyframe `next()`, solves, marginalises the oldest when the window is over N. False when done.
  bool step(const std::vector<ImuSample>& imu);
  std::size_t next() const { return next_; }
  const GraphSolveReport& last_report() const { return report_; }
  /// The newest state after the last solve (x0 before the first step).
  NavState newest() const { return graph_.empty() ? x0_ : graph_.keyframe(graph_.last_id()).state(); }
  /// States that have left the window, in order (fixed lag).
  const std::vector<NavState>& left() const { return left_; }
  /// Moves the remaining window states to left() (end of the run).
  void flush();
  const FactorGraph& graph() const { return graph_; }

 private:
  GraphOptions options_;
  WindowOptions window_;
  const KeyframePlan& plan_;
  NavState x0_;
  Mat15 P0_;
  FactorGraph graph_;
  std::size_t next_ = 1;
  GraphSolveReport report_;
  std::vector<NavState> left_;
};

struct WindowOutput {
  bool ok = false;                     ///< every solve usable; otherwise `message` says where it failed
  std::string message;
  std::vector<NavState> newest;        ///< the newest state after each solve (causal), one per keyframe
  std::vector<NavState> lag;           ///< the state leaving the window (fixed lag), one per keyframe
  std::vector<StampedPose> body;       ///< causal: the SINS from each newest state to the next keyframe
  std::vector<StampedPose> body_lag;   ///< fixed lag, blended between the lagged states (as the batch)
  std::vector<double> solve_seconds;   ///< per keyframe
  /// With estimate_td: td after each solve (causal estimate; the last is the window's final one) and its last 1σ.
  std::vector<double> td_s;
  double td_sigma_s = std::numeric_limits<double>::quiet_NaN();
  GraphCounts counts;
};

WindowOutput run_window(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                        const GraphOptions& options, const WindowOptions& window, const NavState& x0,
                        const Mat15& P0);

}  // namespace vinav
