// Runs the built `vinav run` on the committed 20-frame fr1_xyz excerpt: run folder contents, metrics, errors.
#include <gtest/gtest.h>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_runner.h"
#include "test_utils.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/config/run_config.h"
#include "vinav/eval/run/run_folder.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

using test::CliRun;
using test::slurp;
using test::temp_path;
using test::vinav;

const std::string kData = test::data_path("tum_fr1_xyz_20").string();
const std::string kCamera = test::data_path("../../config/cameras/tum_fr1.yaml").string();

TEST(CliRun, WritesTheRunFolderAndPrintsMetrics) {
  const auto dir = temp_path("out");
  std::filesystem::remove_all(dir);
  const CliRun r = vinav("run --dataset " + kData + " --camera " + kCamera + " --max-frames 10 --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("ATE RMSE"), std::string::npos) << r.out;
  // The 10 frames span 0.33 s: no RPE pair with a 1 s delta, so the run says why instead of printing RPE.
  EXPECT_EQ(r.out.find("RPE 1 s"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("frames"), std::string::npos) << "progress on stderr: " << r.err;

  // vo.tum: T_w_c, "# frame: camera", one pose per good frame.
  const TumTrajectory vo = read_tum_trajectory(dir / "vo.tum");
  EXPECT_EQ(vo.frame, "camera");
  EXPECT_EQ(vo.poses.size(), 10u);
  EXPECT_NEAR(vo.poses[0].p.norm(), 0.0, 1e-12);

  // frames.csv: the exact header, one row per frame.
  std::istringstream csv(slurp(dir / "frames.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, frames_csv_header());
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_NE(line.find(",ok,,"), std::string::npos) << line;
  }
  EXPECT_EQ(rows, 10);

  // summary.json: inputs with sizes and hashes, counts, timings, metrics, version, wall time.
  const nlohmann::json s = nlohmann::json::parse(slurp(dir / "summary.json"));
  EXPECT_EQ(s["vinav_version"], VINAV_VERSION);
  EXPECT_EQ(s["counts"]["frames"], 10);
  EXPECT_EQ(s["counts"]["failed_frames"], 0);
  EXPECT_GE(s["counts"]["keyframes"].get<int>(), 1);
  bool camera_hashed = false;
  for (const auto& in : s["inputs"])
    if (in["role"] == "camera") camera_hashed = in.contains("config_hash") && in["bytes"].get<long>() > 0;
  EXPECT_TRUE(camera_hashed) << s["inputs"].dump();
  EXPECT_GT(s["timings"]["ms_total"]["median"].get<double>(), 0.0);
  EXPECT_GE(s["timings"]["ms_total"]["p99"].get<double>(), s["timings"]["ms_total"]["median"].get<double>());
  EXPECT_LT(s["metrics"]["ate"]["trans_m"]["rmse"].get<double>(), 0.01);
  EXPECT_GT(s["wall_time_s"].get<double>(), 0.0);
  EXPECT_TRUE(std::filesystem::exists(dir / "trajectory.png"));  // groundtruth present: the top-down plot
  std::filesystem::remove_all(dir);
}

TEST(CliRun, QuietIsSilentOnStderr) {
  const auto dir = temp_path("quiet");
  const CliRun r = vinav("run --dataset " + kData + " --camera " + kCamera + " --method sift-f2f --max-frames 3 --quiet --out " +
                         dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const nlohmann::json s = nlohmann::json::parse(slurp(dir / "summary.json"));
  EXPECT_EQ(s["method"]["name"], "sift-f2f");
  EXPECT_EQ(s["method"]["mode"], "frame_to_frame");
  std::filesystem::remove_all(dir);
}

TEST(CliRun, ConfigSectionsAreReadAndValidated) {
  const auto cfg = temp_path("pipeline.yaml");
  std::ofstream(cfg) << "method: sift\ncamera: " << kCamera << "\nvo:\n  local_keyframes: 3\n  ransac:\n    refit:\n      method: paper\n";
  auto load = [&](const std::string& method) {
    RunConfigFiles files;
    files.pipeline = cfg;
    files.method = method;
    return load_run_config(files);
  };
  const RunConfig c = load("");
  EXPECT_TRUE(c.has_camera);
  EXPECT_EQ(c.pipeline.camera.name, "tum_fr1");
  EXPECT_EQ(c.pipeline.features.method, "sift");
  EXPECT_EQ(c.pipeline.vo.local_keyframes, 3);
  EXPECT_EQ(c.pipeline.vo.ransac.refit.method, AbsoluteOrientationMethod::PaperAdjustment);
  EXPECT_EQ(load("orb").pipeline.features.method, "orb");
  std::ofstream(cfg) << "vo:\n  local_keyframe: 3\n";  // misspelt key
  try {
    load("");
    ADD_FAILURE() << "an unknown key must be an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("local_keyframe"), std::string::npos) << e.what();
  }
  std::ofstream(cfg) << "vo:\n  matching:\n    ratio: 1.5\n";
  EXPECT_THROW(load(""), InputError);
  std::filesystem::remove(cfg);
}

TEST(CliRun, FusionTakesThePipelineFileAndTheGivenFlagsOverrideIt) {
  // The filter section of --config reaches the fusion; a flag given on the command line beats it, an absent one not.
  const auto cfg = temp_path("fusion.yaml");
  std::ofstream(cfg) << "filter:\n  accel_noise_scale: 7.0\n  fading:\n    mode: single\n  robust:\n    weight: redescending\n";
  const std::string fixes = "run --imu " + test::data_path("euroc_30s/imu0.csv").string() + " --poses " +
                            test::data_path("euroc_30s/fixes_1hz_seed1.tum").string() + " --quiet --config " +
                            cfg.string();
  auto summary = [](const std::filesystem::path& dir) { return nlohmann::json::parse(slurp(dir / "summary.json")); };
  const auto a = temp_path("fusion_a"), b = temp_path("fusion_b");
  const CliRun ra = vinav(fixes + " --out " + a.string());
  ASSERT_EQ(ra.status, 0) << ra.err;
  const auto ja = summary(a)["fusion"];
  EXPECT_EQ(ja["fading"], "single");
  EXPECT_EQ(ja["accel_noise_scale"], 7.0);
  EXPECT_EQ(ja["gyro_noise_scale"], 1.0);  // the file's default (the one set of defaults)
  EXPECT_GT(ja["lambda_mean"].get<double>(), 1.0);
  const CliRun rb = vinav(fixes + " --fading off --gyro-noise-scale 3 --out " + b.string());
  ASSERT_EQ(rb.status, 0) << rb.err;
  const auto jb = summary(b)["fusion"];
  EXPECT_EQ(jb["fading"], "off");
  EXPECT_EQ(jb["gyro_noise_scale"], 3.0);
  EXPECT_EQ(jb["accel_noise_scale"], 7.0);
  EXPECT_EQ(jb["lambda_mean"].get<double>(), 1.0);
  std::ofstream(cfg) << "filter:\n  robust:\n    weight: cauchy\n";  // a bad value names file and line
  const CliRun bad = vinav(fixes + " --out " + b.string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("fusion.yaml:3"), std::string::npos) << bad.err;
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
  std::filesystem::remove(cfg);
}

TEST(CliRun, BadInputGivesClearErrors) {
  const auto dir = temp_path("bad");
  CliRun r = vinav("run --dataset " + kData + " --method nonsense --out " + dir.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("nonsense"), std::string::npos) << r.err;
  r = vinav("run --dataset /nonexistent/folder --out " + dir.string());
  EXPECT_NE(r.status, 0);
  r = vinav("run --dataset " + kData);  // no --out
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  r = vinav("run --out " + dir.string());  // neither images nor fixes
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("--dataset"), std::string::npos) << r.err;
  r = vinav("run --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--max-frames"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(RunFolder, CsvRowQuotesReasonsAndTimingsHaveMedianAndP99) {
  VoFrameResult f;
  f.t = 1305031102175304000;
  f.absolute.status = PoseMeasurement::Status::TooFewInliers;
  f.absolute.reason = "too few, really \"few\"";
  f.stats.keypoints = 12;
  const std::string row = frames_csv_row(f);
  EXPECT_EQ(row.rfind("1305031102.175304000,too_few_inliers,\"too few, really \"\"few\"\"\",12,", 0), 0u) << row;
  std::vector<VoFrameResult> frames(100);
  for (int i = 0; i < 100; ++i) frames[i].stats.ms_total = i + 1;
  const nlohmann::json t = stage_timings_json(frames);
  EXPECT_DOUBLE_EQ(t["ms_total"]["median"].get<double>(), 50.5);
  EXPECT_DOUBLE_EQ(t["ms_total"]["p99"].get<double>(), 99.0);
}

}  // namespace
}  // namespace vinav
