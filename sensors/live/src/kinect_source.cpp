// KinectSource: libfreenect device set-up with clear errors, the capture thread (event loop, colour/depth pairing,
// accelerometer reads, stall watchdog) and the consumer side (queue, registration).
#include "vinav/sensors/live/kinect_source.h"

#include <libfreenect.h>

#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cstring>
#include <mutex>
#include <optional>
#include <thread>

#include "vinav/sensors/field_check.h"
#include "vinav/sensors/live/bounded_queue.h"
#include "vinav/sensors/live/device_error.h"

namespace vinav::live {

bool KinectOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .integer("device_index", device_index, 0)
      .integer("queue_capacity", static_cast<long long>(queue_capacity), 1)
      .integer("max_pair_gap", max_pair_gap.count(), 1)  // milliseconds
      .integer("stall_timeout", stall_timeout.count(), 1)
      .member("calibration", calibration)  // its reason under "calibration"
      .ok();
}

struct KinectSource::Impl {
  KinectOptions options;
  const HostClock& clock;
  freenect_context* ctx = nullptr;
  freenect_device* dev = nullptr;
  std::thread thread;
  std::atomic<bool> stop_requested{false};
  BoundedQueue<KinectFrame> frames;
  BoundedQueue<KinectAccelSample> accel{1024};

  // Owned by the capture thread.
  std::optional<KinectFrame> pending_rgb, pending_depth;
  KinectTickUnwrapper ticks;
  DeviceClockMapper device_clock;
  Timestamp device_to_host = 0;     // the mapper's current offset (host − device), ns
  Timestamp last_pair_stamp = 0;    // t_rgb of the last queued pair: stamps only go forwards
  bool got_depth_this_round = false;
  std::chrono::steady_clock::time_point last_image;

  mutable std::mutex stats_mutex;
  KinectStats stats;
  std::optional<DeviceError> failure;  // set by the capture thread, under stats_mutex

  Impl(const KinectOptions& o, const HostClock& c) : options(o), clock(c), frames(o.queue_capacity) {}

  static Impl* self(freenect_device* d) { return static_cast<Impl*>(freenect_get_user(d)); }

  static void on_depth(freenect_device* d, void* data, std::uint32_t ts) {
    Impl* s = self(d);
    KinectFrame f;
    f.t_depth = s->device_ns(ts);  // device time until the pair is formed
    f.device_depth = ts;
    f.raw_depth = cv::Mat(480, 640, CV_16UC1);
    std::memcpy(f.raw_depth.data, data, 640 * 480 * sizeof(std::uint16_t));
    {
      std::lock_guard<std::mutex> lock(s->stats_mutex);
      ++s->stats.depth_images;
    }
    s->got_depth_this_round = true;
    s->last_image = std::chrono::steady_clock::now();
    s->offer(std::move(f), /*is_depth=*/true);
  }

  static void on_video(freenect_device* d, void* data, std::uint32_t ts) {
    Impl* s = self(d);
    KinectFrame f;
    f.t_rgb = s->device_ns(ts);
    f.device_rgb = ts;
    const cv::Mat rgb(480, 640, CV_8UC3, data);  // libfreenect's RGB order
    cv::cvtColor(rgb, f.bgr, cv::COLOR_RGB2BGR);
    {
      std::lock_guard<std::mutex> lock(s->stats_mutex);
      ++s->stats.rgb_images;
    }
    s->last_image = std::chrono::steady_clock::now();
    s->offer(std::move(f), /*is_depth=*/false);
  }

  /// An image's device time in ns (both streams share the 60 MHz counter); updates the device-to-host offset,
  /// which follows the least-delayed arrival, so that neither USB buffering nor a busy machine moves the stamps.
  Timestamp device_ns(std::uint32_t ts) {
    const Timestamp d = ticks.unwrap_ns(ts);
    device_to_host = device_clock.map(d, clock.now()) - d;
    return d;
  }

  /// Pairs the newest colour and depth images when their device times are within max_pair_gap (exact: no host
  /// scheduling enters); otherwise the older of the two can no longer find a closer partner and is dropped. Both
  /// stamps of a pair are mapped with one offset, so their gap on the host clock is the device's.
  void offer(KinectFrame f, bool is_depth) {
    (is_depth ? pending_depth : pending_rgb) = std::move(f);
    if (!pending_rgb || !pending_depth) return;
    const Timestamp gap = pending_rgb->t_rgb - pending_depth->t_depth;
    const Timestamp max_gap = std::chrono::duration_cast<std::chrono::nanoseconds>(options.max_pair_gap).count();
    if (std::abs(gap) <= max_gap) {
      KinectFrame pair = std::move(*pending_rgb);
      // The offset only falls when a sample arrives faster than any before; a fall larger than a frame period
      // (a long stall at start-up) must still not send a stamp backwards.
      const Timestamp shift = std::max<Timestamp>(device_to_host, last_pair_stamp + 1 - pair.t_rgb);
      pair.t_rgb += shift;
      pair.t_depth = pending_depth->t_depth + shift;
      last_pair_stamp = pair.t_rgb;
      pair.device_depth = pending_depth->device_depth;
      pair.raw_depth = std::move(pending_depth->raw_depth);
      pending_rgb.reset();
      pending_depth.reset();
      const bool dropped = frames.push(std::move(pair));
      std::lock_guard<std::mutex> lock(stats_mutex);
      ++stats.frames;
      if (dropped) ++stats.dropped;
    } else {
      (gap < 0 ? pending_rgb : pending_depth).reset();
      std::lock_guard<std::mutex> lock(stats_mutex);
      ++stats.unpaired;
    }
  }

  void read_accelerometer() {
    if (freenect_update_tilt_state(dev) < 0) return;
    freenect_raw_tilt_state* st = freenect_get_tilt_state(dev);
    if (!st) return;
    KinectAccelSample a;
    a.t = clock.now();
    a.raw[0] = st->accelerometer_x;
    a.raw[1] = st->accelerometer_y;
    a.raw[2] = st->accelerometer_z;
    double x, y, z;
    freenect_get_mks_accel(st, &x, &y, &z);
    a.accel = Vec3(x, y, z);
    accel.push(a);
    std::lock_guard<std::mutex> lock(stats_mutex);
    ++stats.accel_samples;
  }

  void fail(DeviceError e) {
    {
      std::lock_guard<std::mutex> lock(stats_mutex);
      if (!failure) failure = std::move(e);
    }
    frames.close();
  }

  void run() {
    last_image = std::chrono::steady_clock::now();
    bool accel_ok;
    {
      std::lock_guard<std::mutex> lock(stats_mutex);
      accel_ok = options.accelerometer && stats.accelerometer_available;
    }
    while (!stop_requested.load()) {
      timeval timeout{0, 100000};
      got_depth_this_round = false;
      const int r = freenect_process_events_timeout(ctx, &timeout);
      if (r < 0) {
        fail(DeviceError(DeviceError::Kind::Unplugged,
                         "Kinect: libfreenect stopped delivering (freenect_process_events returned " +
                             std::to_string(r) + "): unplugged, or the end of a fakenect recording"));
        return;
      }
      if (got_depth_this_round && accel_ok) read_accelerometer();
      if (std::chrono::steady_clock::now() - last_image > options.stall_timeout) {
        fail(DeviceError(DeviceError::Kind::Unplugged,
                         "Kinect: no image for " + std::to_string(options.stall_timeout.count()) +
                             " ms: unplugged, or its power supply is off"));
        return;
      }
    }
  }

  void close_device() {
    if (dev) {
      freenect_stop_depth(dev);
      freenect_stop_video(dev);
      freenect_close_device(dev);
      dev = nullptr;
    }
    if (ctx) {
      freenect_shutdown(ctx);
      ctx = nullptr;
    }
  }
};

KinectSource::KinectSource(const KinectOptions& options, const HostClock& clock)
    : impl_(std::make_unique<Impl>(options, clock)) {
  std::string error;
  if (!options.IsValid(&error)) throw DeviceError(DeviceError::Kind::BadSettings, "Kinect: " + error);
  Impl& s = *impl_;
  if (freenect_init(&s.ctx, nullptr) < 0) {
    s.ctx = nullptr;
    throw DeviceError(DeviceError::Kind::Io, "Kinect: libfreenect could not initialise USB (libusb); is /dev/bus/usb "
                                             "available (containers need it passed through)?");
  }
  freenect_set_log_level(s.ctx, FREENECT_LOG_FATAL);
  const int n = freenect_num_devices(s.ctx);
  if (n < 0) {
    s.close_device();
    throw DeviceError(DeviceError::Kind::Io, "Kinect: libfreenect could not list USB devices (error " +
                                                 std::to_string(n) + ")");
  }
  if (n <= options.device_index) {
    s.close_device();
    throw DeviceError(DeviceError::Kind::NotFound,
                      "Kinect: no device " + std::to_string(options.device_index) + " (libfreenect sees " +
                          std::to_string(n) + " Kinect" + (n == 1 ? "" : "s") +
                          "): is it plugged in and on its own power supply? `lsusb | grep 045e:02ae` should list it");
  }
  freenect_select_subdevices(s.ctx, static_cast<freenect_device_flags>(FREENECT_DEVICE_MOTOR | FREENECT_DEVICE_CAMERA));
  if (freenect_open_device(s.ctx, &s.dev, options.device_index) < 0) {
    // Some models (1473, Kinect for Windows) expose no motor/accelerometer without audio firmware: camera only.
    freenect_select_subdevices(s.ctx, FREENECT_DEVICE_CAMERA);
    s.stats.accelerometer_available = false;
    if (freenect_open_device(s.ctx, &s.dev, options.device_index) < 0) {
      s.dev = nullptr;
      s.close_device();
      throw DeviceError(DeviceError::Kind::Busy,
                        "Kinect " + std::to_string(options.device_index) +
                            ": cannot open it: busy (another program, or the kernel's gspca_kinect driver, holds "
                            "it) or no permission (udev rules for 045e:02ae)");
    }
  }
  freenect_set_user(s.dev, &s);
  freenect_set_depth_callback(s.dev, &Impl::on_depth);
  freenect_set_video_callback(s.dev, &Impl::on_video);
  if (freenect_set_depth_mode(s.dev, freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_DEPTH_11BIT)) < 0 ||
      freenect_set_video_mode(s.dev, freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_VIDEO_RGB)) < 0 ||
      freenect_start_depth(s.dev) < 0 || freenect_start_video(s.dev) < 0) {
    s.close_device();
    throw DeviceError(DeviceError::Kind::Io, "Kinect: cannot start the 640x480 RGB and 11-bit depth streams");
  }
  s.thread = std::thread([&s] { s.run(); });
}

KinectSource::~KinectSource() { stop(); }

void KinectSource::stop() {
  Impl& s = *impl_;
  s.stop_requested = true;
  if (s.thread.joinable()) s.thread.join();
  s.frames.close();
  s.close_device();
}

KinectSource::Status KinectSource::next(KinectFrame* out, std::chrono::milliseconds timeout) {
  Impl& s = *impl_;
  std::optional<KinectFrame> f = s.frames.pop(timeout);
  if (!f) {
    if (!s.frames.closed()) return Status::Timeout;
    std::lock_guard<std::mutex> lock(s.stats_mutex);
    if (s.failure) throw *s.failure;
    return Status::Ended;
  }
  f->depth = register_kinect_depth(f->raw_depth, s.options.calibration);
  *out = std::move(*f);
  return Status::Frame;
}

std::size_t KinectSource::take_accel(std::vector<KinectAccelSample>* out) {
  std::size_t n = 0;
  while (std::optional<KinectAccelSample> a = impl_->accel.try_pop()) {
    out->push_back(*a);
    ++n;
  }
  return n;
}

KinectStats KinectSource::stats() const {
  std::lock_guard<std::mutex> lock(impl_->stats_mutex);
  return impl_->stats;
}

const KinectOptions& KinectSource::options() const { return impl_->options; }

}  // namespace vinav::live
