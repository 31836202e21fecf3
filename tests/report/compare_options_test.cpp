// CompareOptions: `vinav compare`'s rules, named by the argument that breaks one.
#include <gtest/gtest.h>

#include <string>

#include "test_utils.h"
#include "vinav/eval/report/compare.h"

namespace vinav {
namespace {

TEST(CompareOptions, RulesNameTheArgument) {
  CompareOptions o;
  EXPECT_EQ(test::why_invalid(o), "RUN_DIR: compare needs at least one run folder");
  o.runs = {"run"};
  EXPECT_EQ(test::why_invalid(o), "");
  o.rpe_delta_s = 0;  // > 0: the end is open
  EXPECT_EQ(test::why_invalid(o), "--delta: expected a number > 0 (s), got 0");
  o.rpe_delta_s = 1;
  o.max_difference_s = -0.02;
  EXPECT_EQ(test::why_invalid(o), "--max-dt: expected a number > 0 (s), got -0.02");
}

}  // namespace
}  // namespace vinav
