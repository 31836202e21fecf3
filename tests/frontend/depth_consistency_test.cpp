// Depth-pair residuals (frontend/depth_consistency.h) on a synthetic room with known answers: exact depths agree,
// independent noise of the model's σ gives normalised residuals of RMS 1 that no fit explains, a depth offset shows as
// the mean, a pose error is what the rigid fit finds, a smooth disparity field is what the quadratic explains.
#include "vinav/frontend/depth_consistency.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vinav {
namespace {

/// Depth image of camera T_w_c inside a box room (walls x = ±1.5, y = ±1.2, z = −1 .. 2.6 in the world), exact.
cv::Mat room_depth(const CameraModel& cam, const Pose& T_w_c) {
  cv::Mat d(cam.height, cam.width, CV_32FC1);
  const Mat3 R = T_w_c.q.toRotationMatrix();
  const Vec3 lo(-1.5, -1.2, -1.0), hi(1.5, 1.2, 2.6);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector2d und = cam.undistort(Eigen::Vector2d(u, v));
      const Vec3 ray((und.x() - cam.cx) / cam.fx, (und.y() - cam.cy) / cam.fy, 1.0);  // z = 1: t is the depth
      const Vec3 dw = R * ray;
      double t = 1e9;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(dw(k)) < 1e-12) continue;
        const double wall = dw(k) > 0 ? hi(k) : lo(k);
        t = std::min(t, (wall - T_w_c.p(k)) / dw(k));
      }
      d.at<float>(v, u) = static_cast<float>(t);
    }
  return d;
}

struct Room {
  CameraModel cam = tum_fr1_camera("test");
  // Looking down into a corner, so that three walls are seen at a slant and every pose error shows in the depth.
  Pose T_w_a = Pose(so3_exp(Vec3(0.0, 0.7, 0.0)) * so3_exp(Vec3(-0.4, 0.0, 0.0)), Vec3(0.1, 0.0, 0.0));
  Pose T_w_b = Pose(so3_exp(Vec3(0.02, -0.05, 0.01)), Vec3(0.1, 0.03, 0.1)) * T_w_a;
  cv::Mat a = room_depth(cam, T_w_a), b = room_depth(cam, T_w_b);
  Pose T_b_a() const { return T_w_b.inverse() * T_w_a; }
};

cv::Mat with_noise(const cv::Mat& d, const CameraModel& cam, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  cv::Mat out = d.clone();
  for (int v = 0; v < d.rows; ++v)
    for (int u = 0; u < d.cols; ++u) {
      float& z = out.at<float>(v, u);
      z = static_cast<float>(z + cam.depth_sigma(z) * g(rng));
    }
  return out;
}

DepthPairOptions no_quantisation() {
  DepthPairOptions o;
  o.disparity_step = 0.0;  // the synthetic images are not quantised
  return o;
}

TEST(DepthConsistency, ExactDepthsAgree) {
  const Room room;
  const DepthPairResiduals residuals(room.cam, no_quantisation());
  const auto r = residuals(room.a, room.b, room.T_b_a());
  ASSERT_GT(r.size(), 2000u);
  // All but the samples within half a pixel of a crease of the room (the surface's normal is fitted across it).
  int small = 0;
  for (const DepthResidual& s : r) small += std::abs(s.residual_m) < 1e-4;
  EXPECT_GT(small, 0.9 * r.size());
  const DepthPairStructure st = analyse_depth_residuals(r);
  EXPECT_LT(std::abs(st.mean_mm), 0.1);
}

TEST(DepthConsistency, IndependentNoiseOfTheModelsSigmaIsNotExplained) {
  const Room room;
  const DepthPairResiduals residuals(room.cam, no_quantisation());
  const auto r = residuals(with_noise(room.a, room.cam, 1), with_noise(room.b, room.cam, 2), room.T_b_a());
  const DepthPairStructure st = analyse_depth_residuals(r);
  EXPECT_NEAR(st.rms_normalised, 1.0, 0.1);
  EXPECT_NEAR(st.robust_sigma_normalised, 1.0, 0.1);
  // Each fit explains about its parameters / samples (0.0003 and 0.003 here); a structure explains 0.1 and more.
  EXPECT_LT(st.explained_offset, 0.005);
  EXPECT_LT(st.explained_smooth, 0.02);
  EXPECT_LT(std::abs(st.neighbour_correlation), 0.1);
}

TEST(DepthConsistency, AnOffsetShowsAsTheMean) {
  const Room room;
  const DepthPairResiduals residuals(room.cam, no_quantisation());
  cv::Mat b = room.b + 0.005;  // every depth of b 5 mm too far: a's points lie 5 mm in front of b's surface
  const DepthPairStructure st = analyse_depth_residuals(residuals(room.a, b, room.T_b_a()));
  EXPECT_NEAR(st.mean_mm, 5.0, 0.1);
  EXPECT_GT(st.explained_offset, 0.95);
}

TEST(DepthConsistency, ThePoseCorrectionIsThePoseError) {
  const Room room;
  const DepthPairResiduals residuals(room.cam, no_quantisation());
  // The pose used moves every point by ε: x → x + ε_p + ε_θ × x; the residuals are then J ε.
  Vec6 eps;
  eps << 0.002, -0.001, 0.003, 0.001, -0.002, 0.0015;
  const Pose err(so3_exp(eps.tail<3>()), eps.head<3>());
  const DepthPairStructure st = analyse_depth_residuals(
      residuals(with_noise(room.a, room.cam, 5), with_noise(room.b, room.cam, 6), err * room.T_b_a()));
  EXPECT_GT(st.explained_rigid, 20 * st.null_rigid);  // the noise (5-8 mm) is larger than the pose's residuals
  // Linearised and noisy, and the roll about the optical axis is weakly observed in a box room: the translation to
  // 10 %.
  EXPECT_LT((st.pose_correction - eps).head<3>().norm(), 0.2 * eps.head<3>().norm()) << st.pose_correction.transpose();
  EXPECT_LT((st.pose_correction - eps).norm(), 0.3 * eps.norm()) << st.pose_correction.transpose();
}

TEST(DepthConsistency, ASmoothDisparityFieldIsExplainedByTheQuadratic) {
  const Room room;
  const DepthPairResiduals residuals(room.cam, no_quantisation());
  cv::Mat b = with_noise(room.b, room.cam, 3);
  // A radial disparity error of about 4 σ at the image corner: 1/z' = 1/z + k (x² + y²).
  for (int v = 0; v < b.rows; ++v)
    for (int u = 0; u < b.cols; ++u) {
      const double x = (u - room.cam.cx) / room.cam.fx, y = (v - room.cam.cy) / room.cam.fy;
      float& z = b.at<float>(v, u);
      z = static_cast<float>(1.0 / (1.0 / z + 3 * room.cam.depth_sigma_coeff * (x * x + y * y) / 0.45));
    }
  const DepthPairStructure st = analyse_depth_residuals(residuals(with_noise(room.a, room.cam, 4), b, room.T_b_a()));
  // A radial field is partly a pose (in a box room it looks much like a translation along the axis); the rest is
  // the quadratic's, ten times what it explains of independent noise.
  EXPECT_GT(st.explained_smooth, 0.3) << st.explained_rigid;
  EXPECT_GT(st.explained_smooth - st.explained_rigid, 10 * st.null_smooth) << st.explained_rigid << " " << st.samples;
}

TEST(DepthConsistency, WrongImagesAndOptionsAreRefused) {
  const Room room;
  DepthPairOptions bad;
  bad.grid_step_px = 0;
  EXPECT_THROW(DepthPairResiduals(room.cam, bad), std::invalid_argument);
  const DepthPairResiduals residuals(room.cam);
  EXPECT_THROW(residuals(room.a, cv::Mat(10, 10, CV_32FC1, 1.0f), room.T_b_a()), std::invalid_argument);
  EXPECT_THROW(residuals(room.a, cv::Mat(room.a.size(), CV_16UC1), room.T_b_a()), std::invalid_argument);
}

}  // namespace
}  // namespace vinav
