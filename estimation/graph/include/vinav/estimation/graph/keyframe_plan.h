// Which keyframes a run gets and which measurements attach to each; the step that adds one keyframe with its
// factors to a graph (shared by the batch and the sliding window, so both see exactly the same problem).
#pragma once

#include <vector>

#include "vinav/estimation/graph/factor_graph.h"
#include "vinav/estimation/graph/graph_options.h"

namespace vinav {

/// A pose measurement in the body frame, on the IMU clock, attached to a keyframe.
struct BodyPoseMeasurement {
  Timestamp t_ref = 0, t_cur = 0;  ///< IMU clock; equal for an absolute pose
  Pose T;                          ///< T_w_b (absolute) or T_bref_bcur (relative)
  Mat6 cov = Mat6::Identity();     ///< of [dp; dθ]
  bool absolute() const { return t_ref == t_cur; }
};

struct PlannedKeyframe {
  Timestamp t = 0;
  std::vector<BodyPoseMeasurement> measurements;
};

struct KeyframePlan {
  std::vector<PlannedKeyframe> keyframes;  ///< keyframes[0] is the start state's stamp
  int absolute = 0, relative = 0;          ///< measurements used
  int skipped_status = 0;                  ///< not Ok (failed VO frames)
  int skipped_outside = 0;                 ///< outside the IMU span or before the start
  int weighted_out = 0;                    ///< given weight 0: their keyframe planned, their factor left out
};

/// Keyframes at the start t0, at every usable measurement (camera stamp + td), and every keyframe_period_s in
/// between. weights (optional, one per measurement): the information of measurement i is taken × weights[i]
/// (its covariance ÷ it), and a weight of 0 keeps its keyframe but leaves its factor out — a measurement as the
/// filter applied it (Huber-weighted, or rejected while its clone was still taken). Throws std::invalid_argument for
/// absolute camera poses not in W (they need the filter's anchoring) and weights of another size or not in [0, 1].
KeyframePlan plan_keyframes(const std::vector<PoseMeasurement>& measurements, Timestamp t0, Timestamp t_imu_end,
                            const GraphOptions& options, const std::vector<double>* weights = nullptr);

/// Starts a graph: keyframe 0 at x0 (x0.t = plan.keyframes[0].t), its Gaussian prior N(x0, P0) — the gauge — and
/// the factors of measurements attached to it; with options.estimate_td, the td variable and its prior.
void add_start_keyframe(FactorGraph& graph, const KeyframePlan& plan, const std::vector<ImuSample>& imu,
                        const NavState& x0, const Mat15& P0, const GraphOptions& options);

/// Adds plan keyframe `k` (k ≥ 1) to the graph after its newest keyframe: the keyframe, initialised by the IMU
/// prediction from the newest keyframe (with pose_from_fix, the pose of an absolute measurement when it has one: for
/// a batch, whose newest keyframe is not solved yet), the IMU and bias-walk factors from the newest keyframe and its
/// measurements' factors. Returns the new keyframe's id.
std::int64_t add_planned_keyframe(FactorGraph& graph, const KeyframePlan& plan, std::size_t k,
                                  const std::vector<ImuSample>& imu, const GraphOptions& options,
                                  bool pose_from_fix = true);

/// The degeneracy check of a plan: an empty string, or why it cannot be solved.
std::string plan_degeneracy(const KeyframePlan& plan, const GraphOptions& options);

}  // namespace vinav
