// Tests of the room scene and the renderer: depth against analytic ray-plane distances, determinism, the Kinect
// depth model (noise, quantisation, range, edges, projector shadow), and the colour statistics of a frame.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "vinav/sensors/sim/renderer.h"
#include "vinav/sensors/sim/scene.h"
#include "vinav/sensors/sim/trajectory.h"
#include "vinav/sensors/sim/world_dataset.h"

namespace vinav::sim {
namespace {

RenderOptions exact_depth() {
  RenderOptions o;
  o.depth_noise = false;
  o.disparity_step = 0;
  o.depth_edges = false;
  o.grazing_cos_min = 0;
  o.dropout = 0;
  return o;
}

// An empty room and one box, made by hand.
RoomScene simple_room() {
  RoomScene s;
  s.min = Vec3(-3, -2, 0);
  s.max = Vec3(4, 2.5, 2.7);
  Material m;
  s.materials.push_back(m);
  SceneBox b;
  b.centre = Vec3(2.0, 0.8, 0.5);
  b.heading = Eigen::Vector2d(-std::cos(0.3), -std::sin(0.3));  // front (+x) face towards the camera
  b.half = Vec3(0.2, 0.4, 0.5);
  s.boxes.push_back(b);
  PointLight l;
  l.position = Vec3(0, 0, 2.6);
  s.lights.push_back(l);
  return s;
}

// Camera at p looking along +x (world), slightly rotated.
Pose camera_pose(const Vec3& p, double yaw, double pitch) {
  const Quat q_w_b = Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()));
  return Pose(q_w_b, p) * Pose(default_T_b_c().q, Vec3::Zero());
}

TEST(Renderer, DepthEqualsTheAnalyticRayPlaneDistance) {
  const RoomScene scene = simple_room();
  const CameraModel cam = simulated_kinect_v1();
  const Renderer r(scene, cam, exact_depth());
  const Pose T_w_c = camera_pose(Vec3(-1, -0.5, 1.2), 0.1, 0.05);
  const RenderedFrame f = r.Render(T_w_c, 1);
  const Mat3 R = T_w_c.q.toRotationMatrix();
  int checked_wall = 0, checked_box = 0;
  for (int v = 5; v < cam.height; v += 23)
    for (int u = 3; u < cam.width; u += 29) {
      // The ray of the distorted pixel, from the camera model (independently of the renderer's table).
      const Eigen::Vector2d und = cam.undistort(Eigen::Vector2d(u, v));
      ASSERT_LT((cam.distort(und) - Eigen::Vector2d(u, v)).norm(), 1e-6);
      const Vec3 ray_c((und.x() - cam.cx) / cam.fx, (und.y() - cam.cy) / cam.fy, 1.0);
      const Vec3 d = R * ray_c;
      // Nearest of the six room planes in front.
      double lambda = 1e300;
      for (int a = 0; a < 3; ++a) {
        for (double plane : {scene.min[a], scene.max[a]}) {
          const double l = (plane - T_w_c.p[a]) / d[a];
          if (l > 0) lambda = std::min(lambda, l);
        }
      }
      // The box's front face (local +x), as a bounded plane.
      const SceneBox& b = scene.boxes[0];
      const Vec3 n(b.heading.x(), b.heading.y(), 0), tang(-b.heading.y(), b.heading.x(), 0);
      const Vec3 c = b.centre + b.half.x() * n;
      const double lf = n.dot(c - T_w_c.p) / n.dot(d);
      bool on_box = false;
      if (lf > 0 && lf < lambda && n.dot(d) < 0) {
        const Vec3 x = T_w_c.p + lf * d - c;
        if (std::abs(x.dot(tang)) < b.half.y() - 0.01 && std::abs(x.z()) < b.half.z() - 0.01) {
          lambda = lf;
          on_box = true;
        }
      }
      // Skip pixels next to the box outline (another face may be hit there).
      if (!on_box) {
        SurfaceHit h;
        ASSERT_TRUE(intersect_scene(scene, T_w_c.p, d, &h));
        if (h.box >= 0) continue;
        EXPECT_NEAR(h.t, lambda, 1e-9 * lambda) << "intersect_scene, pixel " << u << "," << v;
      }
      const double z = f.depth_true.at<float>(v, u);
      EXPECT_NEAR(z, lambda, 2e-6 * lambda) << "pixel " << u << "," << v;  // float storage
      const int raw = f.depth_u16.at<std::uint16_t>(v, u);
      if (lambda >= cam.depth_min && lambda <= cam.depth_max)
        EXPECT_EQ(raw, std::lround(lambda * cam.depth_scale)) << "pixel " << u << "," << v;
      else
        EXPECT_EQ(raw, 0);
      (on_box ? checked_box : checked_wall)++;
    }
  EXPECT_GT(checked_box, 10);
  EXPECT_GT(checked_wall, 100);
}

TEST(Renderer, ImagesAreDeterministicForASeed) {
  const CameraModel cam = simulated_kinect_v1();
  const RobotPathOptions po = [] {
    RobotPathOptions p;
    p.closed = true;
    return p;
  }();
  const RobotTrajectory tr(paper_waypoints("polygon"), po);
  std::vector<Eigen::Vector2d> path;
  for (double t = 0; t < tr.duration(); t += 0.1) path.push_back(tr.Evaluate(t).p_w.head<2>());
  RoomSceneOptions ro;
  ro.seed = 11;
  const RoomScene s1 = make_room_scene(path, ro), s2 = make_room_scene(path, ro);
  ASSERT_EQ(s1.boxes.size(), s2.boxes.size());
  const Renderer r1(s1, cam, RenderOptions{}), r2(s2, cam, RenderOptions{});
  const Pose T = tr.Evaluate(10.0).pose() * default_T_b_c();
  const RenderedFrame a = r1.Render(T, 99), b = r2.Render(T, 99), c = r1.Render(T, 100);
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.depth_u16, b.depth_u16, cv::NORM_INF), 0.0);
  // Another frame seed: other noise, same picture.
  EXPECT_GT(cv::norm(a.bgr, c.bgr, cv::NORM_INF), 0.0);
  cv::Mat diff;
  cv::absdiff(a.bgr, c.bgr, diff);
  EXPECT_LT(cv::mean(diff)[0], 6.0);  // two draws of σ ≈ 2-4 DN noise
  ro.seed = 12;
  EXPECT_NE(make_room_scene(path, ro).materials[0].seed, s1.materials[0].seed);
}

TEST(Renderer, FrameLooksLikeAPhotographOfARoom) {
  const CameraModel cam = simulated_kinect_v1();
  RobotPathOptions po;
  po.closed = true;
  const RobotTrajectory tr(paper_waypoints("ellipse"), po);
  std::vector<Eigen::Vector2d> path;
  for (double t = 0; t < tr.duration(); t += 0.1) path.push_back(tr.Evaluate(t).p_w.head<2>());
  const RoomScene scene = make_room_scene(path, RoomSceneOptions{});
  const Renderer r(scene, cam, RenderOptions{});
  for (double t : {5.0, 30.0, 60.0}) {
    const RenderedFrame f = r.Render(tr.Evaluate(t).pose() * default_T_b_c(), 3);
    cv::Mat hsv, grey, lap;
    cv::cvtColor(f.bgr, hsv, cv::COLOR_BGR2HSV);
    cv::cvtColor(f.bgr, grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Mat> ch;
    cv::split(hsv, ch);
    const double mean_sat = cv::mean(ch[1])[0] / 255.0, mean_val = cv::mean(grey)[0];
    EXPECT_LT(mean_sat, 0.45) << "t=" << t;  // muted colours, no flat primaries
    EXPECT_GT(mean_val, 50) << "t=" << t;
    EXPECT_LT(mean_val, 200) << "t=" << t;
    const double saturated = cv::countNonZero(ch[1] > 230) / static_cast<double>(ch[1].total());
    EXPECT_LT(saturated, 0.02) << "t=" << t;
    const double clipped = cv::countNonZero(grey > 250) / static_cast<double>(grey.total());
    EXPECT_LT(clipped, 0.05) << "t=" << t;
    cv::Laplacian(grey, lap, CV_32F);
    cv::Scalar m, sd;
    cv::meanStdDev(lap, m, sd);
    EXPECT_GT(sd[0], 3.0) << "t=" << t << ": the frame has texture";
    const double valid = cv::countNonZero(f.depth_u16) / static_cast<double>(f.depth_u16.total());
    EXPECT_GT(valid, 0.4) << "t=" << t;
  }
}

TEST(KinectDepth, NoiseMatchesTheConfiguredSigmaAndRangeLimits) {
  CameraModel cam = simulated_kinect_v1();
  RenderOptions o = exact_depth();
  o.depth_noise = true;
  cv::Mat z(480, 640, CV_32FC1, cv::Scalar(2.0f));
  const cv::Mat d = kinect_depth(z, cv::Mat(), cam, o, 5);
  cv::Mat zm;
  d.convertTo(zm, CV_64F, 1.0 / cam.depth_scale);
  cv::Scalar mean, sd;
  cv::meanStdDev(zm, mean, sd);
  EXPECT_NEAR(mean[0], 2.0, 1e-4);
  EXPECT_NEAR(sd[0] / cam.depth_sigma(2.0), 1.0, 0.02);  // 5.7 mm
  // Range limits.
  z.setTo(0.45f);
  EXPECT_EQ(cv::countNonZero(kinect_depth(z, cv::Mat(), cam, exact_depth(), 1)), 0);
  z.setTo(4.6f);
  EXPECT_EQ(cv::countNonZero(kinect_depth(z, cv::Mat(), cam, exact_depth(), 1)), 0);
}

TEST(KinectDepth, DisparityQuantisationPutsDepthsOnTheInverseDepthGrid) {
  CameraModel cam = simulated_kinect_v1();
  RenderOptions o = exact_depth();
  o.disparity_step = 2.85e-3;
  cv::Mat z(1, 2000, CV_32FC1);
  for (int i = 0; i < z.cols; ++i) z.at<float>(0, i) = 0.6f + 3.8f * i / z.cols;
  const cv::Mat d = kinect_depth(z, cv::Mat(), cam, o, 1);
  for (int i = 0; i < z.cols; ++i) {
    const double zq = d.at<std::uint16_t>(0, i) / cam.depth_scale, zt = z.at<float>(0, i);
    const double w = 1.0 / zq;
    // On the grid up to the 16-bit rounding of z (0.1 mm), which moves 1/z by 1e-4/z².
    EXPECT_NEAR(w / o.disparity_step, std::round(w / o.disparity_step), 0.51e-4 / (zq * zq * o.disparity_step) * 2 + 1e-6);
    EXPECT_LE(std::abs(zq - zt), 0.5 * o.disparity_step * zt * zt * 1.05 + 1.0 / cam.depth_scale);
  }
}

TEST(KinectDepth, TheFrameDisparityErrorIsOneOffsetAndTiltPerFrame) {
  CameraModel cam = simulated_kinect_v1();
  RenderOptions o = exact_depth();
  const cv::Mat z(480, 640, CV_32FC1, cv::Scalar(2.0f));
  // Off by default (existing worlds stay as they were).
  EXPECT_EQ(RenderOptions{}.frame_disparity_offset_sigma, 0.0);
  EXPECT_EQ(RenderOptions{}.frame_disparity_tilt_x_sigma, 0.0);
  EXPECT_EQ(RenderOptions{}.frame_disparity_tilt_y_sigma, 0.0);
  o.frame_disparity_offset_sigma = 2e-3;
  o.frame_disparity_tilt_x_sigma = 1e-3;
  o.frame_disparity_tilt_y_sigma = 3e-3;
  // Per frame, 1/z' − 1/z is exactly b0 + b1 x + b2 y (to the 16-bit depth's ±0.1 mm, ±2.5e-5 1/m here): fit it on
  // a few pixels, check it everywhere else; across frames, b0, b1 and b2 have the configured σ.
  std::vector<double> b0s, b1s, b2s;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    const cv::Mat d = kinect_depth(z, cv::Mat(), cam, o, seed);
    const auto dw = [&](int u, int v) { return cam.depth_scale / d.at<std::uint16_t>(v, u) - 0.5; };
    const auto x = [&](int u) { return (u - cam.cx) / cam.fx; };
    const auto y = [&](int v) { return (v - cam.cy) / cam.fy; };
    const double b1 = (dw(600, 240) - dw(40, 240)) / (x(600) - x(40));
    const double b2 = (dw(320, 460) - dw(320, 20)) / (y(460) - y(20));
    const double b0 = dw(320, 240) - b1 * x(320) - b2 * y(240);
    if (seed <= 3) {
      for (int v = 0; v < 480; v += 37)
        for (int u = 0; u < 640; u += 41)
          EXPECT_NEAR(dw(u, v), b0 + b1 * x(u) + b2 * y(v), 1e-4) << "seed " << seed << " pixel " << u << "," << v;
    }
    b0s.push_back(b0), b1s.push_back(b1), b2s.push_back(b2);
  }
  const auto sd = [](const std::vector<double>& v) {
    double s = 0, s2 = 0;
    for (double x : v) s += x, s2 += x * x;
    return std::sqrt(s2 / v.size() - (s / v.size()) * (s / v.size()));
  };
  EXPECT_NEAR(sd(b0s) / 2e-3, 1.0, 0.12);  // 300 draws: the sd's own spread is 4 %
  EXPECT_NEAR(sd(b1s) / 1e-3, 1.0, 0.12);
  EXPECT_NEAR(sd(b2s) / 3e-3, 1.0, 0.12);
  o.frame_disparity_tilt_y_sigma = -1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("frame_disparity_tilt_y_sigma"), std::string::npos);
}

TEST(KinectDepth, DropsEdgesAndTheProjectorShadow) {
  CameraModel cam = simulated_kinect_v1();
  RenderOptions o = exact_depth();
  o.depth_edges = true;
  cv::Mat z(10, 640, CV_32FC1, cv::Scalar(3.0f));
  z.colRange(320, 640).setTo(1.0f);  // a near object on the right half
  const cv::Mat d = kinect_depth(z, cv::Mat(), cam, o, 1);
  const int shadow = static_cast<int>(std::lround(cam.fx * o.projector_baseline_m * (1.0 / 1.0 - 1.0 / 3.0)));  // 26
  for (int u = 0; u < 640; ++u) {
    const bool expect_missing = (u >= 320 - shadow && u < 320);
    EXPECT_EQ(d.at<std::uint16_t>(5, u) == 0, expect_missing) << "column " << u;
  }
  // Grazing surfaces give no depth.
  o.grazing_cos_min = 0.1;
  cv::Mat flat(4, 4, CV_32FC1, cv::Scalar(2.0f)), cosi(4, 4, CV_32FC1, cv::Scalar(0.05f));
  EXPECT_EQ(cv::countNonZero(kinect_depth(flat, cosi, cam, o, 1)), 0);
}

TEST(SimWorldOptions, AMembersReasonComesUnderItsName) {
  SimWorldOptions o;
  std::string why;
  ASSERT_TRUE(o.IsValid(&why)) << why;
  o.camera.fx = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "camera.fx: expected a number > 0, got 0");
  o = SimWorldOptions{};
  o.imu_synth.td_s = 2;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "imu_synth.td_s: expected a number in [-1, 1], got 2");
}

TEST(RoomScene, KeepsFurnitureClearOfThePath) {
  RobotPathOptions po;
  po.closed = true;
  const RobotTrajectory tr(paper_waypoints("ellipse"), po);
  std::vector<Eigen::Vector2d> path;
  for (double t = 0; t < tr.duration(); t += 0.05) path.push_back(tr.Evaluate(t).p_w.head<2>());
  RoomSceneOptions ro;
  const RoomScene s = make_room_scene(path, ro);
  EXPECT_GT(s.boxes.size(), 15u);
  EXPECT_GE(s.lights.size(), 4u);
  for (const auto& p : path) {
    EXPECT_GT(p.x() - s.min.x(), ro.margin_m - 1e-9);
    EXPECT_GT(s.max.y() - p.y(), ro.margin_m - 1e-9);
    for (const auto& b : s.boxes) {
      if (b.centre.z() - b.half.z() > 2.0) continue;  // ceiling lights
      const Eigen::Vector2d d = p - b.centre.head<2>();
      const double lx = b.heading.dot(d), ly = -b.heading.y() * d.x() + b.heading.x() * d.y();
      const double dist = std::hypot(std::max(0.0, std::abs(lx) - b.half.x()), std::max(0.0, std::abs(ly) - b.half.y()));
      EXPECT_GE(dist, ro.path_clearance_m - 1e-9) << b.label;
    }
  }
}

}  // namespace
}  // namespace vinav::sim
