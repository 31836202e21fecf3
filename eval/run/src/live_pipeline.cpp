// LivePipeline: the frame queue and its drop policy, the features and tracking workers, and the lagged/head
// filters that apply late visual updates at their measurement time.
#include "vinav/eval/run/live_pipeline.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "vinav/estimation/coupling.h"
#include "vinav/estimation/filter.h"
#include "vinav/estimation/graph/batch_start.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/interpolation.h"
#include "vinav/sensors/time.h"

namespace vinav {

bool LivePipelineOptions::IsValid(std::string* error) const {
  // Each module's reason under its key ("vo.ransac.confidence: ..."); fusion and alignment only when fused.
  FieldCheck check(error);
  check.member("camera", camera)
      .member("features", features)
      .member("vo", vo)
      .integer("frame_queue", static_cast<long long>(frame_queue), 1)
      .number("max_lag_s", max_lag_s, Bounds::positive())
      .number("batch_start_span_s", batch_start_span_s, Bounds::non_negative());
  if (fuse) check.member("fusion", fusion).member("alignment", alignment);
  return check.ok();
}

namespace {

using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

struct LivePipeline::Impl {
  // Members of Impl rather than of the anonymous namespace: a field of Impl (external linkage) may not have a type
  // with internal linkage (-Wsubobject-linkage in a unity build).
  struct Queued {
    LiveFrame frame;
    Clock::time_point arrival;
  };
  struct Extracted {
    Queued q;
    FeatureSet features;
    double ms_queue = 0, ms_features = 0;
    Clock::time_point ready;
  };

  LivePipelineOptions o;
  Callbacks cb;
  VisualOdometry vo;

  // Front end: the frame queue (drop-oldest) and the one-slot handoff between the two workers.
  mutable std::mutex q_mutex;
  std::condition_variable q_cv, h_cv;
  std::deque<Queued> queue;
  std::optional<Extracted> handoff;
  bool finishing = false, features_done = false;
  std::thread features_thread, track_thread;

  // Fusion: everything below under f_mutex.
  mutable std::mutex f_mutex;
  std::multiset<Timestamp> outstanding;  // t_rgb of frames accepted and not yet through the front end
  Timestamp newest_frame = std::numeric_limits<Timestamp>::min();
  std::deque<ImuSample> pending;         // samples after the lagged filter's time
  std::vector<ImuSample> init_buffer;    // every sample before the filter starts (alignment)
  std::deque<PoseMeasurement> ready;     // measurements waiting for the IMU to reach their stamp
  std::optional<ErrorStateFilter> lagged, head;
  LooseCoupling coupling;
  bool started = false, drain_all = false, forcing = false;
  std::string init_kind;
  Timestamp last_imu = std::numeric_limits<Timestamp>::min();
  Timestamp last_align_try = std::numeric_limits<Timestamp>::min();
  LiveCounts counts;
  StampedPose last_pose;
  std::exception_ptr error;

  Impl(const LivePipelineOptions& options, Callbacks callbacks)
      : o(options),
        cb(std::move(callbacks)),
        vo(options.camera, options.vo, make_feature_extractor(options.features)),
        coupling(options.fusion.coupling) {}

  Timestamp td_ns() const { return static_cast<Timestamp>(std::llround(o.fusion.coupling.td_s * 1e9)); }

  // ---- front end -------------------------------------------------------------------------------------------

  void features_loop() {
    const FeatureExtractor& extractor = vo.extractor();
    while (true) {
      Queued q;
      {
        std::unique_lock<std::mutex> lock(q_mutex);
        q_cv.wait(lock, [&] { return !queue.empty() || finishing; });
        if (queue.empty()) break;
        q = std::move(queue.front());
        queue.pop_front();
      }
      Extracted x;
      const Clock::time_point start = Clock::now();
      x.ms_queue = ms_between(q.arrival, start);
      try {
        x.features = extractor.extract(q.frame.bgr);
      } catch (...) {
        record_error(std::current_exception());
      }
      x.ready = Clock::now();
      x.ms_features = ms_between(start, x.ready);
      x.q = std::move(q);
      std::unique_lock<std::mutex> lock(q_mutex);
      h_cv.wait(lock, [&] { return !handoff.has_value(); });
      handoff = std::move(x);
      h_cv.notify_all();
    }
    std::lock_guard<std::mutex> lock(q_mutex);
    features_done = true;
    h_cv.notify_all();
  }

  void track_loop() {
    while (true) {
      Extracted x;
      {
        std::unique_lock<std::mutex> lock(q_mutex);
        h_cv.wait(lock, [&] { return handoff.has_value() || features_done; });
        if (!handoff) break;
        x = std::move(*handoff);
        handoff.reset();
        h_cv.notify_all();
      }
      LiveFrameReport report;
      const Clock::time_point start = Clock::now();
      report.ms_handoff = ms_between(x.ready, start);
      report.ms_queue = x.ms_queue;
      report.ms_features = x.ms_features;
      const Timestamp t = x.q.frame.t_rgb;
      try {
        report.vo = vo.process_features(t, std::move(x.features), x.q.frame.depth);
      } catch (...) {
        record_error(std::current_exception());
        report.vo = vo.report_failure(t, PoseMeasurement::Status::ImageError, "front end failed");
      }
      const Clock::time_point tracked = Clock::now();
      report.ms_track = ms_between(start, tracked);
      std::optional<StampedPose> vo_pose;
      {
        std::lock_guard<std::mutex> lock(f_mutex);
        ++counts.frames_processed;
        if (!report.vo.ok()) ++counts.frames_failed;
        outstanding.erase(outstanding.find(t));
        if (o.fuse) {
          const bool relative = o.fusion.coupling.mode == CouplingOptions::Mode::Relative;
          // The same measurements the offline run hands the filter (VoRunResult::absolute/relative_measurements).
          if (!relative) report.applied = offer_measurement(report.vo.absolute);
          else if (report.vo.ok() && report.vo.has_relative) report.applied = offer_measurement(report.vo.relative);
          try {
            run_lagged_filter();
          } catch (...) {
            if (!error) error = std::current_exception();
          }
        } else {
          last_pose = StampedPose{t, report.vo.absolute.q, report.vo.absolute.p};
          vo_pose = last_pose;
        }
      }
      const Clock::time_point done = Clock::now();
      report.ms_fusion = o.fuse ? ms_between(tracked, done) : 0.0;
      report.ms_latency = ms_between(x.q.arrival, done);
      if (vo_pose && cb.on_pose) cb.on_pose(*vo_pose);
      if (cb.on_frame) cb.on_frame(report);
    }
  }

  void record_error(std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(f_mutex);
    if (!error) error = e;
  }

  // ---- fusion (f_mutex held) --------------------------------------------------------------------------------

  /// False when the measurement can never be applied (its stamp is already behind the lagged filter).
  bool offer_measurement(const PoseMeasurement& m) {
    const Timestamp stamp = coupling.imu_stamp(m);
    if (started && stamp <= lagged->time()) {
      ++counts.measurements_too_late;
      return false;
    }
    ready.push_back(m);
    return true;
  }

  /// The IMU stamp before which every visual measurement has been handed over.
  Timestamp gate() const {
    if (drain_all) return std::numeric_limits<Timestamp>::max();
    const Timestamp t = outstanding.empty() ? newest_frame : *outstanding.begin();
    if (t == std::numeric_limits<Timestamp>::min()) return t;
    return t + td_ns();
  }

  /// Starts the filter as the offline run does (eval/run fusion_run.cpp, VO input): static coarse alignment when
  /// the log begins with a static window, else level from the mean specific force of the first 0.5 s, starting
  /// just before the first visual measurement; with the relative coupling then the batch start over the first
  /// batch_start_span_s of measurements.
  void try_start() {
    if (init_buffer.size() < 2) return;
    const bool have_meas = !ready.empty() && coupling.imu_stamp(ready.front()) <= last_imu;
    // Without a measurement, alignment is retried at most every 0.2 s once a first try was made (the first try
    // waits for a measurement or the end of the input).
    const bool never_tried = last_align_try == std::numeric_limits<Timestamp>::min();
    if (!have_meas && !drain_all && (never_tried || last_imu - last_align_try < 200'000'000)) return;
    last_align_try = last_imu;
    const AlignmentResult align = static_coarse_alignment(init_buffer, o.alignment, o.fusion.filter.imu.rate_hz);
    const Timestamp window = static_cast<Timestamp>(o.alignment.standstill.window_s * 1e9);
    const Timestamp searched = static_cast<Timestamp>(o.alignment.search_s * 1e9);
    const bool all_searched = drain_all || last_imu - init_buffer.front().t > searched;
    // Decide only on what the offline run would see too: a static window that has ended (or the whole search
    // span), and for the fallback the full first 0.5 s of IMU.
    const bool static_closed = align.ok && (align.t_end < last_imu - window || all_searched);
    if (align.ok && !static_closed) return;
    if (!align.ok && !(have_meas && (last_imu - init_buffer.front().t >= kLevellingSpanNs || drain_all))) return;
    const ImuStart start = start_from_imu(
        init_buffer, align,
        ready.empty() ? std::nullopt : std::optional<Timestamp>(coupling.imu_stamp(ready.front())));
    NavState x0 = start.x0;
    Mat15 P0 = initial_covariance(start.sigma_p, start.sigma_v, start.sigma_att, o.fusion.filter.imu);
    const bool gauge = coupling_uses_clones(o.fusion.coupling.mode);
    if (gauge) fix_start_gauge(x0.q, &P0);  // as run_fusion
    std::string kind = start.kind + (gauge ? ", start pose fixed (gauge)" : "");
    BatchStart batch;
    if (batch_start_by_default(!align.ok, o.fusion.coupling.mode) && o.batch_start_span_s > 0) {
      // As run_fusion: the batch needs every measurement of its span and the IMU over it; wait for them.
      const Timestamp span_end = x0.t + static_cast<Timestamp>(std::llround(o.batch_start_span_s * 1e9));
      if (!drain_all && (gate() <= span_end || last_imu < span_end)) return;
      BatchStartOptions bo;
      bo.span_s = o.batch_start_span_s;
      batch = batch_start(init_buffer, std::vector<PoseMeasurement>(ready.begin(), ready.end()), o.fusion, x0, P0, bo);
      if (batch.ok) {
        x0 = batch.x0;
        P0 = batch.P0;
        for (std::size_t i = 0; i < batch.first_measurement; ++i) ready.pop_front();
        counts.measurements_in_batch_start += batch.first_measurement;
        kind += ", then " + batch.message;
      } else {
        kind += " (" + batch.message + ": the filter starts from the levelled guess)";
      }
    }
    init_kind = kind;
    // The first sample at or after x0.t (interpolated when x0.t falls between samples), as run_loose_fusion.
    while (!pending.empty() && pending.front().t < x0.t) pending.pop_front();
    ImuSample first = pending.front();
    if (first.t != x0.t) {
      first = *interpolate_imu(init_buffer, x0.t);  // x0.t lies inside the buffer (start_from_imu)
    } else {
      pending.pop_front();
    }
    lagged.emplace(o.fusion.filter);
    lagged->initialize(x0, P0, first);
    started = true;
    init_buffer.clear();
    init_buffer.shrink_to_fit();
    // As run_loose_fusion: measurements before the start are not used; one at the start itself is applied there
    // (run_lagged_filter does it: the filter stands at x0.t), with VO the anchor before the SINS has drifted.
    while (!ready.empty() && coupling.imu_stamp(ready.front()) < x0.t) {
      ready.pop_front();
      ++counts.measurements_before_start;
    }
    if (cb.on_fused) {
      for (const StampedPose& p : batch.body)  // the batch's trajectory before the filter's start, as fused.tum
        if (p.t < x0.t) cb.on_fused(p);
      cb.on_fused(StampedPose{x0.t, x0.q, x0.p});
    }
  }

  /// Moves the lagged filter over every IMU sample no pending visual measurement can still precede, applying the
  /// measurements on the way; then rebuilds the head filter. True when the head was rebuilt.
  bool run_lagged_filter() {
    if (!started) try_start();
    if (!started) return false;
    bool moved = !head.has_value();
    const Timestamp max_lag = static_cast<Timestamp>(o.max_lag_s * 1e9);
    const Timestamp g = gate();
    while (!pending.empty()) {
      const ImuSample& s = pending.front();
      if (s.t >= g) {
        if (drain_all || last_imu - s.t <= max_lag) {
          forcing = false;
          break;
        }
        if (!forcing) ++counts.forced_advances;  // one count per episode of the front end falling behind
        forcing = true;
      }
      while (!ready.empty() && coupling.imu_stamp(ready.front()) <= s.t) {
        const PoseMeasurement& m = ready.front();
        const Timestamp stamp = coupling.imu_stamp(m);
        if (stamp < lagged->time()) {
          ++counts.measurements_too_late;
        } else {
          if (stamp > lagged->time()) lagged->propagate_to(stamp, s);
          const EpochReport r = coupling.apply(*lagged, m);
          if (r.covariance != EpochReport::CovarianceStatus::Ok)
            throw std::runtime_error("filter covariance lost positive definiteness at t = " +
                                     format_ns_as_seconds(r.t) + " s");
          ++counts.epochs;
          if (cb.on_epoch) cb.on_epoch(r, m.t_cur);
        }
        ready.pop_front();
      }
      lagged->propagate(s);
      if (cb.on_fused) cb.on_fused(StampedPose{s.t, lagged->state().q, lagged->state().p});
      pending.pop_front();
      moved = true;
    }
    if (moved) {
      head = *lagged;
      for (const ImuSample& s : pending) head->propagate(s);
    }
    return moved;
  }
};

LivePipeline::LivePipeline(const LivePipelineOptions& options, Callbacks callbacks) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("live pipeline: " + error);
  // The coupling model as the offline run resolves it (run_fusion), so that a replay of the recording agrees.
  LivePipelineOptions resolved = options;
  resolved.fusion.coupling.mode = resolve_coupling_mode(options.fusion.coupling.mode, true, options.fusion.smooth);
  impl_ = std::make_unique<Impl>(resolved, std::move(callbacks));
  impl_->features_thread = std::thread([this] { impl_->features_loop(); });
  impl_->track_thread = std::thread([this] { impl_->track_loop(); });
}

LivePipeline::~LivePipeline() {
  try {
    finish();
  } catch (...) {
  }
}

void LivePipeline::push_frame(LiveFrame frame) {
  Impl& s = *impl_;
  const Timestamp t = frame.t_rgb;
  {
    std::lock_guard<std::mutex> lock(s.f_mutex);
    ++s.counts.frames_in;
    s.outstanding.insert(t);
    s.newest_frame = std::max(s.newest_frame, t);
  }
  std::optional<Timestamp> dropped;
  {
    std::lock_guard<std::mutex> lock(s.q_mutex);
    if (s.finishing) return;
    if (s.queue.size() >= s.o.frame_queue) {
      dropped = s.queue.front().frame.t_rgb;
      s.queue.pop_front();
    }
    s.queue.push_back(Impl::Queued{std::move(frame), Clock::now()});
  }
  s.q_cv.notify_one();
  if (dropped) {
    std::lock_guard<std::mutex> lock(s.f_mutex);
    ++s.counts.frames_dropped;
    s.outstanding.erase(s.outstanding.find(*dropped));
  }
}

void LivePipeline::push_imu(const ImuSample& sample) {
  Impl& s = *impl_;
  std::optional<StampedPose> pose;
  {
    std::lock_guard<std::mutex> lock(s.f_mutex);
    if (!s.o.fuse) return;
    if (sample.t <= s.last_imu) {
      ++s.counts.imu_out_of_order;
      return;
    }
    ++s.counts.imu_in;
    s.last_imu = sample.t;
    if (!s.started) {
      s.init_buffer.push_back(sample);
      // Before the start only the alignment's search span is needed.
      const Timestamp keep = static_cast<Timestamp>((s.o.alignment.search_s + 5.0) * 1e9);
      if (s.init_buffer.back().t - s.init_buffer.front().t > 2 * keep)
        s.init_buffer.erase(s.init_buffer.begin(), s.init_buffer.begin() + static_cast<long>(s.init_buffer.size() / 2));
    }
    s.pending.push_back(sample);
    try {
      const bool rebuilt = s.run_lagged_filter();
      if (s.started) {
        if (!rebuilt) s.head->propagate(sample);
        s.last_pose = StampedPose{sample.t, s.head->state().q, s.head->state().p};
        pose = s.last_pose;
      } else if (s.pending.size() > 1 && s.pending.back().t - s.pending.front().t > 2 * static_cast<Timestamp>(s.o.alignment.search_s * 1e9)) {
        s.pending.pop_front();
      }
    } catch (...) {
      if (!s.error) s.error = std::current_exception();
    }
  }
  if (pose && s.cb.on_pose) s.cb.on_pose(*pose);
}

void LivePipeline::finish() {
  Impl& s = *impl_;
  {
    std::lock_guard<std::mutex> lock(s.q_mutex);
    if (s.finishing && !s.features_thread.joinable()) return;
    s.finishing = true;
  }
  s.q_cv.notify_all();
  if (s.features_thread.joinable()) s.features_thread.join();
  if (s.track_thread.joinable()) s.track_thread.join();
  std::lock_guard<std::mutex> lock(s.f_mutex);
  if (s.o.fuse && !s.drain_all) {
    s.drain_all = true;
    try {
      s.run_lagged_filter();
    } catch (...) {
      if (!s.error) s.error = std::current_exception();
    }
    s.counts.measurements_too_late += s.ready.size();  // stamped after the last IMU sample: never applicable
    s.ready.clear();
  }
}

LiveStatus LivePipeline::status() const {
  const Impl& s = *impl_;
  LiveStatus st;
  {
    std::lock_guard<std::mutex> lock(s.f_mutex);
    st.counts = s.counts;
    st.filter_started = s.started;
    st.pose = s.last_pose;
    if (s.started && s.head) st.lag_s = (s.head->time() - s.lagged->time()) * 1e-9;
  }
  std::lock_guard<std::mutex> lock(s.q_mutex);
  st.frames_waiting = s.queue.size();
  return st;
}

std::string LivePipeline::init_used() const {
  std::lock_guard<std::mutex> lock(impl_->f_mutex);
  return impl_->init_kind;
}

void LivePipeline::rethrow_worker_error() const {
  std::exception_ptr e;
  {
    std::lock_guard<std::mutex> lock(impl_->f_mutex);
    e = impl_->error;
  }
  if (e) std::rethrow_exception(e);
}

}  // namespace vinav
