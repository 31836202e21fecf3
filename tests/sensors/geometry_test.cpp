// Tests of the SO(3)/SE(3) kernel: Exp/Log round trips, Jacobians, box-plus/minus invariants, slerp.
#include "vinav/sensors/geometry.h"

#include <Eigen/Cholesky>
#include <functional>
#include <random>

#include "test_utils.h"

namespace vinav {
namespace {

Vec3 random_vec(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  return Vec3(n(rng), n(rng), n(rng));
}

TEST(Geometry, ExpLogRoundTrip) {
  std::mt19937 rng(1);
  for (int i = 0; i < 1000; ++i) {
    Vec3 phi = random_vec(rng, 1.0);
    if (phi.norm() > 3.1) phi *= 3.0 / phi.norm();
    EXPECT_LT((so3_log(so3_exp(phi)) - phi).norm(), 1e-12);
  }
  EXPECT_LT(so3_log(so3_exp(Vec3(1e-12, 0, 0))).norm() - 1e-12, 1e-20);
  EXPECT_NEAR(so3_exp(Vec3(0, 0, M_PI / 2)).toRotationMatrix()(1, 0), 1.0, 1e-15);
}

TEST(Geometry, ExpMatchesEigenAngleAxis) {
  std::mt19937 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Vec3 phi = random_vec(rng, 1.0);
    const Mat3 expected = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
    EXPECT_LT((so3_exp_matrix(phi) - expected).norm(), 1e-12);
  }
}

TEST(Geometry, RightJacobianMatchesNumeric) {
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    const Vec3 phi = random_vec(rng, 0.8);
    // Exp(φ + dφ) ≈ Exp(φ) Exp(Jr dφ)  =>  Jr = d/dφ' Log(Exp(φ)^-1 Exp(φ + dφ)).
    std::function<Eigen::VectorXd(const Vec3&)> f = [&](const Vec3& x) -> Eigen::VectorXd {
      return so3_log(so3_exp(phi).conjugate() * so3_exp(x));
    };
    std::function<Vec3(const Vec3&, const Eigen::VectorXd&)> plus = [](const Vec3& x, const Eigen::VectorXd& d) -> Vec3 {
      return x + d;
    };
    test::expect_jacobian_near("Jr", so3_right_jacobian(phi), test::numeric_jacobian<Vec3>(f, plus, phi, 3), 1e-7);
    EXPECT_LT((so3_right_jacobian(phi) * so3_right_jacobian_inverse(phi) - Mat3::Identity()).norm(), 1e-10);
  }
}

TEST(Geometry, PoseBoxplusBoxminusInvariants) {
  std::mt19937 rng(4);
  for (int i = 0; i < 1000; ++i) {
    const Pose a(so3_exp(random_vec(rng, 1.0)), random_vec(rng, 2.0));
    const Pose b(so3_exp(random_vec(rng, 1.0)), random_vec(rng, 2.0));
    Vec6 d;
    d << random_vec(rng, 0.5), random_vec(rng, 0.5);
    EXPECT_LT(a.boxplus(Vec6::Zero()).boxminus(a).norm(), 1e-12);
    EXPECT_LT((a.boxminus(a.boxplus(d)) - d).norm(), 1e-9);
    const Pose b2 = a.boxplus(a.boxminus(b));
    EXPECT_LT((b2.p - b.p).norm(), 1e-12);
    EXPECT_LT(rotation_angle(b2.q, b.q), 1e-9);
    const Pose id = a * a.inverse();
    EXPECT_LT(id.p.norm(), 1e-12);
    EXPECT_LT(rotation_angle(id.q, Quat::Identity()), 1e-12);
    EXPECT_LT((Pose::from_matrix(a.matrix()).matrix() - a.matrix()).norm(), 1e-12);
  }
}

TEST(Geometry, InterpolateEndpointsAndMidpoint) {
  const Pose a(so3_exp(Vec3(0, 0, 0)), Vec3(0, 0, 0));
  const Pose b(so3_exp(Vec3(0, 0, 1.0)), Vec3(2, 0, 0));
  const Pose m = interpolate(a, b, 0.5);
  EXPECT_LT((m.p - Vec3(1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((so3_log(m.q) - Vec3(0, 0, 0.5)).norm(), 1e-12);
  EXPECT_LT(rotation_angle(interpolate(a, b, 1.0).q, b.q), 1e-12);
}

// Monte Carlo of the composed / inverted pose with small independent [dp; dθ] errors on the operands.
Mat6 sample_covariance(const std::function<Vec6(std::mt19937&)>& error, int n, std::mt19937& rng) {
  Mat6 c = Mat6::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec6 e = error(rng);
    c += e * e.transpose();
  }
  return c / n;
}

Mat6 random_covariance(std::mt19937& rng, double sigma_p, double sigma_r) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat6 A;
  for (int i = 0; i < 36; ++i) A(i) = n(rng);
  Vec6 s;
  s << Vec3::Constant(sigma_p), Vec3::Constant(sigma_r);
  return s.asDiagonal() * (A * A.transpose() / 6.0 + Mat6::Identity()) * s.asDiagonal();
}

TEST(Geometry, ComposeAndInverseCovarianceMatchMonteCarlo) {
  std::mt19937 rng(7);
  const Pose T_ab(so3_exp(Vec3(0.3, -0.8, 1.2)), Vec3(1.0, -2.0, 0.5));
  const Pose T_bc(so3_exp(Vec3(-0.5, 0.2, 0.9)), Vec3(0.4, 1.5, -0.7));
  const Mat6 C_ab = random_covariance(rng, 1e-3, 1e-3), C_bc = random_covariance(rng, 2e-3, 5e-4);
  const Eigen::LLT<Mat6> L_ab(C_ab), L_bc(C_bc);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto draw = [&](std::mt19937& g, const Eigen::LLT<Mat6>& L) {
    Vec6 z;
    for (int i = 0; i < 6; ++i) z(i) = n01(g);
    return Vec6(L.matrixL() * z);
  };
  const Pose T_ac = T_ab * T_bc;
  const Mat6 mc_compose = sample_covariance(
      [&](std::mt19937& g) { return T_ac.boxminus(T_ab.boxplus(draw(g, L_ab)) * T_bc.boxplus(draw(g, L_bc))); },
      40000, rng);
  const Mat6 mc_inverse =
      sample_covariance([&](std::mt19937& g) { return T_ab.inverse().boxminus(T_ab.boxplus(draw(g, L_ab)).inverse()); },
                        40000, rng);
  auto relative_error = [](const Mat6& a, const Mat6& b) {
    // Whitened by the analytic covariance, so metres and radians weigh alike.
    const Eigen::LLT<Mat6> l(a);
    const Mat6 Li = l.matrixL().solve(Mat6::Identity());
    return (Li * b * Li.transpose() - Mat6::Identity()).cwiseAbs().maxCoeff();
  };
  EXPECT_LT(relative_error(compose_covariance(T_ab, C_ab, T_bc, C_bc), mc_compose), 0.05);
  EXPECT_LT(relative_error(inverse_covariance(T_ab, C_ab), mc_inverse), 0.05);
  // A wrong Jacobian (the rotation block left unrotated) is caught by the same measure.
  Mat6 wrong = compose_covariance(T_ab, C_ab, T_bc, C_bc);
  wrong.bottomRightCorner<3, 3>() = C_ab.bottomRightCorner<3, 3>() + C_bc.bottomRightCorner<3, 3>();
  EXPECT_GT(relative_error(wrong, mc_compose), 0.2);
}

}  // namespace
}  // namespace vinav
