// Visual odometry fused with the IMU, end to end (issue 16): simulated worlds (line, ellipse, polygon; camera rate
// and seeds below) and the 300 real fr1_xyz frames with a semi-real IMU (`vinav simulate imu` on their
// groundtruth). For each run: VO ATE, fused ATE at the camera stamps (EKF and AFEKF, absolute and relative
// coupling), NIS mean, NEES of the VO's absolute poses and 1 s relative motions; then the AFEKF-vs-EKF cases
// (process mismatch: IMU noise told 10× smaller; measurement mismatch: VO covariance 10× too small). Prints one
// table and asserts the claims it prints.
//
// Worlds are made with the built `vinav` under ./fusion_vo_worlds (kept between runs). VINAV_FUSION_WORLDS
// overrides the set ("polygon:1:1,line:30:2" = path:camera_hz:seed; "fr1:1" = fr1_xyz with IMU seed 1);
// VINAV_FUSION_CACHE=1 reuses each run's VO results (vo_frames.txt) instead of running the VO again;
// VINAV_FUSION_REL_INTERVAL and VINAV_FUSION_SHARED rebuild the relative motions from them (see below).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "cli_runner.h"
#include "test_utils.h"
#include "vinav/estimation/chi2.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/config/run_config.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/eval/run/fusion_run.h"
#include "vinav/eval/run/vo_consistency.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/frontend/pose_chain.h"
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

// The first line names the format; a cache of another format is not read (the VO runs again).
constexpr const char* kCacheFormat = "# vo_frames 2 (link with depth-field terms)";

void save_frames(const fs::path& file, const std::vector<VoFrameResult>& frames) {
  std::ofstream o(file);
  o << std::setprecision(17) << kCacheFormat << '\n';
  for (const VoFrameResult& f : frames) {
    o << f.t << ' ' << static_cast<int>(f.absolute.status) << ' ' << f.has_relative << ' ' << f.relative.t_ref;
    put(o, to_pose(f.absolute));
    put(o, f.absolute.cov);
    put(o, to_pose(f.relative));
    put(o, f.relative.cov);
    o << ' ' << f.link.keyframe << ' ' << f.link.becomes_keyframe;
    put(o, f.link.T_kf_c);
    put(o, f.link.cov_kf_c);
    o << ' ' << f.link.depth_field.size();
    for (const DepthFieldTerm& d : f.link.depth_field) {
      o << ' ' << d.keyframe;
      for (int i = 0; i < 18; ++i) o << ' ' << d.S(i);
    }
    o << '\n';
  }
}

std::vector<VoFrameResult> load_frames(const fs::path& file) {
  std::vector<VoFrameResult> out;
  std::ifstream in(file);
  std::string line;
  if (!std::getline(in, line) || line != kCacheFormat) return out;
  // Not in the cache, what the VO computes from the links: each frame's own covariance and that of its motion from
  // the last good frame (the chain replayed as the VO built it).
  KeyframeChain chain(VoOptions{}.keyframe_shared_fraction);
  std::optional<ChainLink> last_good;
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
    // Not in the cache: what the VO computes from the link (a segment's root frame has none of its own).
    f.absolute.cov_own = frame_own_covariance(a, f.link, VoOptions{}.keyframe_shared_fraction);
    size_t terms = 0;
    is >> terms;
    f.link.depth_field.resize(terms);
    for (DepthFieldTerm& d : f.link.depth_field) {
      is >> d.keyframe;
      for (int i = 0; i < 18; ++i) is >> d.S(i);
    }
    if (f.ok()) {
      if (f.link.keyframe >= 0 && last_good) {
        ChainLink before_decision = f.link;  // as the VO computes it: before the frame may become a keyframe
        before_decision.becomes_keyframe = -1;
        f.absolute.cov_motion = chain.relative_covariance(*last_good, before_decision);
      }
      if (f.link.becomes_keyframe >= 0) chain.add(f.link, a, f.absolute.cov);
      last_good = f.link;
    }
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
      // Above 1 Hz rendering dominates: 15 s of the loops (450 frames at 30 Hz), not one whole pass; the line's
      // whole path takes 4 s.
      const std::string duration = w.hz > 1 && w.path != "line" ? " --duration 15" : "";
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

/// The camera as `vinav run --dataset` takes it: a simulated world's own camera.yaml (the fr1 intrinsics, the depth
/// error it was rendered with), the TUM fr1 camera file for the real frames.
CameraModel dataset_camera(const Inputs& in) {
  return load_camera(fs::exists(in.dataset / "camera.yaml") ? in.dataset / "camera.yaml"
                                                            : config_file("cameras/tum_fr1.yaml"));
}

std::vector<VoFrameResult> run_vo(const Inputs& in, const fs::path& dir) {
  const fs::path cache = dir / "vo_frames.txt";
  const char* use_cache = std::getenv("VINAV_FUSION_CACHE");
  if (use_cache && std::string(use_cache) == "1" && fs::exists(cache)) {
    std::vector<VoFrameResult> cached = load_frames(cache);
    if (!cached.empty()) return cached;
  }
  RunConfig o = default_run_config("default");
  o.dataset = in.dataset;
  o.pipeline.camera = dataset_camera(in);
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

/// The IMU-rate body trajectory of a run folder as camera poses T_w_c = T_w_b · T_b_c.
std::vector<StampedPose> fused_camera(const fs::path& run, const Pose& T_b_c) {
  std::vector<StampedPose> out = read_tum_trajectory(run / "fused.tum").poses;
  for (StampedPose& s : out) s = to_stamped(s.t, to_pose(s) * T_b_c);
  return out;
}

/// One fused run through the same call `vinav run` makes.
struct Fused {
  double ate_cm = 0, nis = 0, lambda = 1;
  /// From the 5th second after the first frame on (the start-up left out: the velocity is unknown until a second
  /// frame and the first second's IMU-rate error dwarfs the rest): ATE of fused.tum (every IMU sample, between the
  /// frames too, as camera poses) and of fused_frames.tum over the same span; 0 when the run is shorter.
  double late_imu_rate_cm = 0, late_frames_cm = 0, imu_rate_cm = 0;
};

constexpr double kStartUpS = 5.0;

std::vector<StampedPose> from(const std::vector<StampedPose>& poses, Timestamp t0) {
  std::vector<StampedPose> out;
  for (const StampedPose& p : poses)
    if (p.t >= t0) out.push_back(p);
  return out;
}

struct Variant {
  std::string name;
  CouplingOptions::Mode coupling = CouplingOptions::Mode::Absolute;
  FadingOptions::Mode fading = FadingOptions::Mode::Off;
  double q_scale = 1.0;       ///< process mismatch: 0.01 = IMU noise told 10× smaller (σ), Q 100× smaller
  double r_scale = 1.0;       ///< measurement mismatch: 0.01 = VO σ told 10× smaller
  bool ground_vehicle = false;  ///< the wheeled robot's motion constraint (FusionOptions::ground_vehicle)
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
  fo.ground_vehicle = v.ground_vehicle;
  // VINAV_FUSION_ITERATIONS=N (a study): FilterOptions::max_iterations for every variant.
  if (const char* it = std::getenv("VINAV_FUSION_ITERATIONS")) fo.filter.max_iterations = std::atoi(it);
  RunConfig cli = default_run_config();
  // VINAV_FUSION_INIT=level|batch|auto (a study): how the filter starts (RunConfig::init; default auto).
  if (const char* init = std::getenv("VINAV_FUSION_INIT")) {
    EXPECT_TRUE(parse_fusion_init(init, &cli.init)) << init;
  }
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
  // VINAV_FUSION_KFREL=1 (a study, not the pipeline's coupling): the relative EKF is given each frame's motion from
  // its reference keyframe (T_kf_c with the frame-to-keyframe covariance) instead of from the previous frame; the
  // filter's clone at the keyframe's stamp carries it (a keyframe whose clone is gone: no update).
  const char* kf_env = std::getenv("VINAV_FUSION_KFREL");
  const bool keyframe_relative = kf_env && std::string(kf_env) == "1";
  std::map<int, Timestamp> keyframe_t;
  for (const VoFrameResult& f : frames)
    if (f.ok() && f.link.becomes_keyframe >= 0) keyframe_t[f.link.becomes_keyframe] = f.t;
  // VINAV_FUSION_REL_INTERVAL=T (a study of vo.relative_interval_s on cached VO runs, VINAV_FUSION_CACHE=1): the
  // relative EKF is given the motion from the last frame it was given to the first good frame at least T s later
  // (T_a⁻¹ T_b with the keyframe chain's covariance of that motion), rebuilt from each frame's chain link.
  const char* interval_env = std::getenv("VINAV_FUSION_REL_INTERVAL");
  const double interval_s = interval_env ? std::atof(interval_env) : 0.0;
  // VINAV_FUSION_SHARED=F (with VINAV_FUSION_REL_INTERVAL): those motions' covariances with the keyframe shared
  // fraction F instead of vo.keyframe_shared_fraction.
  const char* shared_env = std::getenv("VINAV_FUSION_SHARED");
  KeyframeChain chain(shared_env ? std::atof(shared_env) : VoOptions{}.keyframe_shared_fraction);
  const VoFrameResult* ref = nullptr;
  for (const VoFrameResult& f : frames) {
    const size_t given = m.size();
    if (v.coupling == CouplingOptions::Mode::Relative && interval_s > 0) {
      if (!f.ok()) continue;
      const Pose T_w_c(f.absolute.q, f.absolute.p);
      if (f.link.becomes_keyframe >= 0) chain.add(f.link, T_w_c, f.absolute.cov);
      if (!ref) {
        ref = &f;  // as the VO: the first frame gives no motion (and the filter no clone)
        continue;
      } else if (relative_motion_due(ref->t, f.t, interval_s)) {  // the VO's own rule
        PoseMeasurement r = f.relative;
        r.t_ref = ref->t;
        r.t_cur = f.t;
        const Pose T_ab = to_pose(ref->absolute).inverse() * T_w_c;
        r.q = T_ab.q;
        r.p = T_ab.p;
        r.cov = chain.relative_covariance(ref->link, f.link);
        m.push_back(r);
        ref = &f;
      } else {
        continue;
      }
    } else if (v.coupling == CouplingOptions::Mode::Relative && keyframe_relative) {
      if (!f.ok()) continue;
      const auto k = keyframe_t.find(f.link.keyframe);
      if (f.link.keyframe < 0 || k == keyframe_t.end()) {
        m.push_back(f.absolute);  // the root: only a clone
        continue;
      }
      PoseMeasurement r = f.relative;
      r.t_ref = k->second;
      r.t_cur = f.t;
      r.q = f.link.T_kf_c.q;
      r.p = f.link.T_kf_c.p;
      r.cov = f.link.cov_kf_c;
      m.push_back(r);
    } else if (v.coupling == CouplingOptions::Mode::Relative) {
      if (f.ok() && f.has_relative) m.push_back(f.relative);
    } else {
      m.push_back(f.absolute);
    }
    // Every VO covariance is linear in the frame-to-keyframe ones, so a variance factor scales them all alike; only
    // a measurement this frame gave (a frame without a relative motion must not scale the last one again).
    if (m.size() > given) {
      m.back().cov *= v.r_scale * extra_scale();
      if (m.back().cov_own) *m.back().cov_own *= v.r_scale * extra_scale();
    }
  }
  // The VO's own motions, for the batch start of an absolute coupling (as run_pipeline hands them).
  std::vector<PoseMeasurement> motions;
  for (const VoFrameResult& f : frames)
    if (f.ok() && f.has_relative) motions.push_back(f.relative);
  const FusionRunSummary s = run_fusion(cli, out, &m, {}, &motions);
  Fused r;
  const std::vector<StampedPose> at_frames = read_tum_trajectory(out / "fused_frames.tum").poses;
  r.ate_cm = ate_cm(in.groundtruth, at_frames);
  const std::vector<StampedPose> imu_rate = fused_camera(out, in.calibration.T_b_c);
  r.imu_rate_cm = ate_cm(in.groundtruth, imu_rate);
  const Timestamp t_late = at_frames.front().t + static_cast<Timestamp>(kStartUpS * 1e9);
  if (at_frames.back().t > t_late + static_cast<Timestamp>(3e9)) {  // fr1_xyz's 300 frames span 10 s
    r.late_imu_rate_cm = ate_cm(in.groundtruth, from(imu_rate, t_late));
    r.late_frames_cm = ate_cm(in.groundtruth, from(at_frames, t_late));
  }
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
      {"AFEKF rel", CouplingOptions::Mode::Relative, FadingOptions::Mode::Single},
      {"EKF abs Q/100", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Off, 0.01},
      {"AFEKF abs Q/100", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Single, 0.01},
      {"EKF abs R/100", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Off, 1.0, 0.01},
      {"AFEKF abs R/100", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Single, 1.0, 0.01},
      {"EKF rel GV", CouplingOptions::Mode::Relative, FadingOptions::Mode::Off, 1.0, 1.0, true},
      {"EKF abs GV", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Off, 1.0, 1.0, true},
      {"EKF offset", CouplingOptions::Mode::Offset, FadingOptions::Mode::Off},
      {"AFEKF offset", CouplingOptions::Mode::Offset, FadingOptions::Mode::Single},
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
      std::fprintf(stderr, "fusing %s %s\n", w.name().c_str(), v.name.c_str());
      row.fused.push_back(fuse(in, frames, v, dir / ("run_" + tag)));
    }
    std::printf("%-18s VO %.2f cm | NEES abs %.2f (%.0f %% in band) rel 1 s %.2f (%.0f %%) |", w.name().c_str(),
                row.vo_ate, row.nees.absolute.mean, 100 * row.nees.absolute.inside_band, row.nees.relative.mean,
                100 * row.nees.relative.inside_band);
    for (size_t i = 0; i < variants().size(); ++i)
      std::printf(" %s %.2f cm (IMU rate %.2f; from %.0f s: %.2f / %.2f) NIS %.2f%s |", variants()[i].name.c_str(),
                  row.fused[i].ate_cm, row.fused[i].imu_rate_cm, kStartUpS, row.fused[i].late_imu_rate_cm,
                  row.fused[i].late_frames_cm, row.fused[i].nis,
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
  // Relative coupling (EKF, started by the batch start as `vinav run` does): fused ATE below VO's in every simulated
  // run, the paths and rates of issue 16 (1 Hz: the default worlds; 30 Hz: VINAV_FUSION_WORLDS, README). Measured
  // from the levelled guess instead: above VO on the line at 1 Hz (0.61-1.00 against 0.22-0.37 cm) and at 30 Hz.
  // NIS on the 1 Hz loops (ellipse, polygon: ≥ 40 epochs): 5.49-8.06 (from the levelled guess 7.06-10.08).
  // Not claimed on the 1 Hz line: its 5 frames lie inside the batch start's 3 s, so the run is the batch's (4 frames
  // with an SE(3) alignment; measured 0.15 / 0.30 / 0.29 against VO's 0.24 / 0.37 / 0.22 cm over 5).
  for (const Row& r : rows) {
    if (r.world.path == "fr1" || (r.world.path == "line" && r.world.hz == 1)) continue;
    const Fused& rel = r.fused[1];
    EXPECT_LT(rel.ate_cm, r.vo_ate) << r.world.name() << ": EKF relative " << rel.ate_cm << " cm, VO " << r.vo_ate;
    if (r.world.hz != 1 || (r.world.path != "ellipse" && r.world.path != "polygon")) continue;
    EXPECT_GT(rel.nis, 4.5) << r.world.name();
    EXPECT_LT(rel.nis, 8.5) << r.world.name() << ": measured 5.49-8.06";
  }
  // Between the frames: the IMU-rate trajectory (fused.tum) against the camera-stamp one over the same span, after
  // the start-up. Claimed for the relative EKF (the default) on the 1 Hz loops; the others are printed.
  for (size_t i = 0; i < 3; ++i) {
    double worst = 0, worst_start = 0;
    std::string worst_at;
    for (const Row& r : rows) {
      const Fused& f = r.fused[i];
      worst_start = std::max(worst_start, f.imu_rate_cm / f.ate_cm);
      if (f.late_frames_cm <= 0) continue;
      const double ratio = f.late_imu_rate_cm / f.late_frames_cm;
      if (ratio > worst) worst = ratio, worst_at = r.world.name();
    }
    std::printf("CLAIM %s: fused.tum (IMU rate) ATE within %.2fx the camera-stamp ATE from the %.0fth second on "
                "(worst: %s; issue 16: <= 1.5x); with the start-up %.2fx\n", variants()[i].name.c_str(), worst,
                kStartUpS, worst_at.c_str(), worst_start);
    if (variants()[i].coupling == CouplingOptions::Mode::Relative) {
      for (const Row& r : rows) {
        if (r.world.hz == 1 && r.world.path != "line" && r.world.path != "fr1") {
          EXPECT_LE(r.fused[i].late_imu_rate_cm, 1.5 * r.fused[i].late_frames_cm) << r.world.name();
        }
      }
    }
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


// A visual outage (issue 16): 5 s of a polygon world without frames (RunConfig::drop_frames, as `vinav run
// --drop-frames T0:T1`), fused with the EKF. Against the same filter given no visual measurement after the outage
// starts (IMU only from there) and the VO alone. Every trajectory is aligned (SE3) on its own frames before the
// outage, so the error during and after it is what the estimate accumulated in it. After the outage the VO has lost
// its map's neighbourhood and restarts (VoOptions::restart_after_*): a new segment at its last pose, whose motions
// the fusion takes up again.
struct OutageResult {
  int tracked_after = 0, after = 0, restarts = 0;
  double during_max = 0, fused_first = 0, imu_first = 0, fused_rest_max = 0, imu_rest_max = 0, vo_rest_max = 0;
  /// At the first frame after the outage: the fused estimate just before its update (the end of the bridge, the
  /// last IMU sample before the frame) and right after it (fused_frames.tum). fused_first interpolates between the
  /// IMU samples around the frame, i.e. between these two.
  double bridge_end = 0, first_posterior = -1;  ///< -1: no update at that frame
  /// What the filter's own covariance says the outage added to the position error there, before its update:
  /// √Σᵢ(σᵢ² − σ₀ᵢ²) over x, y, z, σ₀ at its last epoch before the outage (the alignment on the frames before it
  /// takes out what was there already). The RMS of the bridge's error length if the filter is consistent. -1: no
  /// epoch at that frame.
  double bridge_sigma = -1;
};

/// Position error (m) of one estimated pose (aligned by `a`) against the groundtruth interpolated at its stamp.
double error_at(const std::vector<StampedPose>& gt, const StampedPose& est, const Alignment& a) {
  const auto g = interpolate_pose(gt, est.t, 50'000'000);
  return g ? (apply_alignment(a, {est}).front().p - g->p).norm() : -1.0;
}

// "20.99 cm", or why there is none.
std::string sigma_text(double sigma_m) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f cm", 100 * sigma_m);
  return sigma_m < 0 ? std::string("no epoch at that frame") : std::string(text);
}

OutageResult outage_case(const World& w, const TimeWindow& outage, const Variant& v) {
  OutageResult o;
  const fs::path root = fs::absolute("fusion_vo_worlds");
  const Inputs in = make_inputs(w, root);
  const fs::path dir = root / (w.name() + "_outage");
  RunConfig vo_cfg = default_run_config("default");
  vo_cfg.dataset = in.dataset;
  vo_cfg.pipeline.camera = dataset_camera(in);
  vo_cfg.drop_frames = {outage};
  const VoRunResult vo = run_visual_odometry(vo_cfg);
  EXPECT_GE(vo.dropped_frames, 5);
  const Timestamp t0 = vo.first_frame_t + static_cast<Timestamp>(outage.t0_s * 1e9);
  const Timestamp t1 = vo.first_frame_t + static_cast<Timestamp>(outage.t1_s * 1e9);
  // The frames the VO was given after the outage: the first one, and how many it tracked.
  Timestamp t_after = 0;
  for (const VoFrameResult& f : vo.frames) {
    o.restarts += f.stats.restarted ? 1 : 0;
    if (f.t > t1) {
      if (o.after++ == 0) t_after = f.t;
      o.tracked_after += f.ok() ? 1 : 0;
    }
  }
  if (o.after == 0) {
    ADD_FAILURE() << "no frame after the outage";
    return o;
  }
  const RunConfig cfg = fusion_config(in, v);
  // What `vinav run` gives the filter: the absolute poses to an absolute coupling, the relative motions otherwise.
  const bool absolute_poses =
      v.coupling == CouplingOptions::Mode::Absolute || v.coupling == CouplingOptions::Mode::Offset;
  const std::vector<PoseMeasurement> all =
      absolute_poses ? vo.absolute_measurements() : vo.relative_measurements();
  std::vector<PoseMeasurement> before;
  for (const PoseMeasurement& m : all)
    if (m.t_cur < t0) before.push_back(m);
  const std::string tag =
      std::string(v.coupling == CouplingOptions::Mode::Absolute ? "abs"
                  : v.coupling == CouplingOptions::Mode::Offset ? "offset"
                                                                : "auto") +
      (v.ground_vehicle ? "_gv" : "");
  const std::vector<PoseMeasurement> motions = vo.relative_measurements();
  std::vector<PoseMeasurement> motions_before;
  for (const PoseMeasurement& m : motions)
    if (m.t_cur < t0) motions_before.push_back(m);
  const FusionRunSummary fused = run_fusion(cfg, dir / ("fused_" + tag), &all, {}, &motions);
  const FusionRunSummary imu_only = run_fusion(cfg, dir / ("imu_only_" + tag), &before, {}, &motions_before);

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
  const std::vector<StampedPose> fused_traj = fused_camera(dir / ("fused_" + tag), in.calibration.T_b_c);
  const std::vector<StampedPose> imu_traj = fused_camera(dir / ("imu_only_" + tag), in.calibration.T_b_c);
  const Timestamp t_end = in.groundtruth.back().t;
  const std::vector<double> during = errors_between(in.groundtruth, fused_traj, a_fused, t0, t1);
  const std::vector<double> fused_after = errors_between(in.groundtruth, fused_traj, a_fused, t_after, t_after);
  const std::vector<double> imu_after = errors_between(in.groundtruth, imu_traj, a_fused, t_after, t_after);
  const std::vector<double> fused_rest = errors_between(in.groundtruth, fused_traj, a_fused, t_after, t_end);
  const std::vector<double> imu_rest = errors_between(in.groundtruth, imu_traj, a_fused, t_after, t_end);
  const std::vector<double> vo_rest = errors_between(in.groundtruth, vo_poses, a_vo, t_after, t_end);
  if (during.empty() || fused_after.empty() || imu_after.empty() || fused_rest.empty()) {
    ADD_FAILURE() << "no groundtruth in the outage or after it";
    return o;
  }
  o.during_max = max_of(during);
  o.fused_first = fused_after.front(), o.imu_first = imu_after.front();
  const Timestamp td_ns = static_cast<Timestamp>(std::llround(in.calibration.td_s * 1e9));
  for (const StampedPose& p : fused_traj)
    if (p.t < t_after + td_ns) o.bridge_end = error_at(in.groundtruth, p, a_fused);
  for (const StampedPose& p : fused.fused_frames)
    if (p.t == t_after) o.first_posterior = error_at(in.groundtruth, p, a_fused);
  Vec3 sigma_before = Vec3::Zero();
  for (const EpochReport& e : fused.epoch_reports) {
    if (e.t < t0 + td_ns) sigma_before = e.sigmas.head<3>();
    if (std::llabs(e.t - (t_after + td_ns)) < 1'000'000)
      o.bridge_sigma = (e.prior_sigmas.head<3>().cwiseAbs2() - sigma_before.cwiseAbs2()).cwiseMax(0.0).sum();
  }
  if (o.bridge_sigma >= 0) o.bridge_sigma = std::sqrt(o.bridge_sigma);
  o.fused_rest_max = max_of(fused_rest), o.imu_rest_max = max_of(imu_rest), o.vo_rest_max = max_of(vo_rest);
  std::printf("outage %s %.0f-%.0f s (%d frames dropped), %s: after it the VO restarted %dx and tracked %d of %d "
              "frames; errors (cm):\n"
              "  during the outage (max): fused %.2f, IMU only %.2f\n"
              "  first frame after it (%.2f s): fused %.2f, IMU only %.2f; the fused estimate just before its "
              "update %.2f (the filter's own sigma of what the outage added: %s), right after it %.2f\n"
              "  from there to the end (max): fused %.2f, IMU only %.2f, VO alone %.2f (restarted at its last pose)\n"
              "  fused run: coupling %s, %d epochs, %d applied, %d coasting, NIS mean %.2f\n",
              w.name().c_str(), outage.t0_s, outage.t1_s, vo.dropped_frames, v.name.c_str(), o.restarts,
              o.tracked_after, o.after, 100 * o.during_max,
              100 * max_of(errors_between(in.groundtruth, imu_traj, a_fused, t0, t1)),
              (t_after - vo.first_frame_t) * 1e-9, 100 * o.fused_first, 100 * o.imu_first, 100 * o.bridge_end,
              sigma_text(o.bridge_sigma).c_str(), 100 * o.first_posterior, 100 * o.fused_rest_max,
              100 * o.imu_rest_max, 100 * o.vo_rest_max, fused.json["coupling"].get<std::string>().c_str(),
              fused.epochs, fused.applied, fused.coasting, fused.nis_mean);
  // The run goes on: every relative motion reaches the filter (or the batch start before it).
  const nlohmann::json& batch = fused.json["batch_start"];
  const int in_batch = batch.is_null() ? 0 : batch["measurements_used"].get<int>();
  EXPECT_EQ(fused.epochs + in_batch + static_cast<int>(fused.json["counts"]["skipped_measurements"].get<int>()),
            static_cast<int>(all.size()));
  return o;
}

// What the offset coupling takes as each frame's own error (PoseMeasurement::cov_own) against the ground truth: the
// motion between two consecutive good frames on one reference keyframe (neither a keyframe) shares the keyframe's
// error, so its error is the two frames' own; its NEES against the two own covariances, 6-D and per block. A study
// (VINAV_FUSION_WORLDS, VINAV_FUSION_CACHE=1): prints, asserts nothing.
TEST(FusionVoAccuracy, FramesOwnErrorAgainstGroundTruth) {
  const fs::path root = fs::absolute("fusion_vo_worlds");
  for (const World& w : worlds_from_env()) {
    const Inputs in = make_inputs(w, root);
    const std::vector<VoFrameResult> frames = run_vo(in, root / w.name());
    double nees = 0, nees_p = 0, nees_r = 0;
    int n = 0;
    std::vector<double> all;
    for (size_t i = 1; i < frames.size(); ++i) {
      const VoFrameResult &a = frames[i - 1], &b = frames[i];
      if (!a.ok() || !b.ok() || a.link.keyframe < 0 || a.link.keyframe != b.link.keyframe ||
          a.link.becomes_keyframe >= 0 || b.link.becomes_keyframe >= 0)
        continue;
      const auto ga = interpolate_pose(in.groundtruth, a.t, 20'000'000), gb = interpolate_pose(in.groundtruth, b.t, 20'000'000);
      if (!ga || !gb) continue;
      const Pose T_a = to_pose(a.absolute), T_b = to_pose(b.absolute);
      Mat6 J_inv_a, J_b;
      compose_jacobians(T_a.inverse(), T_b, &J_inv_a, &J_b);
      const Mat6 J_a = J_inv_a * inverse_jacobian(T_a);
      const Mat6 C = J_a * *a.absolute.cov_own * J_a.transpose() + J_b * *b.absolute.cov_own * J_b.transpose();
      const Vec6 e = (to_pose(*ga).inverse() * to_pose(*gb)).boxminus(T_a.inverse() * T_b);
      all.push_back(e.dot(C.ldlt().solve(e)));
      nees += all.back();
      nees_p += e.head<3>().dot(C.topLeftCorner<3, 3>().ldlt().solve(e.head<3>()));
      nees_r += e.tail<3>().dot(C.bottomRightCorner<3, 3>().ldlt().solve(e.tail<3>()));
      ++n;
    }
    if (n == 0) continue;
    std::nth_element(all.begin(), all.begin() + n / 2, all.end());
    std::printf("%-18s own error of %d consecutive-frame motions on one keyframe: NEES %.2f (6), position %.2f (3), "
                "rotation %.2f (3); median / χ²(6)'s median %.2f\n", w.name().c_str(), n, nees / n, nees_p / n,
                nees_r / n, all[n / 2] / chi2_quantile(0.5, 6));
  }
}

TEST(FusionVoAccuracy, VisualOutageIsBridged) {
  // 1 Hz (the paper's rate): 5 s of the polygon, default coupling (auto: relative).
  const OutageResult slow =
      outage_case({"polygon", 1, 1}, {20.0, 25.0}, {"EKF auto", CouplingOptions::Mode::Auto, FadingOptions::Mode::Off});
  // 30 Hz: 5 s of the 15 s polygon, default coupling (auto: relative, one motion per 0.33 s) and absolute.
  const OutageResult fast = outage_case({"polygon", 30, 1}, {5.0, 10.0},
                                        {"EKF auto", CouplingOptions::Mode::Auto, FadingOptions::Mode::Off});
  const OutageResult fast_abs = outage_case({"polygon", 30, 1}, {5.0, 10.0},
                                            {"EKF abs", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Off});
  // The same three with the wheeled robot's motion constraint (FusionOptions::ground_vehicle).
  const Variant gv_auto{"EKF auto GV", CouplingOptions::Mode::Auto, FadingOptions::Mode::Off, 1.0, 1.0, true};
  const Variant gv_abs{"EKF abs GV", CouplingOptions::Mode::Absolute, FadingOptions::Mode::Off, 1.0, 1.0, true};
  const OutageResult slow_gv = outage_case({"polygon", 1, 1}, {20.0, 25.0}, gv_auto);
  const OutageResult fast_gv = outage_case({"polygon", 30, 1}, {5.0, 10.0}, gv_auto);
  const OutageResult fast_abs_gv = outage_case({"polygon", 30, 1}, {5.0, 10.0}, gv_abs);
  // The offset coupling: the VO world's offset is kept through the outage, the frames after it are absolute poses in
  // the same world (printed, not claimed).
  const OutageResult fast_offset = outage_case({"polygon", 30, 1}, {5.0, 10.0},
                                               {"EKF offset", CouplingOptions::Mode::Offset, FadingOptions::Mode::Off});
  for (const auto& [name, o] : {std::pair<const char*, OutageResult>{"1 Hz", slow},
                                {"30 Hz", fast},
                                {"30 Hz absolute", fast_abs},
                                {"30 Hz offset", fast_offset},
                                {"1 Hz, ground vehicle", slow_gv},
                                {"30 Hz, ground vehicle", fast_gv},
                                {"30 Hz absolute, ground vehicle", fast_abs_gv}}) {
    std::printf("CLAIM outage %s: after it the VO %s and tracks %d of %d frames; the filter bridges 5 s on the "
                "IMU with a max error of %.1f cm; at the first frame after it %.1f cm before its update (target <= 5 "
                "cm %s; the filter's own sigma of what the outage added: %s) and %s after it (%s; interpolated between the IMU samples around it %.1f cm); from there "
                "to the end the fused error stays at most %.1f cm against %.1f cm on the IMU alone\n",
                name, o.restarts > 0 ? "restarts" : "re-localises against its keyframes", o.tracked_after, o.after,
                100 * o.during_max, 100 * o.bridge_end, o.bridge_end <= 0.05 ? "met" : "NOT met",
                sigma_text(o.bridge_sigma).c_str(),
                o.first_posterior < 0 ? "nothing" : (std::to_string(100 * o.first_posterior).substr(0, 4) + " cm").c_str(),
                o.first_posterior < 0 ? "no update there" : o.first_posterior <= 0.05 ? "met" : "NOT met",
                100 * o.fused_first,
                100 * o.fused_rest_max, 100 * o.imu_rest_max);
    EXPECT_GE(o.tracked_after, o.after - 1) << name << ": the VO tracks the frames after the outage";
  }
  // The visual updates after the outage count: the fused error to the end at most half the IMU-only one. Not with
  // the ground-vehicle constraint: the IMU alone then barely drifts after the outage (1 Hz: 18.2 cm, the fused run's
  // worst error is the first frame's, the same; 30 Hz: fused 11.9 against 38.2 cm).
  for (const OutageResult* o : {&slow, &fast, &fast_abs})
    EXPECT_LT(o->fused_rest_max, 0.5 * o->imu_rest_max) << "the visual updates after the outage count";
  for (const OutageResult* o : {&slow_gv, &fast_gv, &fast_abs_gv})
    EXPECT_LE(o->fused_rest_max, o->imu_rest_max + 1e-3) << "the visual updates after the outage count";
  // 1 Hz: the camera is far from every keyframe after 6 s, the VO restarts (without the restart it tracked 0 of 22
  // frames and the estimate coasted on the IMU to the end). 30 Hz: the 15 s polygon stays in view of its keyframes,
  // the VO re-localises. Bounds at the measured figures, at the first frame after the outage before its update (the
  // bridge's end) and right after it: 1 Hz 19.7 cm in the outage, 28.1 cm at its end, no update at that frame (the VO
  // restarted there); 30 Hz default 22.4, 22.7 and 3.8 cm; absolute 19.2, 19.5 and 1.9 cm; offset 10.1, 10.2 and
  // 2.5 cm. Until 7205679 this test reported one figure between the two, interpolated across the update (28.2, 14.6,
  // 13.3 cm). The relative ones from the batch start and with the motion across the outage Huber-weighted, not
  // rejected (RobustOptions::no_rejection_after_coast_s).
  EXPECT_GE(slow.restarts, 1);
  EXPECT_LT(slow.during_max, 0.25);
  EXPECT_LT(slow.bridge_end, 0.32);
  EXPECT_LT(slow.first_posterior, 0.0) << "no update at the restart's first frame";
  EXPECT_LT(fast.during_max, 0.26);
  EXPECT_LT(fast.bridge_end, 0.26);
  EXPECT_LT(fast_abs.during_max, 0.23);
  EXPECT_LT(fast_abs.bridge_end, 0.23);
  // The offset coupling keeps the VO world through the outage and bridges it best at 30 Hz.
  EXPECT_LT(fast_offset.during_max, std::min(fast.during_max, fast_abs.during_max));
  for (const OutageResult* o : {&fast, &fast_abs, &fast_offset, &fast_gv, &fast_abs_gv})
    EXPECT_LT(o->first_posterior, 0.05) << "the first update after the outage brings the error under 5 cm";
  // With the ground-vehicle constraint (measured at the bridge's end 17.1, 18.2 and 5.3 cm; in the outage 15.0, 18.0
  // and 5.6 cm): better than without in each case; the 30 Hz absolute one misses the 5 cm target by 0.3 cm.
  EXPECT_LT(slow_gv.bridge_end, slow.bridge_end);
  EXPECT_LT(fast_gv.bridge_end, fast.bridge_end);
  EXPECT_LT(fast_abs_gv.bridge_end, 0.06);
  EXPECT_LT(slow_gv.during_max, 0.18);
  EXPECT_LT(fast_gv.during_max, 0.26);
  EXPECT_LT(fast_abs_gv.during_max, 0.07);
}

}  // namespace
}  // namespace vinav
