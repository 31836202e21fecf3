// The `kinect:` section of a pipeline file: overrides read with their ranges, bad values named by file, line and key.
#include "vinav/eval/config/kinect_config.h"

#include <gtest/gtest.h>

#include "config_test_utils.h"
#include "vinav/eval/config/config.h"

namespace vinav {
namespace {

using test::write_temp;

TEST(KinectConfig, OverridesAreReadAndTheRestStaysEmpty) {
  const auto file = write_temp("p.yaml",
                               "kinect:\n"
                               "  ir: {width: 640, height: 480, fx: 580.5, fy: 581.5, cx: 320.25, cy: 240.5,\n"
                               "       distortion: [0, 0, 0, 0, 0]}\n"
                               "  T_rgb_ir: {q_xyzw: [0, 0, 0, 1], p: [0.025, 0, 0]}\n"
                               "  disparity_c1: -0.0029\n");
  EXPECT_NO_THROW(load_pipeline(file));
  const KinectOverrides k = load_kinect_overrides(file);
  ASSERT_TRUE(k.ir && k.T_rgb_ir && k.disparity);
  EXPECT_EQ(k.ir->fx, 580.5);
  EXPECT_EQ(k.ir->cy, 240.5);
  EXPECT_EQ(k.T_rgb_ir->p, Vec3(0.025, 0, 0));
  EXPECT_EQ(k.disparity->c1, -0.0029);
  EXPECT_EQ(k.disparity->c0, DisparityModel{}.c0);  // left out: the default calibration's
  const KinectOverrides none = load_kinect_overrides(write_temp("q.yaml", "vo: {}\n"));
  EXPECT_FALSE(none.ir || none.T_rgb_ir || none.disparity);
}

TEST(KinectConfig, BadValuesNameFileLineAndKey) {
  struct Case {
    std::string yaml, key;
    int line;
  };
  for (const Case& c : std::vector<Case>{
           {"vo: {}\nkinect:\n  disparity_c1: 0.003\n", "kinect.disparity_c1", 3},
           {"kinect:\n  disparity_c0: -1\n", "kinect.disparity_c0", 2},
           {"kinect:\n  T_rgb_ir: {q_xyzw: [0, 0, 0, 2], p: [0, 0, 0]}\n", "kinect.T_rgb_ir.q_xyzw", 2},
           {"kinect:\n  ir: {width: 640, height: 480, fx: -1, fy: 1, cx: 0, cy: 0, distortion: [0, 0, 0, 0, 0]}\n",
            "kinect.ir.fx", 2},
           {"kinect:\n  disparity_c2: 1\n", "kinect.disparity_c2", 2},
       }) {
    const auto file = write_temp("bad.yaml", c.yaml);
    for (int reader = 0; reader < 2; ++reader) {
      const InputError e = test::catch_input_error([&] {
        if (reader == 0) load_pipeline(file);
        else load_kinect_overrides(file);
      });
      EXPECT_EQ(e.file(), file) << c.yaml;
      EXPECT_EQ(e.line(), c.line) << c.yaml << e.what();
      EXPECT_NE(std::string(e.what()).find(c.key), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace vinav
