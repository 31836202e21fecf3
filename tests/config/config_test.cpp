// Config loaders: the shipped camera and IMU files, calibration forms, pipeline composition, errors, config_hash.
#include "vinav/eval/config/config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "config_test_utils.h"
#include "test_utils.h"
#include "vinav/eval/config/config_reader.h"
#include "vinav/sensors/gravity.h"

namespace vinav {
namespace {

constexpr double kPi = 3.14159265358979323846;

using test::catch_input_error;
using test::repo_config;
using test::write_temp;

void expect_same_camera(const CameraModel& a, const CameraModel& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
  EXPECT_EQ(a.distortion, b.distortion);
  EXPECT_EQ(a.depth_scale, b.depth_scale);
  EXPECT_EQ(a.depth_min, b.depth_min);
  EXPECT_EQ(a.depth_max, b.depth_max);
  EXPECT_EQ(a.depth_sigma_coeff, b.depth_sigma_coeff);
  EXPECT_EQ(a.frame_disparity_sigma, b.frame_disparity_sigma);
}

void expect_same_imu(const ImuNoiseParams& a, const ImuNoiseParams& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.rate_hz, b.rate_hz);
  EXPECT_EQ(a.gyro_noise_density, b.gyro_noise_density);
  EXPECT_EQ(a.gyro_random_walk, b.gyro_random_walk);
  EXPECT_EQ(a.accel_noise_density, b.accel_noise_density);
  EXPECT_EQ(a.accel_random_walk, b.accel_random_walk);
  EXPECT_EQ(a.gyro_bias_tau, b.gyro_bias_tau);
  EXPECT_EQ(a.accel_bias_tau, b.accel_bias_tau);
  EXPECT_EQ(a.gyro_bias_init_sigma, b.gyro_bias_init_sigma);
  EXPECT_EQ(a.accel_bias_init_sigma, b.accel_bias_init_sigma);
}

const std::string kCamera =
    "width: 640\nheight: 480\nfx: 500\nfy: 500\ncx: 320\ncy: 240\ndistortion: [0, 0, 0, 0, 0]\n";

/// A TUM camera file's pinhole figures, and TUM's depth scale (5000 = 1 m).
void expect_tum_intrinsics(const CameraModel& c, double fx, double fy, double cx, double cy) {
  EXPECT_EQ(c.fx, fx) << c.name;
  EXPECT_EQ(c.fy, fy) << c.name;
  EXPECT_EQ(c.cx, cx) << c.name;
  EXPECT_EQ(c.cy, cy) << c.name;
  EXPECT_EQ(c.depth_scale, 5000.0) << c.name;
}

TEST(LoadCamera, TumFreiburgFilesHoldThePublishedCalibration) {
  const CameraModel fr1 = load_camera(repo_config("cameras/tum_fr1.yaml"));
  EXPECT_EQ(fr1.name, "tum_fr1");
  EXPECT_EQ(fr1.width, 640);
  EXPECT_EQ(fr1.height, 480);
  expect_tum_intrinsics(fr1, 517.306408, 516.469215, 318.643040, 255.313989);
  EXPECT_EQ(fr1.distortion, (std::array<double, 5>{0.262383, -0.953104, -0.005358, 0.002628, 1.163314}));
  // The fr1 frames' per-frame disparity error, as the built-in camera has it; a camera file without the key has none.
  EXPECT_EQ(fr1.frame_disparity_sigma, tum_fr1_camera("x").frame_disparity_sigma);
  EXPECT_GT(fr1.frame_disparity_sigma[0], 0.0);
  EXPECT_EQ(load_camera(repo_config("cameras/kinect_v1_default.yaml")).frame_disparity_sigma,
            (std::array<double, 3>{0, 0, 0}));

  const CameraModel fr2 = load_camera(repo_config("cameras/tum_fr2.yaml"));
  expect_tum_intrinsics(fr2, 520.908620, 521.007327, 325.141442, 249.701764);
  EXPECT_EQ(fr2.distortion, (std::array<double, 5>{0.231222, -0.784899, -0.003257, -0.000105, 0.917205}));

  const CameraModel fr3 = load_camera(repo_config("cameras/tum_fr3.yaml"));
  expect_tum_intrinsics(fr3, 535.4, 539.2, 320.1, 247.6);
  EXPECT_FALSE(fr3.has_distortion());
  for (const CameraModel* c : {&fr1, &fr2, &fr3}) {
    std::string why;
    EXPECT_TRUE(c->IsValid(&why)) << c->name << ": " << why;
  }
}

TEST(LoadCamera, KinectDefaultFileEqualsTheStructDefaults) {
  expect_same_camera(load_camera(repo_config("cameras/kinect_v1_default.yaml")), CameraModel{});
}

TEST(LoadCamera, NameDefaultsToTheFileStemAndOptionalKeysToTheStruct) {
  const CameraModel c = load_camera(write_temp("my_cam.yaml", kCamera));
  EXPECT_EQ(c.name, "my_cam");
  EXPECT_EQ(c.depth_scale, CameraModel{}.depth_scale);
  EXPECT_EQ(c.depth_max, CameraModel{}.depth_max);
}

TEST(LoadCamera, MissingWrongOrUnknownKeysAreErrors) {
  InputError e = catch_input_error([] { load_camera(write_temp("c.yaml", "width: 640\nheight: 480\nfx: 500\n")); });
  EXPECT_EQ(e.detail(), "missing required key 'fy'");
  e = catch_input_error([] { load_camera(write_temp("c.yaml", kCamera + "depth_scale: -1\n")); });
  EXPECT_EQ(e.line(), 8);
  EXPECT_EQ(e.detail(), "key 'depth_scale': expected a number > 0, got -1");
  e = catch_input_error([] { load_camera(write_temp("c.yaml", kCamera + "depth_sclae: 1000\n")); });
  EXPECT_EQ(e.line(), 8);
  EXPECT_EQ(e.detail(), "unknown key 'depth_sclae' (did you mean 'depth_scale'?)");
  e = catch_input_error([] {
    load_camera(write_temp("c.yaml", "width: 640\nheight: 480\nfx: 500\nfy: 500\ncx: 320\ncy: 240\n"
                                     "distortion: [0.1, 0.2]\n"));
  });
  EXPECT_EQ(e.line(), 7);
  EXPECT_EQ(e.detail(), "key 'distortion': expected a list of 5 numbers, got a list of 2");
  e = catch_input_error([] { load_camera(write_temp("c.yaml", "width: 640.5\n")); });
  EXPECT_EQ(e.detail(), "key 'width': expected an integer, got '640.5'");
  e = catch_input_error([] { load_camera(write_temp("c.yaml", "width: 0\n" + kCamera.substr(kCamera.find('\n') + 1))); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.detail(), "key 'width': expected an integer in [1, 100000], got 0");
  e = catch_input_error(
      [] { load_camera(write_temp("c.yaml", kCamera + "frame_disparity_sigma: [7.6e-3, -1e-3, 0]\n")); });
  EXPECT_EQ(e.line(), 8);
  EXPECT_NE(e.detail().find("frame_disparity_sigma"), std::string::npos) << e.detail();
  e = catch_input_error([] { load_camera(write_temp("c.yaml", kCamera + "frame_disparity_sigma: [7.6e-3]\n")); });
  EXPECT_EQ(e.detail(), "key 'frame_disparity_sigma': expected a list of 3 numbers >= 0, got a list of 1");
}

TEST(LoadCamera, ChecksCameraModelIsValidAtTheKeyThatBreaksIt) {
  // The ranges are CameraModel::IsValid's, rules across keys too: reported at the key IsValid names.
  const InputError e = catch_input_error([] {
    load_camera(write_temp("c.yaml", "width: 640\nheight: 480\nfx: 500\nfy: 500\ncx: 700\ncy: 240\n"
                                     "distortion: [0, 0, 0, 0, 0]\n"));
  });
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(e.detail(), "key 'cx': expected a number in [0, 640) (inside the image), got 700");
  const InputError depth = catch_input_error(
      [] { load_camera(write_temp("c.yaml", kCamera + "depth_min: 5\ndepth_max: 4\n")); });
  EXPECT_EQ(depth.line(), 9);
  EXPECT_EQ(depth.detail(), "key 'depth_max': expected a number > 5 (above depth_min), got 4");
  EXPECT_EQ(std::string(depth.what()).find(depth.file().string() + ":9: key 'depth_max': "), 0u) << depth.what();
  // A rule broken by a key the file does not give is reported at the map, with the struct's reason.
  const InputError fx = catch_input_error([] { load_camera(write_temp("c.yaml", kCamera + "depth_min: 5\n")); });
  EXPECT_EQ(fx.detail(), "invalid camera: depth_max: expected a number > 5 (above depth_min), got 4.5");
}

TEST(LoadImu, EurocFileHoldsSensorYamlValues) {
  const ImuNoiseParams imu = load_imu(repo_config("imus/euroc_adis16448.yaml"));
  EXPECT_EQ(imu.name, "euroc_adis16448");
  EXPECT_EQ(imu.rate_hz, 200.0);
  EXPECT_EQ(imu.gyro_noise_density, 1.6968e-4);
  EXPECT_EQ(imu.gyro_random_walk, 1.9393e-5);
  EXPECT_EQ(imu.accel_noise_density, 2.0e-3);
  EXPECT_EQ(imu.accel_random_walk, 3.0e-3);
  EXPECT_EQ(imu.gyro_bias_tau, 0.0);
  EXPECT_EQ(imu.accel_bias_tau, 0.0);
  // The struct's defaults are EuRoC's figures: the file and the struct agree apart from the name.
  ImuNoiseParams defaults;
  defaults.name = "euroc_adis16448";
  expect_same_imu(imu, defaults);
}

TEST(LoadImu, XsensFileIsTheDatasheetConvertedToSiDensities) {
  const ImuNoiseParams imu = load_imu(repo_config("imus/xsens_mti.yaml"));
  const double g = kStandardGravity, deg = kPi / 180.0;  // 1 µg = 1e-6 standard gravity
  EXPECT_EQ(imu.rate_hz, 100.0);
  EXPECT_NEAR(imu.gyro_noise_density, 0.01 * deg, 1e-6 * 0.01 * deg);   // 0.01 °/s/√Hz
  EXPECT_NEAR(imu.accel_noise_density, 60e-6 * g, 1e-6 * 60e-6 * g);    // 60 µg/√Hz
  ASSERT_GT(imu.gyro_bias_tau, 0.0);
  ASSERT_GT(imu.accel_bias_tau, 0.0);
  // Gauss-Markov: steady-state sigma = random_walk * sqrt(tau / 2) = the in-run bias stability.
  const double gyro_stability = 10.0 / 3600.0 * deg;  // 10 °/h
  EXPECT_NEAR(imu.gyro_random_walk * std::sqrt(imu.gyro_bias_tau / 2.0), gyro_stability, 1e-6 * gyro_stability);
  EXPECT_NEAR(imu.accel_random_walk * std::sqrt(imu.accel_bias_tau / 2.0), 15e-6 * g, 1e-6 * 15e-6 * g);
  std::string why;
  EXPECT_TRUE(imu.IsValid(&why)) << why;
}

TEST(LoadImu, RequiresTheDensitiesAndRejectsBadValues) {
  const std::string ok =
      "rate_hz: 200\ngyro_noise_density: 1e-4\ngyro_random_walk: 1e-5\naccel_noise_density: 1e-3\n"
      "accel_random_walk: 1e-4\n";
  EXPECT_EQ(load_imu(write_temp("imu.yaml", ok)).name, "imu");
  InputError e = catch_input_error([] { load_imu(write_temp("imu.yaml", "rate_hz: 200\n")); });
  EXPECT_EQ(e.detail(), "missing required key 'gyro_noise_density'");
  // The ranges are ImuNoiseParams::IsValid's, reported at the key that breaks one.
  e = catch_input_error([&] { load_imu(write_temp("imu.yaml", ok + "gyro_bias_tau: -5\n")); });
  EXPECT_EQ(e.line(), 6);
  EXPECT_EQ(e.detail(), "key 'gyro_bias_tau': expected a number >= 0, got -5");
  e = catch_input_error([&] { load_imu(write_temp("imu.yaml", "rate_hz: 0\n" + ok.substr(ok.find('\n') + 1))); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.detail(), "key 'rate_hz': expected a number in (0, 10000], got 0");
  e = catch_input_error([&] { load_imu(write_temp("imu.yaml", ok + "accel_bias_init_sigma: -0.5\n")); });
  EXPECT_EQ(e.detail(), "key 'accel_bias_init_sigma': expected a number >= 0, got -0.5");
  e = catch_input_error([] { load_imu(write_temp("imu.yaml", "rate_hz: x\n")); });
  EXPECT_NE(e.detail().find("key 'rate_hz': expected a number"), std::string::npos) << e.detail();
  e = catch_input_error([&] { load_imu(write_temp("imu.yaml", ok + "accel_noise_density2: 1\n")); });
  EXPECT_NE(e.detail().find("unknown key 'accel_noise_density2'"), std::string::npos);
}

TEST(LoadCalibration, QuaternionAndMatrixFormsAgree) {
  const CameraImuCalibration q = load_calibration(test::data_path("config/calib_quat.yaml"));
  const CameraImuCalibration m = load_calibration(test::data_path("config/calib_matrix.yaml"));
  Eigen::Matrix3d R_expected;
  R_expected << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera z forward = body x, camera x right = body -y
  EXPECT_LT((q.T_b_c.q.toRotationMatrix() - R_expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((m.T_b_c.q.toRotationMatrix() - R_expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((q.T_b_c.p - Vec3(0.05, -0.02, 0.10)).norm(), 1e-15);
  EXPECT_LT((m.T_b_c.p - q.T_b_c.p).norm(), 1e-15);
  EXPECT_EQ(q.td_s, 0.0125);
  EXPECT_EQ(m.td_s, 0.0125);
  // The camera's optical axis points along the body's x.
  EXPECT_LT((q.T_b_c.q * Vec3(0, 0, 1) - Vec3(1, 0, 0)).norm(), 1e-12);
}

TEST(LoadCalibration, DefaultsAreIdentityAndZero) {
  const CameraImuCalibration c = load_calibration(write_temp("c.yaml", "td_s: 0\n"));
  EXPECT_TRUE(c.T_b_c.q.isApprox(Quat::Identity()));
  EXPECT_EQ(c.T_b_c.p, Vec3::Zero());
}

TEST(LoadCalibration, RejectsNonRotationsAndBadOffsets) {
  InputError e = catch_input_error([] {
    load_calibration(write_temp("c.yaml", "T_b_c:\n  q_xyzw: [0, 0, 0, 2]\n  p: [0, 0, 0]\n"));
  });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.detail(), "key 'T_b_c.q_xyzw': expected a unit quaternion (norm within 1e-3 of 1), got norm 2.000000");
  e = catch_input_error([] {
    load_calibration(write_temp("c.yaml", "T_b_c:\n  q_xyzw: [0, 0, 0.5, 0.5]\n  p: [0, 0, 0]\n"));
  });
  EXPECT_NE(e.detail().find("expected a unit quaternion"), std::string::npos) << e.what();
  e = catch_input_error([] {
    load_calibration(write_temp("c.yaml", "T_b_c:\n  - [1, 0, 0, 0]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n"
                                          "  - [0, 0, 1, 1]\n"));
  });
  EXPECT_EQ(e.detail(), "key 'T_b_c': the last row of a 4x4 transform must be 0 0 0 1");
  e = catch_input_error([] {
    load_calibration(write_temp("c.yaml", "T_b_c:\n  - [1, 0, 0, 0]\n  - [0, 1, 0, 0]\n  - [0, 0, -1, 0]\n"
                                          "  - [0, 0, 0, 1]\n"));
  });  // a reflection
  EXPECT_NE(e.detail().find("the rotation block must be a rotation"), std::string::npos) << e.what();
  e = catch_input_error([] {
    load_calibration(write_temp("c.yaml", "T_b_c:\n  - [1, 0.01, 0, 0]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n"
                                          "  - [0, 0, 0, 1]\n"));
  });
  EXPECT_NE(e.detail().find("orthonormal within 1e-4"), std::string::npos) << e.what();
  e = catch_input_error([] { load_calibration(write_temp("c.yaml", "T_b_c: identity\n")); });
  EXPECT_NE(e.detail().find("expected {q_xyzw"), std::string::npos) << e.what();
  e = catch_input_error([] { load_calibration(write_temp("c.yaml", "td_s: 2.5\n")); });
  EXPECT_EQ(e.detail(), "key 'td_s': expected a number in [-1, 1], got 2.5");
  e = catch_input_error([] {
    load_calibration(write_temp("c.yaml", "T_b_c:\n  q_xyzw: [0, 0, 0, 1]\n  p: [0, 0, 0]\n  t: [1, 2, 3]\n"));
  });
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.detail(), "unknown key 'T_b_c.t'");
}

TEST(LoadPipeline, SectionsByPathAreReadRelativeToThePipelineFile) {
  const std::filesystem::path file = test::data_path("config/pipeline_paths.yaml");
  const PipelineConfig c = load_pipeline(file);
  expect_same_camera(c.camera, load_camera(repo_config("cameras/tum_fr1.yaml")));
  expect_same_imu(c.imu, load_imu(repo_config("imus/euroc_adis16448.yaml")));
  EXPECT_EQ(c.calibration.td_s, 0.0125);
  ASSERT_EQ(c.sources.size(), 4u);
  EXPECT_EQ(c.sources[0], file);
  EXPECT_EQ(c.sources[1], repo_config("cameras/tum_fr1.yaml"));
  EXPECT_EQ(c.sources[2], repo_config("imus/euroc_adis16448.yaml"));
  EXPECT_EQ(c.sources[3], test::data_path("config/calib_quat.yaml").lexically_normal());
}

TEST(LoadPipeline, SectionsInline) {
  const PipelineConfig c = load_pipeline(test::data_path("config/pipeline_inline.yaml"));
  EXPECT_EQ(c.camera.name, "inline_cam");
  EXPECT_EQ(c.camera.width, 320);
  EXPECT_EQ(c.camera.depth_scale, 1000.0);
  EXPECT_EQ(c.imu.name, "pipeline_inline.imu");
  EXPECT_EQ(c.imu.rate_hz, 400.0);
  EXPECT_EQ(c.calibration.td_s, -0.003);
  EXPECT_LT((c.calibration.T_b_c.p - Vec3(0.05, -0.02, 0.10)).norm(), 1e-15);
  EXPECT_EQ(c.sources.size(), 1u);
}

TEST(LoadPipeline, AbsentSectionsKeepTheDefaults) {
  const PipelineConfig c = load_pipeline(write_temp("p.yaml", "{}\n"));
  expect_same_camera(c.camera, CameraModel{});
  expect_same_imu(c.imu, ImuNoiseParams{});
  EXPECT_EQ(c.calibration.td_s, 0.0);
}

TEST(LoadPipeline, ErrorsNameTheFileThatHoldsTheMistake) {
  // A referenced file that does not exist: the pipeline file and the key's line.
  const std::filesystem::path p1 = write_temp("p.yaml", "# x\ncamera: no_such_camera.yaml\n");
  InputError e = catch_input_error([&] { load_pipeline(p1); });
  EXPECT_EQ(e.file(), p1);
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(e.detail().find("key 'camera': cannot use '"), std::string::npos) << e.what();
  EXPECT_NE(e.detail().find("config file not found"), std::string::npos) << e.what();
  // A mistake inside the referenced file: that file and its line.
  const std::filesystem::path cam = write_temp("cam.yaml", kCamera + "fx_typo: 3\n");
  const std::filesystem::path p2 = write_temp("p2.yaml", "camera: cam.yaml\n");
  e = catch_input_error([&] { load_pipeline(p2); });
  EXPECT_EQ(e.file(), cam);
  EXPECT_EQ(e.line(), 8);
  // Inline: the pipeline file, the dotted key.
  const std::filesystem::path p3 = write_temp("p3.yaml", "camera:\n  fx: 500\n  fy: 500\n  fxx: 1\n");
  e = catch_input_error([&] { load_pipeline(p3); });
  EXPECT_EQ(e.file(), p3);
  EXPECT_EQ(e.detail(), "missing required key 'camera.width' in section 'camera'");
  const std::filesystem::path p4 = write_temp("p4.yaml", "camera: [1, 2]\n");
  EXPECT_EQ(catch_input_error([&] { load_pipeline(p4); }).detail(),
            "key 'camera': expected a file path or an inline map of keys");
  const std::filesystem::path p5 = write_temp("p5.yaml",
                                              "imu:\n  rate_hz: 100\n  gyro_noise_density: -1\n  gyro_random_walk: 1e-5\n"
                                              "  accel_noise_density: 1e-3\n  accel_random_walk: 1e-4\n");
  e = catch_input_error([&] { load_pipeline(p5); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.detail(), "key 'imu.gyro_noise_density': expected a number >= 0, got -1");
  const std::filesystem::path p6 = write_temp("p6.yaml", "camra: x.yaml\n");
  EXPECT_EQ(catch_input_error([&] { load_pipeline(p6); }).detail(), "unknown key 'camra' (did you mean 'camera'?)");
}

TEST(ConfigHash, IsFnv1a64OfTheBytes) {
  // Reference values of FNV-1a 64 (Fowler/Noll/Vo test vectors).
  EXPECT_EQ(config_hash(write_temp("empty", "")), "cbf29ce484222325");
  EXPECT_EQ(config_hash(write_temp("a", "a")), "af63dc4c8601ec8c");
  EXPECT_EQ(config_hash(write_temp("foobar", "foobar")), "85944171f73967e8");
  const std::filesystem::path f = write_temp("cfg.yaml", "a: 1\n");
  const std::string h = config_hash(f);
  EXPECT_EQ(h.size(), 16u);
  EXPECT_NE(config_hash(write_temp("cfg2.yaml", "a: 2\n")), h);
  EXPECT_THROW(config_hash("/nonexistent/vinav.yaml"), InputError);
}

}  // namespace
}  // namespace vinav
