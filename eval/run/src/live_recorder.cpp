// LiveRecorder: the recording folder's text files, the PNG writer thread and the recording note.
#include "vinav/eval/run/live_recorder.h"

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <thread>

#include "vinav/eval/config/config.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/time.h"

namespace vinav {

cv::Mat depth_to_u16(const cv::Mat& depth_m, double scale) {
  CV_Assert(depth_m.type() == CV_32FC1);
  cv::Mat u16;
  depth_m.convertTo(u16, CV_16U, scale);  // rounds to nearest, saturates at 65535
  return u16;
}

cv::Mat u16_to_depth(const cv::Mat& depth_u16, double scale) {
  CV_Assert(depth_u16.type() == CV_16UC1);
  cv::Mat m;
  depth_u16.convertTo(m, CV_32F, 1.0 / scale);  // as the data-set reader decodes depth PNGs
  return m;
}

namespace {

std::string camera_yaml(const CameraModel& c) {
  return "# The colour camera of a vinav live recording (the depth images are registered to it).\n" + to_yaml(c);
}

std::string calibration_yaml(const CameraImuCalibration& k) {
  const Quat& q = k.T_b_c.q;
  const Vec3& p = k.T_b_c.p;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "# Camera-IMU extrinsic and clock offset of a vinav live recording.\n"
                "T_b_c:\n  q_xyzw: [%.17g, %.17g, %.17g, %.17g]\n  p: [%.17g, %.17g, %.17g]\ntd_s: %.17g\n",
                q.x(), q.y(), q.z(), q.w(), p.x(), p.y(), p.z(), k.td_s);
  return buf;
}

}  // namespace

struct LiveRecorder::Impl {
  // A member of Impl rather than of the anonymous namespace, as in live_pipeline.cpp: a field of Impl (external
  // linkage) may not have a type with internal linkage (-Wsubobject-linkage in a unity build).
  struct PendingFrame {
    Timestamp t_rgb = 0, t_depth = 0;
    cv::Mat bgr, depth;
  };

  std::filesystem::path dir;
  LiveRecorderOptions o;
  mutable std::mutex mutex;  // files, counts, queue
  std::condition_variable cv;
  std::deque<PendingFrame> queue;
  bool stopping = false, finished = false;
  std::ofstream rgb_txt, depth_txt, imu_csv, accel_txt;
  LiveRecorderCounts counts;
  std::optional<InputError> failure;
  std::thread writer;
  nlohmann::json note;

  void write_note(const std::string& state) {
    note["ended"] = state;
    note["frames"] = counts.frames;
    note["frames_dropped"] = counts.frames_dropped;
    note["imu_samples"] = counts.imu_samples;
    note["accelerometer_samples"] = counts.accel_samples;
    write_file_atomically(dir / "recording.json", note.dump(2) + "\n");
  }

  void fail(const std::filesystem::path& file, const std::string& what) {
    if (!failure) failure = InputError(file, 0, what);
  }

  void write_png(const std::filesystem::path& p, const cv::Mat& img) {
    bool ok = false;
    try {
      ok = cv::imwrite(p.string(), img, {cv::IMWRITE_PNG_COMPRESSION, o.png_compression});
    } catch (const cv::Exception& e) {
      ok = false;
    }
    if (!ok) {
      std::lock_guard<std::mutex> lock(mutex);
      fail(p, "cannot write the image");
    }
  }

  void writer_loop() {
    while (true) {
      PendingFrame f;
      {
        std::unique_lock<std::mutex> lock(mutex);
        cv.wait(lock, [&] { return !queue.empty() || stopping; });
        if (queue.empty()) return;
        f = std::move(queue.front());
        queue.pop_front();
      }
      const std::string rgb_name = "rgb/" + format_ns_as_seconds(f.t_rgb) + ".png";
      const std::string depth_name = "depth/" + format_ns_as_seconds(f.t_depth) + ".png";
      write_png(dir / rgb_name, f.bgr);
      write_png(dir / depth_name, f.depth);
      std::lock_guard<std::mutex> lock(mutex);
      // Listed only once both images are complete on disk.
      rgb_txt << format_ns_as_seconds(f.t_rgb) << ' ' << rgb_name << '\n' << std::flush;
      depth_txt << format_ns_as_seconds(f.t_depth) << ' ' << depth_name << '\n' << std::flush;
      if (imu_csv.is_open()) imu_csv.flush();
      if (accel_txt.is_open()) accel_txt.flush();
      if (!rgb_txt || !depth_txt) fail(dir / "rgb.txt", "cannot append to the recording's index files");
      ++counts.frames;
    }
  }
};

LiveRecorder::LiveRecorder(const std::filesystem::path& dir, const LiveRecorderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.dir = dir;
  s.o = options;
  std::error_code ec;
  if (std::filesystem::exists(dir / "rgb.txt", ec))
    throw InputError(dir, 0, "already holds a recording (rgb.txt); choose an empty folder");
  std::filesystem::create_directories(dir / "rgb", ec);
  std::filesystem::create_directories(dir / "depth", ec);
  if (ec) throw InputError(dir, 0, "cannot create the recording folder: " + ec.message());
  write_file_atomically(dir / "camera.yaml", camera_yaml(options.camera));
  write_file_atomically(dir / "calibration.yaml", calibration_yaml(options.calibration));
  auto open = [&](std::ofstream& f, const char* name, const char* header) {
    f.open(dir / name, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError(dir / name, 0, "cannot create");
    f << header << std::flush;
  };
  open(s.rgb_txt, "rgb.txt", "# color images\n# file: 'vinav live --record'\n# timestamp filename\n");
  open(s.depth_txt, "depth.txt", "# depth maps\n# file: 'vinav live --record'\n# timestamp filename\n");
  if (options.imu)
    open(s.imu_csv, "imu.csv",
         "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
         "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n");
  if (options.accelerometer)
    open(s.accel_txt, "accelerometer.txt", "# accelerometer data\n# file: 'vinav live --record'\n# timestamp ax ay az\n");
  s.note["format"] = "TUM RGB-D folder + imu.csv (EuRoC), recorded by vinav live";
  s.note["clock"] = "host clock (software time-stamping), ns since the Unix epoch, both sensors";
  s.write_note("running");
  s.writer = std::thread([&s] { s.writer_loop(); });
}

LiveRecorder::~LiveRecorder() {
  try {
    finish("destroyed without finish()");
  } catch (...) {
  }
}

void LiveRecorder::add_frame(Timestamp t_rgb, const cv::Mat& bgr, Timestamp t_depth, const cv::Mat& depth_u16) {
  CV_Assert(bgr.type() == CV_8UC3 && depth_u16.type() == CV_16UC1);
  Impl& s = *impl_;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    if (s.stopping) return;
    if (s.queue.size() >= s.o.queue) {
      ++s.counts.frames_dropped;
      return;
    }
    s.queue.push_back(Impl::PendingFrame{t_rgb, t_depth, bgr, depth_u16});
  }
  s.cv.notify_one();
}

void LiveRecorder::add_imu(const ImuSample& m) {
  Impl& s = *impl_;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(m.t), m.gyro.x(),
                m.gyro.y(), m.gyro.z(), m.accel.x(), m.accel.y(), m.accel.z());
  std::lock_guard<std::mutex> lock(s.mutex);
  if (!s.imu_csv.is_open()) return;
  s.imu_csv << buf;
  ++s.counts.imu_samples;
}

void LiveRecorder::add_accel(Timestamp t, const Vec3& a) {
  Impl& s = *impl_;
  char buf[160];
  std::snprintf(buf, sizeof buf, " %.9g %.9g %.9g\n", a.x(), a.y(), a.z());
  std::lock_guard<std::mutex> lock(s.mutex);
  if (!s.accel_txt.is_open()) return;
  s.accel_txt << format_ns_as_seconds(t) << buf;
  ++s.counts.accel_samples;
}

void LiveRecorder::finish(const std::string& ended) {
  Impl& s = *impl_;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    if (s.finished) return;
    s.finished = true;
    s.stopping = true;
  }
  s.cv.notify_all();
  if (s.writer.joinable()) s.writer.join();
  s.rgb_txt.close();
  s.depth_txt.close();
  if (s.imu_csv.is_open()) s.imu_csv.close();
  if (s.accel_txt.is_open()) s.accel_txt.close();
  s.write_note(ended);
  if (s.failure) throw *s.failure;
}

LiveRecorderCounts LiveRecorder::counts() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counts;
}

const std::filesystem::path& LiveRecorder::dir() const { return impl_->dir; }

}  // namespace vinav
