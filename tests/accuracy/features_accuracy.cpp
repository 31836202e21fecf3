// Matching quality of every extractor on real TUM fr1_xyz pairs, against per-pair refined reference poses.
//
// Data: ../shared/data/tum_fr1_xyz (300 frames). Pairs k -> k+5 and k -> k+15 for k = 0, 19, …, 285 (16 values);
// rotation tests on the k -> k+5 pairs. How a match is judged: feature_study.h. Prints markdown tables and asserts
// the claims: the default extractor finds at least as many correct matches per pair as cv::SIFT at equal or
// better precision, and keeps precision ≥ 0.9 against a rotated copy at 30°, 45°, 60° and 90°.
// Run: make accuracy, or build-*/features_accuracy (20 min with the 2 cores shared by other jobs; the rotation
// tests of 5 methods take most of it).
#include <gtest/gtest.h>

#include <cstdio>

#include "feature_study.h"
#include "test_utils.h"

namespace vinav {
namespace {

using study::Method;
using study::Totals;

std::shared_ptr<FeatureExtractor> make(const FeatureOptions& o) {
  return std::shared_ptr<FeatureExtractor>(make_feature_extractor(o).release());
}

FeatureOptions ours(const std::string& method, const std::string& pre) {
  FeatureOptions o;
  o.method = method;
  o.preprocessing = pre;
  return o;
}

std::vector<Method> methods() {
  std::vector<Method> m;
  m.push_back({"default (radial R=20σ 4x16, grey)", make(ours("default", "auto"))});
  FeatureOptions o;
  o.method = "sift";
  m.push_back({"cv::SIFT (grey)", make(o)});
  o.method = "orb";
  m.push_back({"cv::ORB 2000 (grey)", make(o)});
  m.push_back({"paper (H, sorted ring r=8 px)", make(ours("paper", "auto"))});
  m.push_back({"paper on grey", make(ours("paper", "grey"))});
  o = ours("radial", "auto");
  o.ring.radius_sigmas = 10;
  o.ring.samples = 25;
  m.push_back({"radial R=10σ 4x16 (study's radial10_4x16)", make(o), false});
  o = ours("radial", "auto");
  o.ring.rings = 8;
  m.push_back({"radial R=20σ 8x16 (128-D)", make(o), false});
  o = ours("radial", "auto");
  o.ring.harmonics = 1;
  m.push_back({"radial R=20σ 4x16 + 1st harmonic (128-D)", make(o), false});
  o = ours("radial", "auto");
  o.ring.samples = 25;
  m.push_back({"radial R=20σ 4x16, 25x25 samples (faster)", make(o), false});
  o = ours("radial", "auto");
  o.ring.polar_sampling = true;
  m.push_back({"radial R=20σ 4x16 polar sampling", make(o), false});
  for (const char* pre : {"E", "H", "C_lambda"})
    m.push_back({std::string("default on ") + pre, make(ours("default", pre)), false});
  m.push_back({"cv::SIFT on H", std::make_shared<study::ChannelSift>(ColourChannel::kH), false});
  m.push_back({"cv::SIFT on C_lambda", std::make_shared<study::ChannelSift>(ColourChannel::kCLambda), false});
  return m;
}

void print_table(const std::string& title, const std::vector<std::string>& names,
                 const std::vector<std::pair<std::string, const std::vector<Totals>*>>& cols, bool with_features) {
  std::printf("\n### %s\n\n| method |", title.c_str());
  for (const auto& c : cols) std::printf(" %s |", c.first.c_str());
  std::printf("\n|---|");
  for (size_t i = 0; i < cols.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (size_t j = 0; j < names.size(); ++j) {
    if (cols[0].second->at(j).pairs == 0) continue;
    std::printf("| %s |", names[j].c_str());
    for (const auto& c : cols) {
      const Totals& t = c.second->at(j);
      if (with_features)
        std::printf(" %.0f / %.0f / **%.1f** / %.3f |", t.per_pair(t.features), t.per_pair(t.matches),
                    t.per_pair(t.correct), t.precision());
      else
        std::printf(" **%.1f** / %.3f |", t.per_pair(t.correct), t.precision());
    }
    std::printf("\n");
  }
  std::fflush(stdout);
}

TEST(FeaturesAccuracy, RealPairsAndRotations) {
  const auto root = test::shared_data_path("tum_fr1_xyz");
  if (!std::filesystem::exists(root / "rgb.txt")) GTEST_SKIP() << "no " << root;
  study::StudyOptions so;
  so.root = root;
  for (int k = 0; k <= 285; k += 19) so.ks.push_back(k);
  const std::vector<Method> ms = methods();
  const study::StudyResult r = run_study(ms, so);

  int kept5 = 0, kept15 = 0;
  std::vector<double> dt, dr;
  for (const auto& p : r.references) {
    if (!p.accepted) continue;
    (p.gap == 5 ? kept5 : kept15)++;
    dt.push_back(p.dt_cm);
    dr.push_back(p.drot_deg);
  }
  std::sort(dt.begin(), dt.end());
  std::sort(dr.begin(), dr.end());
  std::printf("\nReference poses: %d of %zu pairs kept at gap 5, %d of %zu at gap 15; refinement moved mocap by a median "
              "%.2f cm / %.2f deg\n", kept5, so.ks.size(), kept15, so.ks.size(), dt.empty() ? 0 : dt[dt.size() / 2],
              dr.empty() ? 0 : dr[dr.size() / 2]);
  print_table("Pairs: features / matches / correct matches per pair / precision (ratio 0.8, < 3 px vs refined pose)",
              r.methods, {{"k → k+5", &r.by_gap.at(5)}, {"k → k+15", &r.by_gap.at(15)}}, true);
  print_table("Same pairs judged against raw mocap (why the reference is refined): correct / precision", r.methods,
              {{"k → k+5", &r.raw_mocap_by_gap.at(5)}, {"k → k+15", &r.raw_mocap_by_gap.at(15)}}, false);
  std::vector<std::pair<std::string, const std::vector<Totals>*>> self, pose;
  for (const auto& [a, v] : r.by_angle_self) self.push_back({std::to_string(int(a)) + "°", &v});
  for (const auto& [a, v] : r.by_angle) pose.push_back({std::to_string(int(a)) + "°", &v});
  print_table("Rotation, frame k against its own copy rotated about the centre (known homography, < 3 px): correct / "
              "precision", r.methods, self, false);
  print_table("Rotation, pair k → k+5 with k+5 rotated (refined pose then the rotation, < 3 px): correct / precision",
              r.methods, pose, false);
  std::printf("\nExtraction time per frame (ms, inside this run, machine shared; see features_bench for the ratio):");
  for (size_t j = 0; j < ms.size(); ++j) {
    const Totals& t = r.by_gap.at(5)[j];
    std::printf(" %s %.0f;", ms[j].name.c_str(), t.extractions ? t.ms / t.extractions : 0.0);
  }
  std::printf("\n");

  EXPECT_GE(kept5, 12);
  EXPECT_GE(kept15, 8);
  const size_t def = 0, sift = 1;
  for (int gap : {5, 15}) {
    const Totals& d = r.by_gap.at(gap)[def];
    const Totals& s = r.by_gap.at(gap)[sift];
    EXPECT_GE(d.per_pair(d.correct), s.per_pair(s.correct)) << "gap " << gap << ": default finds fewer correct matches";
    EXPECT_GE(d.precision(), s.precision()) << "gap " << gap << ": default is less precise than cv::SIFT";
  }
  for (const auto& [a, v] : r.by_angle_self) EXPECT_GE(v[def].precision(), 0.9) << "rotation " << a << " deg";
}

}  // namespace
}  // namespace vinav
