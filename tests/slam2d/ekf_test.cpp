// 2-D EKF-SLAM: noise-free runs follow the truth exactly, short-horizon NEES inside its χ² bounds with known
// association, gating rejects planted outliers, fading behaves as specified, the Monte-Carlo is deterministic.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

#include "test_world.h"
#include "vinav/estimation/chi2.h"
#include "vinav/estimation/slam2d/ekf.h"
#include "vinav/estimation/slam2d/montecarlo.h"

namespace vinav::slam2d {
namespace {

double vehicle_nees(const Ekf& ekf, const Pose2& truth) {
  Eigen::Vector3d e = ekf.pose() - truth;
  e.z() = wrap_angle(e.z());
  return e.dot(ekf.pose_covariance().ldlt().solve(e));
}

TEST(Slam2dEkf, NoiseFreeRunFollowsTheTruePathExactly) {
  const World world = test::web_map();
  SimOptions sim_opt;
  sim_opt.control_noise = false;
  sim_opt.sensor_noise = false;
  for (bool known : {false, true}) {
    FilterOptions fopt;
    fopt.known_association = known;
    Simulator sim(world, sim_opt, 3);
    Ekf ekf(fopt, sim_opt.Q(), sim_opt.R(), sim_opt.vehicle.wheelbase);
    SimStep s;
    double max_pos = 0.0, max_phi = 0.0;
    int associated = 0, added = 0, discarded = 0;
    while (sim.next(&s)) {
      ekf.predict(s.v_noisy, s.g_noisy, sim_opt.vehicle.dt);
      if (s.scan) {
        const ScanReport r = ekf.process_scan(s.observations);
        associated += r.associated;
        added += r.added;
        discarded += r.discarded;
      }
      max_pos = std::max(max_pos, (ekf.pose().head<2>() - s.truth.head<2>()).norm());
      max_phi = std::max(max_phi, std::abs(wrap_angle(ekf.pose().z() - s.truth.z())));
    }
    EXPECT_LT(max_pos, 1e-9) << "known=" << known;
    EXPECT_LT(max_phi, 1e-12) << "known=" << known;
    EXPECT_EQ(added, 30) << "one slot per landmark ever seen";
    EXPECT_EQ(discarded, 0);
    EXPECT_GT(associated, 900);
    for (int j = 0; j < ekf.num_landmarks(); ++j) {
      double best = 1e9;
      for (const Point2& l : world.landmarks) best = std::min(best, (ekf.landmark(j) - l).norm());
      EXPECT_LT(best, 1e-9);
    }
  }
}

// Over the first 40 s (the first two landmark groups, before the linearisation errors accumulate) the EKF with
// known association is consistent: the 30-run average NEES stays inside its 95 % bounds at nearly every scan.
TEST(Slam2dEkf, ShortHorizonNeesInsideBoundsWithKnownAssociation) {
  const World world = test::web_map();
  SimOptions sim_opt;
  FilterOptions fopt;
  fopt.known_association = true;
  const int runs = 30;
  const double horizon_s = 40.0;
  std::vector<double> sum;  // per scan
  for (int r = 0; r < runs; ++r) {
    Simulator sim(world, sim_opt, 1000 + r);
    Ekf ekf(fopt, sim_opt.Q(), sim_opt.R(), sim_opt.vehicle.wheelbase);
    SimStep s;
    size_t k = 0;
    while (sim.next(&s) && s.t <= horizon_s) {
      ekf.predict(s.v_noisy, s.g_noisy, sim_opt.vehicle.dt);
      if (!s.scan) continue;
      ekf.process_scan(s.observations);
      if (sum.size() <= k) sum.push_back(0.0);
      sum[k++] += vehicle_nees(ekf, s.truth);
    }
  }
  const double lo = chi2_quantile(0.025, 3.0 * runs) / runs, hi = chi2_quantile(0.975, 3.0 * runs) / runs;
  int inside = 0;
  double mean = 0.0;
  for (double v : sum) {
    inside += (v / runs >= lo && v / runs <= hi);
    mean += v / runs;
  }
  mean /= sum.size();
  EXPECT_GE(static_cast<double>(inside) / sum.size(), 0.85) << "scans inside [" << lo << ", " << hi << "]";
  EXPECT_GT(mean, 2.5);
  EXPECT_LT(mean, 3.5);
}

// Builds a filter that has mapped the first landmarks (noise-free, so the state is exactly the truth).
struct MappedFilter {
  World world = test::web_map();
  SimOptions sim_opt;
  Simulator sim{world, [] {
                  SimOptions o;
                  o.control_noise = o.sensor_noise = false;
                  return o;
                }(),
                5};
  Ekf ekf{FilterOptions{}, sim_opt.Q(), sim_opt.R(), sim_opt.vehicle.wheelbase};
  SimStep last;
  MappedFilter() {
    // Drive 20 s; stop right before a scan that sees at least one landmark.
    SimStep s;
    while (sim.next(&s)) {
      ekf.predict(s.v_noisy, s.g_noisy, sim_opt.vehicle.dt);
      if (s.scan && s.t > 20.0 && !s.observations.empty()) {
        last = s;
        return;
      }
      if (s.scan) ekf.process_scan(s.observations);
    }
  }
};

TEST(Slam2dEkf, GatingRejectsAPlantedOutlier) {
  MappedFilter base;
  ASSERT_GT(base.ekf.num_landmarks(), 0);
  const std::vector<Observation> clean = base.last.observations;
  const Observation& o = clean.front();

  // The true observation associates with its own slot at small NIS.
  const ObservationOutcome good = base.ekf.associate(o.z);
  ASSERT_EQ(good.kind, ObservationOutcome::Kind::Associated);
  EXPECT_LT(good.nis, 1e-6);

  // An outlier off in range by the amount that puts its NIS at 10 (between gate_reject 4 and gate_augment 25):
  // discarded as ambiguous, no update from it. An outlier 34° off in bearing, far from every landmark: becomes
  // a new landmark, never an update of an existing one.
  const int slot = good.slot;
  Eigen::Matrix<double, 2, 3> Hv;
  Eigen::Matrix2d Hl;
  observe_landmark(base.ekf.pose(), base.ekf.landmark(slot), &Hv, &Hl);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, base.ekf.state().size());
  H.leftCols(3) = Hv;
  H.block<2, 2>(0, 3 + 2 * slot) = Hl;
  const Eigen::Matrix2d S = H * base.ekf.covariance() * H.transpose() + base.sim_opt.R();
  const double offset = std::sqrt(10.0 / S.inverse()(0, 0));
  std::vector<Observation> planted = clean;
  Observation ambiguous = o, far = o;
  ambiguous.z.x() += offset;
  far.z.y() += 0.6;
  planted.push_back(ambiguous);
  planted.push_back(far);
  {
    const ObservationOutcome a = base.ekf.associate(ambiguous.z);
    EXPECT_EQ(a.kind, ObservationOutcome::Kind::Discarded);
    EXPECT_EQ(base.ekf.associate(far.z).kind, ObservationOutcome::Kind::NewLandmark);
  }
  MappedFilter with_outliers;  // the same deterministic state
  const int before = base.ekf.num_landmarks();
  const ScanReport r_clean = base.ekf.process_scan(clean);
  const ScanReport r_out = with_outliers.ekf.process_scan(planted);
  EXPECT_EQ(r_out.associated, r_clean.associated);
  EXPECT_EQ(r_out.discarded, r_clean.discarded + 1);
  EXPECT_EQ(r_out.added, r_clean.added + 1);
  EXPECT_EQ(r_out.outcomes[clean.size()].kind, ObservationOutcome::Kind::Discarded);
  EXPECT_EQ(r_out.outcomes[clean.size() + 1].kind, ObservationOutcome::Kind::NewLandmark);
  // The vehicle and the existing map are updated exactly as without the outliers.
  EXPECT_LT((with_outliers.ekf.pose() - base.ekf.pose()).norm(), 1e-12);
  const int n = 3 + 2 * before;
  EXPECT_LT((with_outliers.ekf.state().head(n) - base.ekf.state().head(n)).norm(), 1e-12);
}

// Over the first 60 s with known association: with a filter that believes the controls 20x better than they are
// (q_factor 0.05) the fading factor is larger than with the true Q, and fading brings the (badly overconfident)
// vehicle NEES of the plain EKF down by more than half; both blocks variants.
TEST(Slam2dEkf, FadingReactsToAnOverconfidentFilter) {
  const World world = test::web_map();
  SimOptions sim_opt;
  struct Outcome {
    double mean_lambda = 0.0, mean_nees = 0.0;
  };
  auto run = [&](FadingOptions::Mode mode, FadeBlocks blocks, double q_factor) {
    FilterOptions fopt;
    fopt.known_association = true;
    fopt.q_factor = q_factor;
    fopt.fading.mode = mode;
    fopt.fade_blocks = blocks;
    Simulator sim(world, sim_opt, 21);
    Ekf ekf(fopt, sim_opt.Q(), sim_opt.R(), sim_opt.vehicle.wheelbase);
    SimStep s;
    Outcome out;
    int epochs = 0, scans = 0;
    while (sim.next(&s) && s.t < 60.0) {
      ekf.predict(s.v_noisy, s.g_noisy, sim_opt.vehicle.dt);
      if (!s.scan) continue;
      const ScanReport r = ekf.process_scan(s.observations);
      if (mode == FadingOptions::Mode::Off) {
        EXPECT_EQ(r.lambda, 1.0);
      }
      if (r.associated > 0) {
        out.mean_lambda += r.lambda;
        ++epochs;
      }
      out.mean_nees += vehicle_nees(ekf, s.truth);
      ++scans;
    }
    EXPECT_GT(epochs, 150);
    out.mean_lambda /= epochs;
    out.mean_nees /= scans;
    return out;
  };
  const Outcome ekf_bad = run(FadingOptions::Mode::Off, FadeBlocks::Whole, 0.05);
  EXPECT_GT(ekf_bad.mean_nees, 20.0);
  for (FadeBlocks blocks : {FadeBlocks::Whole, FadeBlocks::Vehicle, FadeBlocks::VehicleBlock}) {
    const Outcome good = run(FadingOptions::Mode::Single, blocks, 1.0);
    const Outcome bad = run(FadingOptions::Mode::Single, blocks, 0.05);
    std::printf("fade %s: mean lambda %.3f (true Q) vs %.3f (Q/20); NEES %.2f vs %.2f (EKF with Q/20: %.2f)\n",
                to_string(blocks), good.mean_lambda, bad.mean_lambda, good.mean_nees, bad.mean_nees,
                ekf_bad.mean_nees);
    EXPECT_GT(bad.mean_lambda, good.mean_lambda + 0.05) << to_string(blocks);
    EXPECT_LT(bad.mean_nees, 0.5 * ekf_bad.mean_nees) << to_string(blocks);
  }
}

// A scan with a planted 1.5 m range error after a noise-free mapping phase (V ≈ 0 beforehand, so λ > 1):
// whole-P fading scales the map block of the prior by λ; vehicle fading leaves it alone, scales the
// cross-covariances by √λ and adds a positive semi-definite (λ − 1)(Pvv − Q_acc) to the vehicle block;
// vehicle-block fading changes the vehicle block alone, so the whole change of P is PSD.
TEST(Slam2dEkf, FadedBlocksAreTheStatedOnes) {
  const World world = test::web_map();
  SimOptions quiet;
  quiet.control_noise = quiet.sensor_noise = false;
  for (FadeBlocks blocks : {FadeBlocks::Whole, FadeBlocks::Vehicle, FadeBlocks::VehicleBlock}) {
    FilterOptions fopt;
    fopt.known_association = true;
    fopt.fading.mode = FadingOptions::Mode::Single;
    fopt.fade_blocks = blocks;
    fopt.keep_prior = true;
    Simulator sim(world, quiet, 1);
    Ekf ekf(fopt, quiet.Q(), quiet.R(), quiet.vehicle.wheelbase);
    SimStep s;
    ScanReport r;
    while (sim.next(&s)) {
      ekf.predict(s.v_noisy, s.g_noisy, quiet.vehicle.dt);
      if (!s.scan) continue;
      if (s.t > 30.0 && !s.observations.empty() && ekf.num_landmarks() >= 2) {
        const Eigen::MatrixXd before = ekf.covariance();
        std::vector<Observation> obs = s.observations;
        obs.front().z.x() += 1.5;
        r = ekf.process_scan(obs);
        ASSERT_GT(r.lambda, 1.0) << to_string(blocks);
        const Eigen::MatrixXd& prior = ekf.last_prior();
        ASSERT_EQ(prior.rows(), before.rows());
        const Eigen::Index nm = before.rows() - 3;
        const Eigen::MatrixXd map_ratio_err = prior.bottomRightCorner(nm, nm) -
            (blocks == FadeBlocks::Whole ? r.lambda : 1.0) * before.bottomRightCorner(nm, nm);
        EXPECT_LT(map_ratio_err.cwiseAbs().maxCoeff(), 1e-12 * before.cwiseAbs().maxCoeff());
        const double cross_scale = blocks == FadeBlocks::Whole     ? r.lambda
                                   : blocks == FadeBlocks::Vehicle ? std::sqrt(r.lambda)
                                                                   : 1.0;
        EXPECT_LT((prior.topRightCorner(3, nm) - cross_scale * before.topRightCorner(3, nm)).cwiseAbs().maxCoeff(),
                  1e-12 * before.cwiseAbs().maxCoeff());
        const Eigen::Matrix3d added = prior.topLeftCorner<3, 3>() - before.topLeftCorner<3, 3>();
        EXPECT_GT(added.trace(), 0.0);
        EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(added).eigenvalues().minCoeff(),
                  -1e-12 * added.trace());
        // Whole: λ·P − (λ−1)·diag(Q_acc) − P; vehicle-block: only the vehicle block: PSD. Vehicle (D P D − P) is
        // indefinite as soon as the vehicle and the map are correlated.
        const double min_eig =
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(prior - before).eigenvalues().minCoeff();
        if (blocks == FadeBlocks::Vehicle)
          EXPECT_LT(min_eig, -1e-9) << "D P D - P should shrink some direction";
        else
          EXPECT_GT(min_eig, -1e-9 * before.cwiseAbs().maxCoeff()) << to_string(blocks);
        break;
      }
      ekf.process_scan(s.observations);
    }
    ASSERT_GT(r.lambda, 1.0);
  }
  FilterOptions fopt;
  fopt.fading.mode = FadingOptions::Mode::PerGroup;
  std::string why;
  EXPECT_FALSE(fopt.IsValid(&why));
  EXPECT_NE(why.find("single"), std::string::npos);
}

TEST(Slam2dMonteCarlo, DeterministicAndIndependentOfThreads) {
  const World world = test::web_map();
  SimOptions sim_opt;
  FilterOptions fopt;
  MonteCarloOptions mc;
  mc.runs = 4;
  mc.seed = 77;
  mc.control_points = {Point2(0, -25), Point2(75, 60)};
  mc.parallel = true;
  const MonteCarloResult p = run_monte_carlo(world, sim_opt, fopt, mc);
  mc.parallel = false;
  const MonteCarloResult s = run_monte_carlo(world, sim_opt, fopt, mc);
  ASSERT_EQ(p.failed_runs, 0);
  ASSERT_EQ(p.nees_mean.size(), 975u);
  for (size_t k = 0; k < p.nees_mean.size(); ++k) ASSERT_EQ(p.nees_mean[k], s.nees_mean[k]) << k;
  EXPECT_EQ(p.landmark_rmse, s.landmark_rmse);
  // Run r does not depend on N.
  mc.runs = 2;
  const MonteCarloResult two = run_monte_carlo(world, sim_opt, fopt, mc);
  EXPECT_EQ(two.run_results[1].ex, p.run_results[1].ex);
  // Control points: closest approach as in control_point_distances.csv.
  ASSERT_EQ(p.control_points.size(), 2u);
  EXPECT_EQ(p.control_points[0].step, 361);
  EXPECT_NEAR(p.control_points[0].distance, 9.5024, 1e-3);
  EXPECT_EQ(p.control_points[1].step, 3290);
  EXPECT_TRUE(p.control_points[1].mean_error.allFinite());
  // Bounds for N = 4 runs of 3 dof.
  EXPECT_NEAR(p.nees_lower, chi2_quantile(0.025, 12) / 4, 1e-12);
  EXPECT_NEAR(p.nees_upper, chi2_quantile(0.975, 12) / 4, 1e-12);
  // The trace of run 0 holds the whole path and the final map.
  EXPECT_EQ(p.trace.truth.size(), 8780u);
  EXPECT_EQ(p.trace.pose_cov.size(), 975u);
  EXPECT_EQ(p.trace.landmarks.size(), p.trace.landmark_origin.size());
}

}  // namespace
}  // namespace vinav::slam2d
