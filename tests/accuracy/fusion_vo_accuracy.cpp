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

#include <algorithm>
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
#include "vinav/eval/config/run_config.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/eval/run/fusion_run.h"
#include "vinav/eval/run/vo_consistency.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/interpolation.h"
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
      // Above 1 Hz rendering dominates: 15 s of the path (450 frames at 30 Hz), not one whole pass.
      const std::string duration = w.hz > 1 ? " --duration 15" : "";
      const auto r = test::run_vinav("simulate world --scenario " + w.path + " --camera-hz " + std::to_string(w.hz) +
                                         duration + " --seed " + std::to_string(w.seed) + " --quiet --out " +
                                         dir.string(),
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

/// The configuration `vinav run --dataset --imu --config PIPE` builds for a world (PIPE: tum_fr1 camera, xsens_mti IMU,
/// the world's calibration), with the variant's filter and coupling.
RunConfig fusion_config(const Inputs& in, const Variant& v) {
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
  return cli;
}

Fused fuse(const Inputs& in, const std::vector<VoFrameResult>& frames, const Variant& v, const fs::path& out) {
  const RunConfig cli = fusion_config(in, v);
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
  // Relative coupling (EKF) on the 1 Hz loops (ellipse, polygon: ≥ 40 epochs): fused ATE below VO's in every run.
  // Not claimed at 30 Hz: there the measured relative EKF is above VO (polygon seed 1: 2.47 vs 1.94 cm).
  for (const Row& r : rows) {
    if (r.world.hz != 1 || (r.world.path != "ellipse" && r.world.path != "polygon")) continue;
    const Fused& rel = r.fused[1];
    EXPECT_LT(rel.ate_cm, r.vo_ate) << r.world.name() << ": EKF relative " << rel.ate_cm << " cm, VO " << r.vo_ate;
    EXPECT_GT(rel.nis, 4.5) << r.world.name();
    EXPECT_LT(rel.nis, 12.0) << r.world.name();
  }
}

/// Position error (m) of est (camera poses, aligned by `a`) at each groundtruth stamp in [t0, t1] (interpolated).
std::vector<double> errors_between(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est,
                                   const Alignment& a, Timestamp t0, Timestamp t1) {
  std::vector<double> out;
  for (const StampedPose& g : gt) {
    if (g.t < t0 || g.t > t1) continue;
    const auto e = interpolate_pose(est, g.t, 50'000'000);
    if (e) out.push_back((apply_alignment(a, {*e}).front().p - g.p).norm());
  }
  return out;
}

double max_of(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

/// The IMU-rate body trajectory of a run folder as camera poses T_w_c = T_w_b · T_b_c.
std::vector<StampedPose> fused_camera(const fs::path& run, const Pose& T_b_c) {
  std::vector<StampedPose> out = read_tum_trajectory(run / "fused.tum").poses;
  for (StampedPose& s : out) s = to_stamped(s.t, to_pose(s) * T_b_c);
  return out;
}

// A visual outage (issue 16): 5 s of the 1 Hz polygon (seed 1) without frames (RunConfig::drop_frames, as
// `vinav run --drop-frames 20:25`), fused with the default coupling (auto: relative for VO), EKF. Against the same
// filter given no visual measurement after the outage starts (IMU only from there) and the VO alone. Every
// trajectory is aligned (SE3) on its own frames before the outage, so the error during and after it is what the
// estimate accumulated in it.
TEST(FusionVoAccuracy, VisualOutageIsBridged) {
  const World w{"polygon", 1, 1};
  const fs::path root = fs::absolute("fusion_vo_worlds");
  const Inputs in = make_inputs(w, root);
  const fs::path dir = root / (w.name() + "_outage");
  const TimeWindow outage{20.0, 25.0};
  RunConfig vo_cfg = default_run_config("default");
  vo_cfg.dataset = in.dataset;
  vo_cfg.pipeline.camera = load_camera(config_file("cameras/tum_fr1.yaml"));
  vo_cfg.drop_frames = {outage};
  const VoRunResult vo = run_visual_odometry(vo_cfg);
  ASSERT_GE(vo.dropped_frames, 5);
  const Timestamp t0 = vo.first_frame_t + static_cast<Timestamp>(outage.t0_s * 1e9);
  const Timestamp t1 = vo.first_frame_t + static_cast<Timestamp>(outage.t1_s * 1e9);
  // The frames the VO was given after the outage: the first one, and how many it tracked.
  Timestamp t_after = 0;
  int after = 0, tracked_after = 0;
  for (const VoFrameResult& f : vo.frames)
    if (f.t > t1) {
      if (after++ == 0) t_after = f.t;
      tracked_after += f.ok() ? 1 : 0;
    }
  ASSERT_GT(after, 0);

  Variant v{"EKF auto", CouplingOptions::Mode::Auto, FadingOptions::Mode::Off};
  const RunConfig cfg = fusion_config(in, v);
  const std::vector<PoseMeasurement> all = vo.relative_measurements();
  std::vector<PoseMeasurement> before;
  for (const PoseMeasurement& m : all)
    if (m.t_cur < t0) before.push_back(m);
  const FusionRunSummary fused = run_fusion(cfg, dir / "fused", &all);
  const FusionRunSummary imu_only = run_fusion(cfg, dir / "imu_only", &before);
  EXPECT_EQ(fused.json["coupling"], "relative");

  // Alignment on the frames before the outage (the same filter, the same measurements there: one alignment).
  std::vector<StampedPose> fused_before, vo_before;
  for (const StampedPose& p : fused.fused_frames)
    if (p.t < t0) fused_before.push_back(p);
  const std::vector<StampedPose> vo_poses = good_poses(vo.frames);
  for (const StampedPose& p : vo_poses)
    if (p.t < t0) vo_before.push_back(p);
  const Alignment a_fused = compute_ate(in.groundtruth, fused_before).alignment;
  const Alignment a_vo = compute_ate(in.groundtruth, vo_before).alignment;

  // The IMU-rate trajectories: the filter's state at every stamp, updated or coasting.
  const std::vector<StampedPose> fused_traj = fused_camera(dir / "fused", in.calibration.T_b_c);
  const std::vector<StampedPose> imu_traj = fused_camera(dir / "imu_only", in.calibration.T_b_c);
  const Timestamp t_end = in.groundtruth.back().t;
  const std::vector<double> during = errors_between(in.groundtruth, fused_traj, a_fused, t0, t1);
  const std::vector<double> fused_after = errors_between(in.groundtruth, fused_traj, a_fused, t_after, t_after);
  const std::vector<double> imu_after = errors_between(in.groundtruth, imu_traj, a_fused, t_after, t_after);
  const std::vector<double> fused_rest = errors_between(in.groundtruth, fused_traj, a_fused, t_after, t_end);
  const std::vector<double> imu_rest = errors_between(in.groundtruth, imu_traj, a_fused, t_after, t_end);
  const std::vector<double> vo_rest = errors_between(in.groundtruth, vo_poses, a_vo, t_after, t_end);
  ASSERT_FALSE(during.empty() || fused_after.empty() || imu_after.empty() || fused_rest.empty());
  std::printf("outage %s %.0f-%.0f s (%d frames dropped); after it the VO tracked %d of %d frames; errors (cm):\n"
              "  during the outage (max): fused %.2f, IMU only %.2f\n"
              "  first frame after it (%.1f s): fused %.2f, IMU only %.2f, VO %s\n"
              "  from there to the end (max): fused %.2f, IMU only %.2f, VO %s\n"
              "  fused run: %d epochs, %d applied, %d coasting, NIS mean %.2f\n",
              w.name().c_str(), outage.t0_s, outage.t1_s, vo.dropped_frames, tracked_after, after,
              100 * max_of(during), 100 * max_of(errors_between(in.groundtruth, imu_traj, a_fused, t0, t1)),
              (t_after - vo.first_frame_t) * 1e-9, 100 * fused_after.front(),
              100 * imu_after.front(), tracked_after ? std::to_string(100 * max_of(vo_rest)).c_str() : "lost",
              100 * max_of(fused_rest), 100 * max_of(imu_rest),
              vo_rest.empty() ? "lost" : std::to_string(100 * max_of(vo_rest)).c_str(), fused.epochs, fused.applied,
              fused.coasting, fused.nis_mean);
  // The claims are what was measured (issue 16's target, <= 5 cm at the first frame after the outage with the VO
  // re-localising, is not met: the VO tracks against the keyframes nearest its last pose and has no restart).
  std::printf("CLAIM outage: the filter bridges 5 s on the IMU with a max error of %.1f cm (bound 40 cm); the VO "
              "does not re-localise (%d of %d frames after it tracked), so the fused estimate coasts on the IMU from "
              "there: target <= 5 cm at the first frame after the outage NOT met (%.1f cm)\n",
              100 * max_of(during), tracked_after, after, 100 * fused_after.front());
  EXPECT_LT(max_of(during), 0.40);
  EXPECT_EQ(tracked_after, 0) << "the VO re-localises now: assert the 5 cm target instead";
  // The run goes on: every relative motion reaches the filter; without visual updates it is the IMU-only run.
  EXPECT_EQ(fused.epochs + static_cast<int>(fused.json["counts"]["skipped_measurements"].get<int>()),
            static_cast<int>(all.size()));
  EXPECT_NEAR(max_of(fused_rest), max_of(imu_rest), 1e-6);
}

}  // namespace
}  // namespace vinav
