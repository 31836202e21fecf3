// The run configuration: VO presets, the loader that layers defaults, pipeline file, data set files and flags.
#include "vinav/eval/config/run_config.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "vinav/eval/config/config_reader.h"
#include "vinav/sensors/field_check.h"

namespace vinav {

std::vector<std::string> vo_method_names() { return {"default", "paper", "sift", "orb", "sift-f2f", "radial"}; }

bool apply_vo_method(const std::string& name, FeatureOptions* f, VoOptions* vo) {
  if (name == "default" || name == "sift" || name == "orb" || name == "radial") {
    f->method = name;
    vo->mode = VoMode::FrameToKeyframe;
    vo->refine = true;
    vo->ransac.refit.method = AbsoluteOrientationMethod::ClosedForm;
  } else if (name == "paper") {
    f->method = "paper";
    vo->mode = VoMode::FrameToFrame;
    vo->refine = false;
    vo->ransac.refit.method = AbsoluteOrientationMethod::PaperAdjustment;
  } else if (name == "sift-f2f") {
    f->method = "sift";
    vo->mode = VoMode::FrameToFrame;
    vo->refine = false;
    vo->ransac.refit.method = AbsoluteOrientationMethod::ClosedForm;
  } else {
    return false;
  }
  return true;
}

const char* to_string(FusionInit init) {
  switch (init) {
    case FusionInit::Static: return "static";
    case FusionInit::FirstFix: return "first-fix";
    case FusionInit::Level: return "level";
    case FusionInit::Batch: return "batch";
    case FusionInit::Auto: break;
  }
  return "auto";
}

bool parse_fusion_init(const std::string& text, FusionInit* init) {
  for (FusionInit i : {FusionInit::Auto, FusionInit::Static, FusionInit::FirstFix, FusionInit::Level, FusionInit::Batch})
    if (text == to_string(i)) {
      *init = i;
      return true;
    }
  return false;
}

bool GraphRunOptions::IsValid(std::string* error) const {
  // Spelt as the flags: these options come from the command line only.
  return FieldCheck(error)
      .rule("--smoother", smoother.empty() || window() || batch(),
            "expected window, batch or both, got '" + smoother + "'")
      .integer("--window-size", window_size, 2)
      .number("--td-sigma", td_sigma_s, Bounds::positive())
      .rule("--graph-huber", huber_probability == -1.0 || (huber_probability >= 0 && huber_probability < 1),
            "expected a probability in [0, 1) (0: no robust loss)")
      .rule("--estimate-td", !estimate_td || !smoother.empty(), "needs --smoother window, batch or both")
      .ok();
}

bool RunConfig::IsValid(std::string* error) const {
  const bool windows_ok = std::all_of(drop_frames.begin(), drop_frames.end(), [](const TimeWindow& w) {
    return std::isfinite(w.t0_s) && std::isfinite(w.t1_s) && w.t0_s >= 0 && w.t1_s >= w.t0_s;
  });
  // Each module's reason under its section's key ("vo.ransac.confidence: ..."); graph's names its flags itself.
  return FieldCheck(error)
      .member("camera", pipeline.camera)
      .member("features", pipeline.features)
      .member("vo", pipeline.vo)
      .member("fusion", pipeline.fusion)
      .member("alignment", pipeline.alignment)
      .integer("max_frames", max_frames, 0)
      .number("pose_sigma_m", pose_sigma_m, Bounds::positive())
      .number("pose_sigma_deg", pose_sigma_deg, Bounds::positive())
      .number("init_span_s", init_span_s, Bounds::positive())
      .rule("init", init != FusionInit::Batch || poses.empty(),
            "the batch start is for visual odometry (fixes start from the first fix)")
      .rule("drop_frames", windows_ok, "each window needs 0 <= t0 <= t1")
      .member("", graph)
      .rule("poses", poses.empty() || !imu.empty(), "pose fixes are fused with an IMU log: no imu given")
      .rule("poses", poses.empty() || dataset.empty(), "fuse either the visual odometry (dataset) or fixes (poses)")
      .ok();
}

void sync_run_config(RunConfig& c) {
  PipelineConfig& p = c.pipeline;
  p.fusion.filter.imu = p.imu;
  p.fusion.coupling.T_b_c = p.calibration.T_b_c;
  p.fusion.coupling.td_s = p.calibration.td_s;
}

RunConfig default_run_config(const std::string& method) {
  RunConfig c;
  c.method = method;
  if (!apply_vo_method(method, &c.pipeline.features, &c.pipeline.vo))
    throw std::invalid_argument("unknown method '" + method + "'");
  sync_run_config(c);
  return c;
}

namespace {

bool known_method(const std::string& m) {
  for (const auto& n : vo_method_names())
    if (n == m) return true;
  return false;
}

/// Steps 1-2: the preset and the pipeline file; which sensor sections the file set.
struct FileSections {
  bool camera = false, imu = false, calibration = false;
};

FileSections read_pipeline_file(const RunConfigFiles& files, RunConfig& c) {
  ConfigReader r = ConfigReader::open(files.pipeline);
  r.get("method", c.method, vo_method_names());
  if (!files.method.empty()) c.method = files.method;
  PipelineConfig& p = c.pipeline;
  p.sources.push_back(files.pipeline);
  apply_vo_method(c.method, &p.features, &p.vo);
  FileSections s{r.has("camera"), r.has("imu"), r.has("calibration")};
  read_pipeline(r, p);
  r.finish();
  c.sources.push_back({"config", files.pipeline, "--config"});
  for (size_t i = 1; i < p.sources.size(); ++i) c.sources.push_back({"config_include", p.sources[i], "--config"});
  if (s.camera) c.sources.push_back({"camera", files.pipeline, "--config"});
  if (s.imu) c.sources.push_back({"imu_noise", files.pipeline, "--config"});
  if (s.calibration) c.sources.push_back({"calibration", files.pipeline, "--config"});
  return s;
}

}  // namespace

RunConfig load_run_config(const RunConfigFiles& files, const std::function<void(RunConfig&)>& apply_flags) {
  namespace fs = std::filesystem;
  if (!files.method.empty() && !known_method(files.method))
    throw std::invalid_argument("unknown --method '" + files.method + "'");
  RunConfig c;
  c.dataset = files.dataset;
  PipelineConfig& p = c.pipeline;
  // 1-2: defaults, preset, pipeline file.
  FileSections set;
  if (!files.pipeline.empty()) {
    set = read_pipeline_file(files, c);
  } else {
    c.method = files.method.empty() ? "default" : files.method;
    apply_vo_method(c.method, &p.features, &p.vo);
  }
  c.has_camera = set.camera;
  c.has_calibration = set.calibration;
  // 3: the data set describes itself, where the pipeline file is silent.
  if (!files.dataset.empty()) {
    const fs::path camera = files.dataset / "camera.yaml", imu = files.dataset / "imu.yaml",
                   calibration = files.dataset / "calibration.yaml";
    if (!set.camera && fs::is_regular_file(camera)) {
      p.camera = load_camera(camera);
      c.has_camera = true;
      c.sources.push_back({"camera", camera, "data set"});
    }
    if (!set.imu && fs::is_regular_file(imu)) {
      p.imu = load_imu(imu);
      c.sources.push_back({"imu_noise", imu, "data set"});
    }
    if (!set.calibration && fs::is_regular_file(calibration)) {
      p.calibration = load_calibration(calibration);
      c.has_calibration = true;
      c.sources.push_back({"calibration", calibration, "data set"});
    }
  }
  // 4: files named on the command line.
  if (!files.camera.empty()) {
    p.camera = load_camera(files.camera);
    c.has_camera = true;
    c.sources.push_back({"camera", files.camera, "--camera"});
  }
  if (!files.imu_noise.empty()) {
    p.imu = load_imu(files.imu_noise);
    c.sources.push_back({"imu_noise", files.imu_noise, "--imu-config"});
  }
  if (files.calibration == "identity") {
    p.calibration = CameraImuCalibration{};
    c.has_calibration = true;
    c.sources.push_back({"calibration", {}, "identity (--calibration identity)"});
  } else if (!files.calibration.empty()) {
    p.calibration = load_calibration(files.calibration);
    c.has_calibration = true;
    c.sources.push_back({"calibration", files.calibration, "--calibration"});
  }
  if (!files.method.empty()) apply_vo_method(files.method, &p.features, &p.vo);  // beats the file's keys
  if (!c.has_camera) c.sources.push_back({"camera", {}, "default (" + p.camera.name + ", no distortion)"});
  // 5: the command line's values.
  if (apply_flags) apply_flags(c);
  sync_run_config(c);
  std::string why;
  if (!c.IsValid(&why)) throw std::invalid_argument(why);
  if ((c.fuses_vo() || files.live_imu) && !c.has_calibration)
    throw std::invalid_argument(
        "key 'calibration' (T_b_c, td_s) is needed to fuse the visual odometry with an IMU, and none was given: not "
        "in " + (files.pipeline.empty() ? std::string("--config") : files.pipeline.string()) +
        (files.dataset.empty() ? std::string() : ", no " + (files.dataset / "calibration.yaml").string()) +
        "; give --calibration FILE, or --calibration identity for a camera at the IMU");
  return c;
}

TimeWindow parse_time_window(const std::string& text) {
  const auto colon = text.find(':');
  auto bad = [&](const std::string& why) {
    return std::invalid_argument("--drop-frames '" + text + "': " + why + " (expected T0:T1, seconds from the first frame)");
  };
  if (colon == std::string::npos) throw bad("no ':'");
  TimeWindow w;
  try {
    size_t used0 = 0, used1 = 0;
    const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
    w.t0_s = std::stod(a, &used0);
    w.t1_s = std::stod(b, &used1);
    if (used0 != a.size() || used1 != b.size()) throw bad("not a number");
  } catch (const std::logic_error&) {
    throw bad("not a number");
  }
  if (!(std::isfinite(w.t0_s) && std::isfinite(w.t1_s)) || w.t0_s < 0 || w.t1_s < w.t0_s)
    throw bad("needs 0 <= T0 <= T1");
  return w;
}

}  // namespace vinav
