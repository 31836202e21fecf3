// The real-time pipeline of `vinav live`: camera frames and IMU samples pushed by source threads, the front end on
// two workers (features, then tracking), IMU propagation at the IMU rate, and visual updates applied at their
// measurement time although they arrive late.
//
// Fusion with late measurements. Two copies of the error-state filter:
//   - the *lagged* filter consumes the IMU stream in order, exactly as the offline driver (run_loose_fusion) does:
//     before propagating over sample s it applies every visual measurement stamped at or before s (propagate_to
//     its stamp, update). It therefore waits while a frame stamped before s is still in the front end, holding the
//     IMU samples in a buffer; its output (fused pose after every IMU sample) is the same trajectory an offline
//     run over the same inputs gives.
//   - the *head* filter is the lagged one propagated through every buffered sample: the pose published at the IMU
//     rate. After each visual update the head is rebuilt from the lagged filter (re-propagation over the buffer).
// A frame still unprocessed after max_lag_s holds the filter no longer: the lagged filter moves on and the late
// measurement is counted as too late. Without an IMU the pipeline is VO only and publishes T_w_c per frame.
//
// Queues and drops: frames wait in a queue of frame_queue entries; when full, the oldest waiting frame is dropped
// and counted (the live front end wants the freshest image). Between the two front-end stages one frame waits.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vinav/estimation/alignment.h"
#include "vinav/estimation/fusion.h"
#include "vinav/frontend/feature_factory.h"
#include "vinav/frontend/visual_odometry.h"
#include "vinav/sensors/camera.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// What a camera source hands the pipeline.
struct LiveFrame {
  Timestamp t_rgb = 0, t_depth = 0;  ///< host clock, ns
  cv::Mat bgr;                       ///< CV_8UC3
  cv::Mat depth;                     ///< CV_32FC1 metres, registered to the colour camera, 0 = none
};

struct LivePipelineOptions {
  CameraModel camera;                ///< the colour camera (intrinsics of the registered depth too)
  FeatureOptions features;
  VoOptions vo;
  std::size_t frame_queue = 2;       ///< frames waiting for the front end; full: the oldest is dropped
  bool fuse = false;                 ///< an IMU is pushed: run the filter
  FusionOptions fusion;              ///< filter, coupling (T_b_c, td); zupt, ground_vehicle and smooth are not used live
  AlignmentOptions alignment;        ///< initial attitude and gyro bias from a static start, when there is one
  double max_lag_s = 2.0;            ///< the lagged filter waits at most this long for a visual update
  /// A body moving at the start with the relative coupling: the filter starts after this many seconds of
  /// measurements, from the batch start over them (estimation/graph/batch_start.h), as `vinav run` does; 0: from the
  /// levelled guess at once (`vinav run --init level`).
  double batch_start_span_s = 3.0;
  bool IsValid(std::string* error) const;
};

/// One processed frame: the VO result and where the time went (host clock, ms).
struct LiveFrameReport {
  VoFrameResult vo;
  double ms_queue = 0;               ///< waiting for the features worker
  double ms_features = 0;            ///< feature extraction
  double ms_handoff = 0;             ///< waiting for the tracking worker
  double ms_track = 0;               ///< VO tracking (matching, RANSAC, refinement)
  double ms_fusion = 0;              ///< applying it to the filter, re-propagation included (0 without IMU)
  double ms_latency = 0;             ///< arrival → its pose published (VO only) or its update in the head filter
  bool applied = false;              ///< reached the filter (fusion) — false: too late, before the start, or no IMU
};

struct LiveCounts {
  std::uint64_t frames_in = 0, frames_dropped = 0, frames_processed = 0, frames_failed = 0;
  std::uint64_t imu_in = 0, imu_out_of_order = 0;     ///< samples pushed / rejected (stamp not increasing)
  std::uint64_t epochs = 0, measurements_too_late = 0, measurements_before_start = 0;
  std::uint64_t measurements_in_batch_start = 0;      ///< solved by the batch start before the filter began
  std::uint64_t forced_advances = 0;                  ///< times the lagged filter stopped waiting (max_lag_s)
};

/// Where the pipeline is, for a status line.
struct LiveStatus {
  LiveCounts counts;
  bool filter_started = false;
  StampedPose pose;                  ///< latest published pose (T_w_b with IMU, T_w_c without)
  double lag_s = 0;                  ///< head time − lagged filter time
  std::size_t frames_waiting = 0;
};

class LivePipeline {
 public:
  struct Callbacks {
    /// Every processed frame, in order (tracking worker thread).
    std::function<void(const LiveFrameReport&)> on_frame;
    /// The published pose: T_w_b after every IMU sample (push_imu's thread), or T_w_c per frame without IMU.
    std::function<void(const StampedPose&)> on_pose;
    /// The lagged filter's pose after every IMU sample, in order: the final online trajectory (fused.tum).
    std::function<void(const StampedPose&)> on_fused;
    /// Every filter epoch with the camera stamp of its measurement.
    std::function<void(const EpochReport&, Timestamp t_cam)> on_epoch;
  };

  /// Throws std::invalid_argument for invalid options. Starts the two front-end workers.
  LivePipeline(const LivePipelineOptions& options, Callbacks callbacks);
  ~LivePipeline();
  LivePipeline(const LivePipeline&) = delete;
  LivePipeline& operator=(const LivePipeline&) = delete;

  /// Never blocks on the front end: a full queue drops its oldest frame.
  void push_frame(LiveFrame frame);
  /// Propagation and publication happen in the caller's thread. A stamp not after the previous one is counted
  /// and ignored.
  void push_imu(const ImuSample& sample);
  /// No more input: processes every frame still waiting, applies their measurements, runs the lagged filter over
  /// the remaining IMU, joins the workers. Idempotent.
  void finish();

  LiveStatus status() const;
  /// The filter's initialisation, once started ("static", "level-from-mean-accel"), empty before.
  std::string init_used() const;
  /// Throws the first error a worker hit (e.g. the filter losing positive definiteness), if any.
  void rethrow_worker_error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vinav
