// Pipeline files: default.yaml equals the options structs' defaults and lists every key; to_yaml round trips;
// errors in the options sections name file, line and dotted key.
#include <gtest/gtest.h>

#include <fstream>

#include "config_test_utils.h"
#include "test_utils.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/config/config_reader.h"

namespace vinav {
namespace {

using test::catch_input_error;
using test::repo_config;
using test::write_temp;

/// What default.yaml must load to: every options struct at its in-class default, the named sensor files.
PipelineConfig expected_default() {
  PipelineConfig c;
  c.camera = load_camera(repo_config("cameras/tum_fr1.yaml"));
  c.imu = load_imu(repo_config("imus/euroc_adis16448.yaml"));
  c.fusion.filter.imu = c.imu;
  return c;
}

TEST(DefaultPipeline, LoadsToExactlyTheStructDefaults) {
  const PipelineConfig loaded = load_pipeline(repo_config("pipelines/default.yaml"));
  // to_yaml writes every field with the shortest text that reads back to the same value: equal text, equal values.
  EXPECT_EQ(to_yaml(loaded, false), to_yaml(expected_default(), false))
      << "config/pipelines/default.yaml has drifted from the options structs' defaults";
  ASSERT_EQ(loaded.sources.size(), 3u);
  EXPECT_EQ(loaded.sources[1], repo_config("cameras/tum_fr1.yaml"));
  EXPECT_EQ(loaded.sources[2], repo_config("imus/euroc_adis16448.yaml"));
  EXPECT_TRUE(loaded.calibration.T_b_c.q.isApprox(Quat::Identity()));
  EXPECT_EQ(loaded.calibration.T_b_c.p, Vec3::Zero());
  EXPECT_EQ(loaded.calibration.td_s, 0.0);
}

TEST(DefaultPipeline, ListsEveryKeyTheLoaderKnows) {
  ConfigReader r = ConfigReader::open(repo_config("pipelines/default.yaml"));
  PipelineConfig c;
  read_pipeline(r, c);
  r.finish();
  const std::vector<std::string> absent = r.absent_keys();
  std::string list;
  for (const std::string& k : absent) list += " " + k;
  EXPECT_TRUE(absent.empty()) << "keys missing from config/pipelines/default.yaml:" << list;
}

TEST(DefaultPipeline, OptionsStructsHaveNotGrownUnnoticed) {
  // A tripwire (x86-64, libstdc++): when a struct gains or changes a field, add it to eval/config/src/config_options.cpp
  // and config/pipelines/default.yaml, then update the size here.
  EXPECT_EQ(sizeof(FeatureOptions), 256u) << "FeatureOptions changed";
  EXPECT_EQ(sizeof(DogDetectorOptions), 72u) << "DogDetectorOptions changed";
  EXPECT_EQ(sizeof(RingDescriptorOptions), 88u) << "RingDescriptorOptions changed";
  EXPECT_EQ(sizeof(OpenCvFeatureOptions), 24u) << "OpenCvFeatureOptions changed";
  EXPECT_EQ(sizeof(VoOptions), 368u) << "VoOptions changed";
  EXPECT_EQ(sizeof(MatchOptions), 16u) << "MatchOptions changed";
  EXPECT_EQ(sizeof(DepthSamplingOptions), 16u) << "DepthSamplingOptions changed";
  EXPECT_EQ(sizeof(RansacOptions), 104u) << "RansacOptions changed";
  EXPECT_EQ(sizeof(AbsoluteOrientationOptions), 40u) << "AbsoluteOrientationOptions changed";
  EXPECT_EQ(sizeof(PoseRefinementOptions), 56u) << "PoseRefinementOptions changed";
  EXPECT_EQ(sizeof(FilterOptions), 288u) << "FilterOptions changed";
  EXPECT_EQ(sizeof(SinsOptions), 72u) << "SinsOptions changed";
  EXPECT_EQ(sizeof(FadingOptions), 40u) << "FadingOptions changed";
  EXPECT_EQ(sizeof(RobustOptions), 40u) << "RobustOptions changed";
  EXPECT_EQ(sizeof(CouplingOptions), 96u) << "CouplingOptions changed";
  EXPECT_EQ(sizeof(FusionOptions), 480u) << "FusionOptions changed";
  EXPECT_EQ(sizeof(AlignmentOptions), 64u) << "AlignmentOptions changed";
  EXPECT_EQ(sizeof(StandstillOptions), 40u) << "StandstillOptions changed";
}

TEST(PipelineConfig, ToYamlRoundTripsEveryEnumAndNonDefaultValues) {
  PipelineConfig c = expected_default();
  c.camera = load_camera(repo_config("cameras/tum_fr2.yaml"));
  c.imu = load_imu(repo_config("imus/xsens_mti.yaml"));
  c.calibration = load_calibration(test::data_path("config/calib_quat.yaml"));
  c.features.method = "paper";
  c.features.preprocessing = "H";
  c.features.detector.max_keypoints = 777;
  c.features.detector.upsample = true;
  c.features.ring.variant = RingVariant::kPaper;
  c.features.c_lambda_epsilon = 0.0123f;
  c.features.opencv.sift_contrast_threshold = 0.0314159;
  c.vo.mode = VoMode::FrameToFrame;
  c.vo.matching.ratio = 0.7;
  c.vo.matching.mutual_check = true;
  c.vo.ransac.refit.method = AbsoluteOrientationMethod::PaperAdjustment;
  c.vo.ransac.seed = 123456789012345ull;
  c.vo.refinement.huber_px = 2.25;
  c.vo.keyframe_rotation_rad = 0.1 + 0.2;  // a value with no short decimal form
  c.fusion.filter.sins.gravity = SinsOptions::Gravity::Normal;
  c.fusion.filter.sins.latitude_deg = 48.15;
  c.fusion.filter.fading.mode = FadingOptions::Mode::PerGroup;
  c.fusion.filter.robust.mode = RobustOptions::Mode::HardGate;
  c.fusion.filter.q_scale = 0.01;
  c.fusion.filter.max_clones = 7;
  c.fusion.coupling.mode = CouplingOptions::Mode::Relative;
  c.fusion.coupling.world_is_filter_world = true;
  c.alignment.standstill.window_s = 0.75;
  c.fusion.zupt = true;
  c.fusion.zupt_sigma_mps = 0.02;
  c.fusion.ground_vehicle = true;
  c.fusion.ground_vehicle_sigma_mps = 0.05;
  c.fusion.standstill.accel_std_max = 0.123;
  c.fusion.record_imu_rate = false;
  c.alignment.yaw_rad = -1.5;
  c.fusion.filter.imu = c.imu;
  c.fusion.coupling.T_b_c = c.calibration.T_b_c;
  c.fusion.coupling.td_s = c.calibration.td_s;

  const std::string text = to_yaml(c);
  const PipelineConfig back = load_pipeline(write_temp("p.yaml", text));
  EXPECT_EQ(to_yaml(back), text);
  EXPECT_EQ(back.vo.keyframe_rotation_rad, 0.1 + 0.2);
  EXPECT_EQ(back.features.c_lambda_epsilon, 0.0123f);
  EXPECT_EQ(back.vo.ransac.seed, 123456789012345ull);
  EXPECT_EQ(back.fusion.filter.fading.mode, FadingOptions::Mode::PerGroup);
  EXPECT_EQ(back.fusion.filter.imu.name, "xsens_mti");
  EXPECT_EQ(back.fusion.filter.imu.gyro_bias_tau, c.imu.gyro_bias_tau);
  EXPECT_EQ(back.fusion.coupling.td_s, 0.0125);
  EXPECT_TRUE(back.fusion.ground_vehicle);
  EXPECT_EQ(back.fusion.ground_vehicle_sigma_mps, 0.05);
  EXPECT_LT((back.fusion.coupling.T_b_c.p - Vec3(0.05, -0.02, 0.10)).norm(), 1e-15);
  EXPECT_TRUE(back.fusion.coupling.T_b_c.q.isApprox(c.calibration.T_b_c.q, 1e-15));
}

TEST(PipelineConfig, TheWrittenCommentOfANameListsTheNamesItTakes) {
  // The allowed names are written once (feature_factory.h): the comment to_yaml writes comes from that list.
  const std::string text = to_yaml(PipelineConfig{});
  EXPECT_NE(text.find("  method: default                             # default | paper | radial | sift | orb\n"),
            std::string::npos) << text;
  EXPECT_NE(text.find("  preprocessing: auto                         # input channel: auto | grey | E | H | C_lambda\n"),
            std::string::npos) << text;
}

TEST(PipelineConfig, AKeyChangesOnlyItsField) {
  const PipelineConfig c = load_pipeline(write_temp("p.yaml",
                                                    "vo:\n"
                                                    "  matching:\n"
                                                    "    ratio: 0.6\n"
                                                    "filter:\n"
                                                    "  fading:\n"
                                                    "    mode: single\n"));
  PipelineConfig expected;
  expected.vo.matching.ratio = 0.6;
  expected.fusion.filter.fading.mode = FadingOptions::Mode::Single;
  EXPECT_EQ(to_yaml(c, false), to_yaml(expected, false));
}

TEST(PipelineConfig, OptionErrorsNameFileLineAndDottedKey) {
  InputError e = catch_input_error([] { load_pipeline(write_temp("p.yaml", "vo:\n  mode: sideways\n")); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.detail(), "key 'vo.mode': expected one of 'frame_to_keyframe', 'frame_to_frame', got 'sideways'");
  e = catch_input_error([] {
    load_pipeline(write_temp("p.yaml", "vo:\n  ransac:\n    refit:\n      methd: paper\n"));
  });
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.detail(), "unknown key 'vo.ransac.refit.methd' (did you mean 'vo.ransac.refit.method'?)");
  e = catch_input_error([] { load_pipeline(write_temp("p.yaml", "filter:\n  fading:\n    rho: 1.0\n")); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.detail(), "key 'filter.fading.rho': expected a number in (0, 1), got 1");
  e = catch_input_error([] { load_pipeline(write_temp("p.yaml", "features:\n  detector:\n    octaves: 2.5\n")); });
  EXPECT_EQ(e.detail(), "key 'features.detector.octaves': expected an integer, got '2.5'");
  e = catch_input_error([] { load_pipeline(write_temp("p.yaml", "coupling:\n  mode: tight\n")); });
  EXPECT_EQ(e.detail(), "key 'coupling.mode': expected one of 'auto', 'absolute', 'relative', 'offset', got 'tight'");
  // Each enum's names come from its own table: one name per value ('group', not also its spelling 'per_group').
  e = catch_input_error([] { load_pipeline(write_temp("p.yaml", "filter:\n  fading:\n    mode: double\n")); });
  EXPECT_EQ(e.detail(), "key 'filter.fading.mode': expected one of 'off', 'single', 'group', got 'double'");
  e = catch_input_error([] { load_pipeline(write_temp("p.yaml", "features:\n  ring:\n    variant: square\n")); });
  EXPECT_EQ(e.detail(), "key 'features.ring.variant': expected one of 'paper', 'radial', got 'square'");
  e = catch_input_error([] {
    load_pipeline(write_temp("p.yaml", "vo:\n  ransac:\n    refit:\n      method: svd\n"));
  });
  EXPECT_EQ(e.detail(), "key 'vo.ransac.refit.method': expected one of 'closed_form', 'paper', 'four_point', got 'svd'");
  // The names of features.method and .preprocessing are FeatureOptions' lists (feature_factory.h).
  e = catch_input_error([] { load_pipeline(write_temp("p.yaml", "features:\n  method: surf\n")); });
  EXPECT_EQ(e.detail(), "key 'features.method': expected one of 'default', 'paper', 'radial', 'sift', 'orb', got 'surf'");
  e = catch_input_error([] { load_pipeline(write_temp("p.yaml", "features:\n  preprocessing: hsv\n")); });
  EXPECT_EQ(e.detail(), "key 'features.preprocessing': expected one of 'auto', 'grey', 'E', 'H', 'C_lambda', got 'hsv'");
  // The imu model and the extrinsic are written once: not keys of filter / coupling.
  e = catch_input_error([] { load_pipeline(write_temp("p.yaml", "coupling:\n  td_s: 0.01\n")); });
  EXPECT_EQ(e.detail(), "unknown key 'coupling.td_s'");
  e = catch_input_error([] { load_pipeline(write_temp("p.yaml", "filter:\n  imu: x.yaml\n")); });
  EXPECT_EQ(e.detail(), "unknown key 'filter.imu'");
}

TEST(PipelineConfig, CrossFieldChecksUseTheStructsIsValid) {
  // Each key is in range, the pair is not: RansacOptions::IsValid says so, at the section's line.
  InputError e = catch_input_error([] {
    load_pipeline(write_temp("p.yaml", "# x\nvo:\n  ransac:\n    min_iterations: 50\n    max_iterations: 10\n"));
  });
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(e.detail(), "key 'vo.ransac.max_iterations': need min_iterations <= max_iterations");
  e = catch_input_error([] {
    load_pipeline(write_temp("p.yaml", "alignment:\n  min_static_s: 0.1\n"));
  });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.detail(), "key 'alignment.min_static_s': expected a number >= 0.5 (at least the standstill window), got 0.1");
  e = catch_input_error([] {
    load_pipeline(write_temp("p.yaml", "features:\n  detector:\n    grid_cols: 0\n"));
  });
  EXPECT_NE(e.detail().find("grid_cols and grid_rows"), std::string::npos) << e.what();
  // A rule whose key the file does not give is reported at the deepest section of its path the file gives.
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.detail(), "invalid section 'features.detector': grid_rows: grid_cols and grid_rows must both be 0 "
                        "(no bucketing) or both > 0");
}

// The ranges are written once, in each options struct's IsValid (FieldCheck); a broken one is reported at its key's
// line as file:line key 'section.member.key': reason. One bad value per struct family.
TEST(PipelineConfig, RangesAreTheStructsIsValidReportedAtTheKeysLine) {
  struct Case {
    std::string yaml;
    int line;
    std::string detail;
  };
  const std::vector<Case> cases = {
      // frontend: detector, ring descriptor, descriptor matching, RANSAC and its refit, refinement, VO
      {"features:\n  detector:\n    octaves: 13\n", 3,
       "key 'features.detector.octaves': expected an integer in [0, 12], got 13"},
      {"features:\n  detector:\n    sigma: 0.8\n    assumed_blur: 0.9\n", 4,
       "key 'features.detector.assumed_blur': expected a number in [0, 0.8) (below sigma), got 0.9"},
      {"features:\n  c_lambda_epsilon: 0\n", 2, "key 'features.c_lambda_epsilon': expected a number > 0, got 0"},
      {"features:\n  opencv:\n    max_features: -1\n", 3,
       "key 'features.opencv.max_features': expected an integer in [0, 1000000], got -1"},
      {"features:\n  ring:\n    rings: 33\n", 3, "key 'features.ring.rings': expected an integer in [1, 32], got 33"},
      {"features:\n  ring:\n    clamp: 0\n", 3, "key 'features.ring.clamp': expected a number in (0, 1], got 0"},
      {"features:\n  ring:\n    variant: paper\n    harmonics: 2\n", 4,
       "key 'features.ring.harmonics': harmonics apply to the radial variant only"},
      {"vo:\n  matching:\n    ratio: 1.5\n", 3, "key 'vo.matching.ratio': expected a number in (0, 1], got 1.5"},
      {"vo:\n  depth:\n    max_relative_jump: 1\n", 3,
       "key 'vo.depth.max_relative_jump': expected a number in (0, 1), got 1"},
      {"vo:\n  ransac:\n    confidence: 1\n", 3, "key 'vo.ransac.confidence': expected a number in (0, 1), got 1"},
      {"vo:\n  ransac:\n    refit:\n      degenerate_ratio: 0\n", 4,
       "key 'vo.ransac.refit.degenerate_ratio': expected a number in (0, 1), got 0"},
      {"vo:\n  refinement:\n    min_observations: 3\n", 3,
       "key 'vo.refinement.min_observations': expected an integer in [4, 1000000], got 3"},
      {"vo:\n  keyframe_min_inlier_ratio: 1\n", 2,
       "key 'vo.keyframe_min_inlier_ratio': expected a number in [0, 1), got 1"},
      // estimation: filter, SINS, fading, robust update, fusion driver, standstill, alignment
      {"filter:\n  q_scale: 0\n", 2, "key 'filter.q_scale': expected a number > 0, got 0"},
      {"filter:\n  max_clones: 51\n", 2, "key 'filter.max_clones': expected an integer in [1, 50], got 51"},
      {"filter:\n  sins:\n    heading_deg: 400\n", 3,
       "key 'filter.sins.heading_deg': expected a number in [-360, 360], got 400"},
      {"filter:\n  fading:\n    lambda_max: 0.5\n", 3, "key 'filter.fading.lambda_max': expected a number >= 1, got 0.5"},
      {"filter:\n  robust:\n    huber_probability: 0.9\n    reject_probability: 0.8\n", 4,
       "key 'filter.robust.reject_probability': expected a number in (0.9, 1) (above huber_probability), got 0.8"},
      {"fusion:\n  zupt_sigma_mps: 0\n", 2, "key 'fusion.zupt_sigma_mps': expected a number > 0, got 0"},
      {"fusion:\n  standstill:\n    window_s: -1\n", 3,
       "key 'fusion.standstill.window_s': expected a number > 0, got -1"},
      {"alignment:\n  yaw_rad: 8\n", 2, "key 'alignment.yaw_rad': expected a number in [-7, 7], got 8"},
      // sensors: an inline camera, IMU and calibration
      {"calibration:\n  td_s: -2\n", 2, "key 'calibration.td_s': expected a number in [-1, 1], got -2"},
      {"camera:\n  width: 640\n  height: 480\n  fx: -500\n  fy: 500\n  cx: 320\n  cy: 240\n"
       "  distortion: [0, 0, 0, 0, 0]\n", 4, "key 'camera.fx': expected a number > 0, got -500"},
  };
  for (const Case& c : cases) {
    const std::filesystem::path file = write_temp("p.yaml", c.yaml);
    const InputError e = catch_input_error([&] { load_pipeline(file); });
    EXPECT_EQ(e.line(), c.line) << c.yaml;
    EXPECT_EQ(e.detail(), c.detail) << c.yaml;
    EXPECT_EQ(std::string(e.what()), file.string() + ":" + std::to_string(c.line) + ": " + c.detail) << c.yaml;
  }
}

TEST(PipelineConfig, ComposesWithAPresetAppliedBeforeTheKeys) {
  // read_pipeline over an open reader: a caller sets its preset first, the file's keys then override it.
  ConfigReader r = ConfigReader::parse("vo:\n  local_keyframes: 3\n", "preset.yaml");
  PipelineConfig c;
  c.vo.mode = VoMode::FrameToFrame;  // the preset
  c.vo.local_keyframes = 9;
  read_pipeline(r, c);
  r.finish();
  EXPECT_EQ(c.vo.mode, VoMode::FrameToFrame);
  EXPECT_EQ(c.vo.local_keyframes, 3);
}

}  // namespace
}  // namespace vinav
