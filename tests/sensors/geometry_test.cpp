// Tests of the SO(3)/SE(3) kernel: Exp/Log round trips, Jacobians, box-plus/minus invariants, slerp.
#include "vinav/sensors/geometry.h"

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

}  // namespace
}  // namespace vinav
