// LiveRunOptions: the run's own rules after the pipeline's, each named by its field.
#include "vinav/eval/run/live_run.h"

#include <gtest/gtest.h>

#include <string>

#include "test_utils.h"

namespace vinav {
namespace {

TEST(LiveRunOptions, RulesNameTheField) {
  LiveRunOptions o;
  EXPECT_EQ(test::why_invalid(o), "out: the run folder must be given");
  o.out = "run";
  EXPECT_EQ(test::why_invalid(o), "");
  o.pipeline.frame_queue = 0;  // the pipeline's reason, under its own key
  EXPECT_EQ(test::why_invalid(o), "frame_queue: expected an integer >= 1, got 0");
  o.pipeline = LivePipelineOptions{};
  o.duration_s = -1;  // 0 (no limit) is allowed
  EXPECT_EQ(test::why_invalid(o), "duration_s: expected a number >= 0, got -1");
  o.duration_s = 0;
  o.max_frames = -1;
  EXPECT_EQ(test::why_invalid(o), "max_frames: expected an integer >= 0, got -1");
}

}  // namespace
}  // namespace vinav
