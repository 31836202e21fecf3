// Runs the built `vinav eval` on the reference trajectories: table, JSON, and file:line errors on bad input.
#include <gtest/gtest.h>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"
#include "test_utils.h"

namespace vinav {
namespace {

using test::CliRun;
using test::slurp;
std::filesystem::path temp_file(const std::string& name) { return test::temp_path("cli_eval", name); }
using test::vinav;

const std::string kGt = test::data_path("trajectory_reference/freiburg1_xyz-groundtruth.txt").string();
const std::string kEst = test::data_path("trajectory_reference/freiburg1_xyz-rgbdslam.txt").string();

TEST(CliEval, TableAndJsonReproduceTheScripts) {
  const auto json = temp_file("out.json");
  const CliRun r = vinav("eval --gt " + kGt + " --est " + kEst + " --delta 1 --delta-unit s --json " + json.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("ATE trans (m)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0.013473"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("786"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0.021217"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0.934480"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("in radians: 0.013982"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("3000 groundtruth poses"), std::string::npos) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["ate"]["compared_pose_pairs"], 786);
  EXPECT_NEAR(j["ate"]["trans_m"]["rmse"].get<double>(), 0.013473, 1e-6);
  EXPECT_EQ(j["rpe"]["compared_pose_pairs"], 753);
  EXPECT_EQ(j["rpe"]["delta_unit"], "s");
  EXPECT_NEAR(j["rpe"]["rot_deg"]["rmse"].get<double>(), 0.934480, 1e-4);
  std::filesystem::remove(json);
}

TEST(CliEval, AteOnlyByDefaultAndQuiet) {
  const CliRun r = vinav("eval --quiet --align sim3 --gt " + kGt + " --est " + kEst);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find("RPE"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("alignment sim3 (scale"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(CliEval, BadInputExitsNonZeroNamingFileAndLine) {
  const auto bad = temp_file("bad.tum");
  std::ofstream(bad) << "# frame: x\n1305031102.160407 1 2 3 0 0 0 1\n1305031102.2 1 2 oops 0 0 0 1\n";
  const CliRun r = vinav("eval --gt " + kGt + " --est " + bad.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find(bad.string() + ":3: column"), std::string::npos) << r.err;
  std::filesystem::remove(bad);

  const CliRun none = vinav("eval --gt " + kGt + " --est " + kGt + " --offset 100");
  EXPECT_NE(none.status, 0);
  EXPECT_NE(none.err.find("no estimate stamp lies within"), std::string::npos) << none.err;

  EXPECT_NE(vinav("eval --gt " + kGt).status, 0);  // --est missing
  EXPECT_NE(vinav("eval --gt " + kGt + " --est " + kEst + " --align bogus").status, 0);
  EXPECT_NE(vinav("eval --gt /nonexistent.tum --est " + kEst).status, 0);
}

TEST(CliEval, Help) {
  const CliRun r = vinav("eval --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--delta-unit"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("evaluate_rpe.py"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vinav
