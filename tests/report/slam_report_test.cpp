// The SLAM study's parameter file (Bailey's params.yaml layout): a bad or missing value names file, line and key.
#include "vinav/eval/report/slam_report.h"

#include <gtest/gtest.h>

#include "temp_files.h"
#include "vinav/sensors/errors.h"

namespace vinav {
namespace {

// A study folder whose points are valid and whose params.yaml is `params` (the real file: ../shared/data/bailey_slam).
InputError study_error(const test::TempDir& dir, const std::string& params) {
  dir.write("bailey/landmarks.csv", "x,y\n1,2\n3,4\n");
  dir.write("bailey/waypoints.csv", "x,y\n0,0\n10,0\n");
  dir.write("bailey/params.yaml", params);
  try {
    load_slam_study_data(dir.path() / "bailey", dir.path() / "tables");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError";
  return InputError(dir.path(), 0, "none");
}

TEST(SlamStudyData, ABadParameterNamesFileLineAndKey) {
  const test::TempDir dir;
  InputError e = study_error(dir, "V: {value: 3.0, unit: m/s, source: \"3\"}\nMAXG: {value: steep, unit: rad}\n");
  EXPECT_EQ(e.file(), dir.path() / "bailey" / "params.yaml");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(e.detail().find("key 'MAXG.value': expected a number"), std::string::npos) << e.what();
  e = study_error(dir, "V: {value: 3.0}\n");
  EXPECT_NE(e.detail().find("missing required key 'MAXG'"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace vinav
