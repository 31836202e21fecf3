// Visual odometry fused with the IMU, end to end (issue 16): simulated worlds (line, ellipse, polygon; camera rate
// and seeds below) and the 300 real fr1_xyz frames with a semi-real IMU (`vinav simulate imu` on their
// groundtruth). For each run: VO ATE, fused ATE at the camera stamps (EKF and AFEKF, absolute and relative
// coupling), NIS mean, NEES of the VO's absolute poses and 1 s relative motions; then the AFEKF-vs-EKF cases
// (process mismatch: IMU noise told 10× smaller; measurement mismatch: VO covariance 10× too small). Prints one
// table and asserts the claims it prints.
//
// Worlds are made with the built `vinav` under ./fusion_vo_worlds (kept between runs). VINAV_FUSION_WORLDS
// overrides the set ("polygon:1:1,line:30:2" = path:camera_hz:seed; "fr1:1" = fr1_xyz with IMU seed 1);
// VINAV_FUSION_CACHE=1 reuses each run's VO results (vo_frames.txt) instead of running the VO again.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli_runner.h"
#include "test_utils.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/eval/run/fusion_run.h"
#include "vinav/eval/run/vo_consistency.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

namespace fs = std::filesystem;

struct World {
  std::string path;  ///< line | ellipse | polygon | fr1
  int hz = 1;
  int seed = 1;
  std::string name() const { return path == "fr1" ? "fr1_xyz_imu" + std::to_string(seed) : path + "_" + std::to_string(hz) + "hz_s" + std::to_string(seed); }
};

std::vector<World> worlds_from_env() {
  const char* e = std::getenv("VINAV_FUSION_WORLDS");
  std::string spec = e ? e : "";
  if (spec.empty()) {
    for (const char* p : {"line", "ellipse", "polygon"})
      for (int s = 1; s <= 3; ++s) spec += std::string(spec.empty() ? "" : ",") + p + ":1:" + std::to_string(s);
    spec += ",fr1:1";  // the README's table; more seeds and 30 Hz worlds through VINAV_FUSION_WORLDS
  }
  std::vector<World> out;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    World w;
    std::stringstream is(item);
    std::string a, b, c;
    std::getline(is, a, ':'), std::getline(is, b, ':'), std::getline(is, c, ':');
    w.path = a;
    if (a == "fr1") {
      w.hz = 30, w.seed = std::stoi(b);
    } else {
      w.hz = std::stoi(b), w.seed = std::stoi(c);
    }
    out.push_back(w);
  }
  return out;
}

fs::path config_file(const std::string& rel) { return test::data_path("../../config/" + rel); }

// ---- VO results cache (one line per frame; only what fusion and NEES read) ----
void put(std::ostream& o, const Pose& T) {
  o << ' ' << T.q.x() << ' ' << T.q.y() << ' ' << T.q.z() << ' ' << T.q.w() << ' ' << T.p.x() << ' ' << T.p.y() << ' '
    << T.p.z();
}
void put(std::ostream& o, const Mat6& C) {
  for (int i = 0; i < 36; ++i) o << ' ' << C(i);
}
Pose get_pose(std::istream& in) {
  double x, y, z, w, a, b, c;
  in >> x >> y >> z >> w >> a >> b >> c;
  return Pose(Quat(w, x, y, z), Vec3(a, b, c));
}
Mat6 get_cov(std::istream& in) {
  Mat6 C;
  for (int i = 0; i < 36; ++i) in >> C(i);
  return C;
}

void save_frames(const fs::path& file, const std::vector<VoFrameResult>& frames) {
  std::ofstream o(file);
  o << std::setprecision(17);
  for (const VoFrameResult& f : frames) {
    o << f.t << ' ' << static_cast<int>(f.absolute.status) << ' ' << f.has_relative << ' ' << f.relative.t_ref;
    put(o, Pose(f.absolute.q, f.absolute.p));
    put(o, f.absolute.cov);
    put(o, Pose(f.relative.q, f.relative.p));
    put(o, f.relative.cov);
    o << ' ' << f.link.keyframe << ' ' << f.link.becomes_keyframe;
    put(o, f.link.T_kf_c);
    put(o, f.link.cov_kf_c);
    o << '\n';
  }
}

std::vector<VoFrameResult> load_frames(const fs::path& file) {
  std::vector<VoFrameResult> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream is(line);
    VoFrameResult f;
    int status;
    is >> f.t >> status >> f.has_relative >> f.relative.t_ref;
    f.absolute.status = static_cast<PoseMeasurement::Status>(status);
    f.absolute.t_ref = f.absolute.t_cur = f.relative.t_cur = f.t;
    const Pose a = get_pose(is);
    f.absolute.q = a.q, f.absolute.p = a.p;
    f.absolute.cov = get_cov(is);
    const Pose r = get_pose(is);
    f.relative.q = r.q, f.relative.p = r.p;
    f.relative.cov = get_cov(is);
    is >> f.link.keyframe >> f.link.becomes_keyframe;
    f.link.T_kf_c = get_pose(is);
    f.link.cov_kf_c = get_cov(is);
    out.push_back(f);
  }
  return out;
}

/// A run's inputs: the data set folder, its IMU log, calibration and groundtruth (T_w_c).
struct Inputs {
  fs::path dataset, imu;
  CameraImuCalibration calibration;
  std::vector<StampedPose> groundtruth;
};

Inputs make_inputs(const World& w, const fs::path& root) {
  Inputs in;
  const fs::path dir = root / w.name();
  if (w.path == "fr1") {
    in.dataset = test::shared_data_path("tum_fr1_xyz");
    fs::create_directories(dir);
    in.imu = dir / "imu.csv";
    if (!fs::exists(in.imu)) {
      const auto r = test::run_vinav("simulate imu --trajectory " + (in.dataset / "groundtruth.txt").string() +
                                         " --seed " + std::to_string(w.seed) + " --out " + in.imu.string(),
                                     "fusion_acc");
      EXPECT_EQ(r.status, 0) << r.err;
    }
    // Without --calibration the semi-real IMU's body is the camera: T_b_c = identity.
  } else {
    in.dataset = dir;
    in.imu = dir / "imu.csv";
    if (!fs::exists(dir / "groundtruth.txt")) {
      const auto r = test::run_vinav("simulate world --scenario " + w.path + " --camera-hz " + std::to_string(w.hz) +
                                         " --seed " + std::to_string(w.seed) + " --quiet --out " + dir.string(),
                                     "fusion_acc");
      EXPECT_EQ(r.status, 0) << r.err;
    }
    in.calibration = load_calibration(dir / "calibration.yaml");
  }
  in.groundtruth = read_tum_trajectory(in.dataset / "groundtruth.txt").poses;
  return in;
}

std::vector<VoFrameResult> run_vo(const Inputs& in, const fs::path& dir) {
  const fs::path cache = dir / "vo_frames.txt";
  const char* use_cache = std::getenv("VINAV_FUSION_CACHE");
  if (use_cache && std::string(use_cache) == "1" && fs::exists(cache)) return load_frames(cache);
  RunConfig o = default_run_config("default");
  o.dataset = in.dataset;
  o.pipeline.camera = load_camera(config_file("cameras/tum_fr1.yaml"));
  const VoRunResult r = run_visual_odometry(o);
  fs::create_directories(dir);
  save_frames(cache, r.frames);
  return r.frames;
}

std::vector<StampedPose> good_poses(const std::vector<VoFrameResult>& frames) {
  std::vector<StampedPose> out;
  for (const auto& f : frames)
    if (f.ok()) out.push_back(StampedPose{f.t, f.absolute.q, f.absolute.p});
  return out;
}

double ate_cm(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est) {
  return 100.0 * compute_ate(gt, est, AlignMode::SE3, 0.02).trans.rmse;
}

/// One fused run through the same call `vinav run` makes.
struct Fused {
  double ate_cm = 0, nis = 0, lambda = 1;
};

struct Variant {
  std::string name;
  CouplingOptions::Mode coupling = CouplingOptions::Mode::Absolute;
  FadingOptions::Mode fading = FadingOptions::Mode::Off;
  double q_scale = 1.0;       ///< process mismatch: 0.01 = IMU noise told 10× smaller (σ), Q 100× smaller
  double r_scale = 1.0;       ///< measurement mismatch: 0.01 = VO σ told 10× smaller
};

/// VINAV_FUSION_SCALE: a variance factor on top of the VO's own (for trying factors without re-running the VO).
double extra_scale() {
  const char* e = std::getenv("VINAV_FUSION_SCALE");
  return e ? std::atof(e) : 1.0;
}

Fused fuse(const Inputs& in, const std::vector<VoFrameResult>& frames, const Variant& v, const fs::path& out) {
  FusionOptions fo;
  fo.filter.imu = load_imu(config_file("imus/xsens_mti.yaml"));
  fo.filter.fading.mode = v.fading;
  fo.filter.q_scale = v.q_scale;
  fo.coupling.mode = v.coupling;
  fo.coupling.td_s = in.calibration.td_s;
  RunConfig cli = default_run_config();
  cli.imu = in.imu;
  cli.pipeline.fusion = fo;
  cli.pipeline.imu = fo.filter.imu;
  cli.pipeline.calibration = in.calibration;
  sync_run_config(cli);
  std::vector<PoseMeasurement> m;
  for (const VoFrameResult& f : frames) {
    if (v.coupling == CouplingOptions::Mode::Relative) {
      if (f.ok() && f.has_relative) m.push_back(f.relative);
    } else {
      m.push_back(f.absolute);
    }
    // Every VO covariance is linear in the frame-to-keyframe ones, so a variance factor scales them all alike.
    if (!m.empty()) m.back().cov *= v.r_scale * extra_scale();
  }
  const FusionRunSummary s = run_fusion(cli, out, &m);
  Fused r;
  r.ate_cm = ate_cm(in.groundtruth, read_tum_trajectory(out / "fused_frames.tum").poses);
  r.nis = s.nis_mean;
  r.lambda = s.lambda_mean;
  return r;
}

struct Row {
  World world;
  double vo_ate = 0;
  VoConsistency nees, nees_before;
  std::vector<Fused> fused;  ///< per variant
};

const std::vector<Variant>& variants() {
  static const std::vector<Variant> v = {
      {"EKF abs", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Off},
      {"EKF rel", CouplingOptions::Mode::Relative, FadingOptions::Mode::Off},
      {"AFEKF abs", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Single},
      {"EKF abs Q/100", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Off, 0.01},
      {"AFEKF abs Q/100", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Single, 0.01},
      {"EKF abs R/100", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Off, 1.0, 0.01},
      {"AFEKF abs R/100", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Single, 1.0, 0.01},
  };
  return v;
}

TEST(FusionVoAccuracy, Table) {
  const fs::path root = fs::absolute("fusion_vo_worlds");
  std::vector<Row> rows;
  for (const World& w : worlds_from_env()) {
    const Inputs in = make_inputs(w, root);
    const fs::path dir = root / w.name();
    Row row;
    row.world = w;
    const std::vector<VoFrameResult> frames = run_vo(in, dir);
    row.vo_ate = ate_cm(in.groundtruth, good_poses(frames));
    row.nees = vo_consistency(frames, in.groundtruth, 1.0);
    row.nees_before = vo_consistency(frames, in.groundtruth, 1.0, 1.0, 0.05, true);
    std::printf("  %s keyframes taken as exact (the covariance before the chain): NEES abs %.1f rel %.1f\n",
                w.name().c_str(), row.nees_before.absolute.mean, row.nees_before.relative.mean);
    for (const Variant& v : variants()) {
      std::string tag = v.name;
      for (char& c : tag) c = (c == ' ' || c == '/') ? '_' : c;
      row.fused.push_back(fuse(in, frames, v, dir / ("run_" + tag)));
    }
    std::printf("%-18s VO %.2f cm | NEES abs %.2f (%.0f %% in band) rel 1 s %.2f (%.0f %%) |", w.name().c_str(),
                row.vo_ate, row.nees.absolute.mean, 100 * row.nees.absolute.inside_band, row.nees.relative.mean,
                100 * row.nees.relative.inside_band);
    for (size_t i = 0; i < variants().size(); ++i)
      std::printf(" %s %.2f cm NIS %.2f%s |", variants()[i].name.c_str(), row.fused[i].ate_cm, row.fused[i].nis,
                  variants()[i].fading == FadingOptions::Mode::Off ? "" : (" λ " + std::to_string(row.fused[i].lambda).substr(0, 4)).c_str());
    std::printf("\n");
    std::fflush(stdout);
    rows.push_back(row);
  }
  ASSERT_FALSE(rows.empty());

  // Claims. Simulated worlds: the variance factor in VoOptions was estimated there (mean 1 s relative NEES = 6).
  double sim_rel = 0, sim_abs = 0, real_rel = 0, real_abs = 0, before_rel = 0;
  int n_sim = 0, n_real = 0;
  for (const Row& r : rows) {
    before_rel += r.nees_before.relative.mean / r.nees.relative.mean / rows.size();
    if (r.world.path == "fr1") {
      real_rel += r.nees.relative.mean, real_abs += r.nees.absolute.mean, ++n_real;
    } else {
      sim_rel += r.nees.relative.mean, sim_abs += r.nees.absolute.mean, ++n_sim;
    }
  }
  if (n_sim > 0) {
    sim_rel /= n_sim, sim_abs /= n_sim;
    std::printf("CLAIM simulated worlds (%d): mean VO NEES, 1 s relative %.2f, absolute %.2f (6 = consistent)\n", n_sim,
                sim_rel, sim_abs);
    EXPECT_GT(sim_rel, 4.5);
    EXPECT_LT(sim_rel, 8.0);
  }
  if (n_real > 0) {
    real_rel /= n_real, real_abs /= n_real;
    std::printf("CLAIM fr1_xyz (%d runs): mean VO NEES, 1 s relative %.1f, absolute %.1f: the simulated factor does "
                "NOT transfer to the real frames (over-confident)\n", n_real, real_rel, real_abs);
    EXPECT_GT(real_rel, 8.0);
  }
  std::printf("CLAIM the keyframe chain lowers the 1 s relative NEES %.0fx against keyframes taken as exact\n",
              before_rel);
  EXPECT_GT(before_rel, 1.5);
  // Relative coupling (EKF) on the loops (ellipse, polygon: ≥ 40 epochs): fused ATE below VO's in every run.
  for (const Row& r : rows) {
    if (r.world.path != "ellipse" && r.world.path != "polygon") continue;
    const Fused& rel = r.fused[1];
    EXPECT_LT(rel.ate_cm, r.vo_ate) << r.world.name() << ": EKF relative " << rel.ate_cm << " cm, VO " << r.vo_ate;
    EXPECT_GT(rel.nis, 4.5) << r.world.name();
    EXPECT_LT(rel.nis, 12.0) << r.world.name();
  }
}

}  // namespace
}  // namespace vinav
