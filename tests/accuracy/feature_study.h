// The feature-matching study on real TUM RGB-D frames: pairs, per-pair refined reference poses, correct matches.
//
// Shared by features_accuracy.cpp (tables + assertions) and tests/bench/features_bench.cpp (correct matches per pair
// beside the timing). Self-contained on purpose (OpenCV + Eigen + vinav_frontend): it reads rgb.txt, depth.txt and
// groundtruth.txt itself so that the measurement does not depend on the reader under test elsewhere.
//
// A match (query in frame k, train in frame k+n) is judged as follows: the frame-k keypoint needs a depth (3x3
// median, all nine valid, spread ≤ 5 %); it is undistorted, back-projected, moved by the reference pose T_{k+n,k}
// and projected; correct if it lands < 3 px from the undistorted train keypoint. Precision = correct / matches whose
// query has depth. The reference pose starts at the mocap relative pose (groundtruth.txt, T_w_c of the colour
// camera, interpolated at the colour stamps) and is refined on the pooled matches of all methods by Huber-weighted
// Gauss-Newton on the reprojection error with gates 15, 6, 3 px; a pair is kept only if the refined pose lies within
// 2 cm / 1° of mocap and has ≥ 30 inliers (DESIGN.md "Correct matches need a better reference than raw mocap").
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "vinav/frontend/feature_factory.h"
#include "vinav/frontend/matching.h"

namespace vinav::study {

struct Frame {
  double t_rgb = 0, t_depth = 0;
  std::string rgb, depth;  // paths
};

struct RigidPose {  // x_a = R x_b + t
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  RigidPose inverse() const { return {R.transpose(), -R.transpose() * t}; }
  RigidPose operator*(const RigidPose& o) const { return {R * o.R, R * o.t + t}; }
};

// TUM fr1 colour camera (tum_fr1_xyz/README.md).
struct Intrinsics {
  double fx = 517.306408, fy = 516.469215, cx = 318.643040, cy = 255.313989;
  double d[5] = {0.262383, -0.953104, -0.005358, 0.002628, 1.163314};
  double depth_scale = 5000.0;
  cv::Mat K() const { return (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1); }
  cv::Mat D() const { return (cv::Mat_<double>(1, 5) << d[0], d[1], d[2], d[3], d[4]); }
};

inline std::vector<std::pair<double, std::string>> read_list(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  std::vector<std::pair<double, std::string>> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t;
    std::string p;
    if (ss >> t >> p) out.emplace_back(t, p);
  }
  return out;
}

// associate.py, 0.02 s.
inline std::vector<Frame> load_frames(const std::filesystem::path& root) {
  const auto rgb = read_list(root / "rgb.txt"), depth = read_list(root / "depth.txt");
  struct Cand { double d; size_t a, b; };
  std::vector<Cand> c;
  for (size_t a = 0; a < rgb.size(); ++a)
    for (size_t b = 0; b < depth.size(); ++b) {
      const double d = std::abs(rgb[a].first - depth[b].first);
      if (d < 0.02) c.push_back({d, a, b});
    }
  std::sort(c.begin(), c.end(), [](const Cand& x, const Cand& y) {
    return x.d != y.d ? x.d < y.d : x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  std::vector<int> ua(rgb.size(), -1), ub(depth.size(), 0);
  for (const auto& k : c)
    if (ua[k.a] < 0 && !ub[k.b]) {
      ua[k.a] = static_cast<int>(k.b);
      ub[k.b] = 1;
    }
  std::vector<Frame> out;
  for (size_t a = 0; a < rgb.size(); ++a)
    if (ua[a] >= 0)
      out.push_back({rgb[a].first, depth[ua[a]].first, (root / rgb[a].second).string(),
                     (root / depth[ua[a]].second).string()});
  return out;
}

struct Groundtruth {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Quaterniond> q;
  bool at(double s, RigidPose* out) const {
    auto it = std::lower_bound(t.begin(), t.end(), s);
    if (it == t.begin() || it == t.end()) return false;
    const size_t i = it - t.begin();
    const double a = (s - t[i - 1]) / (t[i] - t[i - 1]);
    out->R = q[i - 1].slerp(a, q[i]).toRotationMatrix();
    out->t = (1 - a) * p[i - 1] + a * p[i];
    return true;
  }
};

inline Groundtruth load_groundtruth(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  Groundtruth g;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t, x, y, z, qx, qy, qz, qw;
    if (!(ss >> t >> x >> y >> z >> qx >> qy >> qz >> qw)) continue;
    g.t.push_back(t);
    g.p.emplace_back(x, y, z);
    g.q.push_back(Eigen::Quaterniond(qw, qx, qy, qz).normalized());
  }
  return g;
}

// Depth of a pixel: 3x3 median, all valid, spread (max − min) ≤ 5 % of the median; 0 when not usable.
inline double depth_at(const cv::Mat& depth16, cv::Point2f p, double scale) {
  const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
  if (x < 1 || y < 1 || x >= depth16.cols - 1 || y >= depth16.rows - 1) return 0;
  double v[9];
  int n = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const std::uint16_t d = depth16.at<std::uint16_t>(y + dy, x + dx);
      if (d == 0) return 0;
      v[n++] = d / scale;
    }
  std::sort(v, v + 9);
  if (v[8] - v[0] > 0.05 * v[4]) return 0;
  return v[4];
}

inline std::vector<cv::Point2f> undistort(const std::vector<cv::KeyPoint>& kps, const Intrinsics& cam) {
  std::vector<cv::Point2f> in, out;
  for (const auto& k : kps) in.push_back(k.pt);
  if (in.empty()) return out;
  cv::undistortPoints(in, out, cam.K(), cam.D(), cv::noArray(), cam.K());
  return out;
}

// Extracted frame: features, undistorted keypoints, 3-D points in camera (0 depth = none).
struct Extracted {
  FeatureSet f;
  std::vector<cv::Point2f> und;
  std::vector<Eigen::Vector3d> X;
  std::vector<char> has_depth;
};

inline Extracted extract(const FeatureExtractor& ex, const cv::Mat& bgr, const cv::Mat& depth16, const Intrinsics& cam) {
  Extracted e;
  e.f = ex.extract(bgr);
  e.und = undistort(e.f.keypoints, cam);
  e.X.resize(e.und.size());
  e.has_depth.assign(e.und.size(), 0);
  if (!depth16.empty())
    for (size_t i = 0; i < e.und.size(); ++i) {
      const double z = depth_at(depth16, e.f.keypoints[i].pt, cam.depth_scale);
      if (z <= 0) continue;
      e.X[i] = {(e.und[i].x - cam.cx) / cam.fx * z, (e.und[i].y - cam.cy) / cam.fy * z, z};
      e.has_depth[i] = 1;
    }
  return e;
}

inline Eigen::Vector2d project(const Intrinsics& c, const Eigen::Vector3d& X) {
  return {c.fx * X.x() / X.z() + c.cx, c.fy * X.y() / X.z() + c.cy};
}

struct Correspondence {
  Eigen::Vector3d X;   // frame k camera
  Eigen::Vector2d uv;  // undistorted pixel in frame k+n
};

// Huber Gauss-Newton on the reprojection error, successive gates; returns inliers at the last gate.
inline int refine_pose(const std::vector<Correspondence>& c, const Intrinsics& cam, RigidPose* T,
                       std::vector<double> gates = {15, 6, 3}) {
  int inliers = 0;
  for (double gate : gates) {
    for (int it = 0; it < 10; ++it) {
      Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
      int n = 0;
      for (const auto& m : c) {
        const Eigen::Vector3d Y = T->R * m.X + T->t;
        if (Y.z() < 0.1) continue;
        const Eigen::Vector2d r = project(cam, Y) - m.uv;
        const double e = r.norm();
        if (e > gate) continue;
        ++n;
        const double w = e < 1.0 ? 1.0 : 1.0 / e;  // Huber, δ = 1 px
        Eigen::Matrix<double, 2, 3> Jp;
        Jp << cam.fx / Y.z(), 0, -cam.fx * Y.x() / (Y.z() * Y.z()), 0, cam.fy / Y.z(),
            -cam.fy * Y.y() / (Y.z() * Y.z());
        Eigen::Matrix<double, 3, 6> JY;  // Y = Exp(dθ)(R X) + t + dt
        const Eigen::Vector3d RX = T->R * m.X;
        JY.leftCols<3>().setIdentity();
        JY.rightCols<3>() << 0, RX.z(), -RX.y(), -RX.z(), 0, RX.x(), RX.y(), -RX.x(), 0;
        const Eigen::Matrix<double, 2, 6> J = Jp * JY;
        A += w * J.transpose() * J;
        b += w * J.transpose() * r;
      }
      inliers = n;
      if (n < 6) return 0;
      const Eigen::Matrix<double, 6, 1> d = -A.ldlt().solve(b);
      if (!d.allFinite()) return 0;
      T->t += d.head<3>();
      const Eigen::Vector3d w = d.tail<3>();
      T->R = Eigen::AngleAxisd(w.norm(), w.norm() > 0 ? Eigen::Vector3d(w.normalized()) : Eigen::Vector3d::UnitX())
                 .toRotationMatrix() *
             T->R;
      if (d.norm() < 1e-9) break;
    }
  }
  // Final inlier count at the last gate.
  int n = 0;
  for (const auto& m : c) {
    const Eigen::Vector3d Y = T->R * m.X + T->t;
    if (Y.z() > 0.1 && (project(cam, Y) - m.uv).norm() < gates.back()) ++n;
  }
  (void)inliers;
  return n;
}

inline double rotation_deg(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI;
}

// Counts for one method on one pair.
struct PairCounts {
  int features_a = 0, features_b = 0, matches = 0, judged = 0, correct = 0;
};

// Brown-Conrady distortion of an ideal pixel (the inverse of cv::undistortPoints).
inline Eigen::Vector2d distort(const Intrinsics& c, const Eigen::Vector2d& uv) {
  const double x = (uv.x() - c.cx) / c.fx, y = (uv.y() - c.cy) / c.fy, r2 = x * x + y * y;
  const double radial = 1 + c.d[0] * r2 + c.d[1] * r2 * r2 + c.d[4] * r2 * r2 * r2;
  const double xd = x * radial + 2 * c.d[2] * x * y + c.d[3] * (r2 + 2 * x * x);
  const double yd = y * radial + c.d[2] * (r2 + 2 * y * y) + 2 * c.d[3] * x * y;
  return {c.fx * xd + c.cx, c.fy * yd + c.cy};
}

// Judges the matches of frame k (a, with depth) against frame k+n (b) under T = T_{k+n,k}. Without H_rot the check
// is in undistorted pixels; with H_rot (b's image was warped by it, in raw pixels) the prediction is distorted,
// warped and compared with b's raw keypoint.
inline PairCounts judge(const Extracted& a, const Extracted& b, const std::vector<cv::DMatch>& m, const RigidPose& T,
                        const Intrinsics& cam, const cv::Matx33d* H_rot = nullptr, double tol = 3.0) {
  PairCounts pc;
  pc.features_a = static_cast<int>(a.f.keypoints.size());
  pc.features_b = static_cast<int>(b.f.keypoints.size());
  pc.matches = static_cast<int>(m.size());
  for (const auto& d : m) {
    if (!a.has_depth[d.queryIdx]) continue;
    ++pc.judged;
    const Eigen::Vector3d Y = T.R * a.X[d.queryIdx] + T.t;
    if (Y.z() < 0.1) continue;
    Eigen::Vector2d uv = project(cam, Y);
    Eigen::Vector2d got;
    if (H_rot) {
      const Eigen::Vector2d p = distort(cam, uv);
      const cv::Vec3d h = (*H_rot) * cv::Vec3d(p.x(), p.y(), 1.0);
      uv = {h[0] / h[2], h[1] / h[2]};
      got = {b.f.keypoints[d.trainIdx].pt.x, b.f.keypoints[d.trainIdx].pt.y};
    } else {
      got = {b.und[d.trainIdx].x, b.und[d.trainIdx].y};
    }
    if ((uv - got).norm() < tol) ++pc.correct;
  }
  return pc;
}

// Pure homography check (an image against its own warped copy): correct when H·p_query is < tol from the match.
inline PairCounts judge_homography(const FeatureSet& a, const FeatureSet& b, const std::vector<cv::DMatch>& m,
                                   const cv::Matx33d& H, double tol = 3.0) {
  PairCounts pc;
  pc.features_a = static_cast<int>(a.keypoints.size());
  pc.features_b = static_cast<int>(b.keypoints.size());
  pc.matches = pc.judged = static_cast<int>(m.size());
  for (const auto& d : m) {
    const cv::Point2f p = a.keypoints[d.queryIdx].pt, q = b.keypoints[d.trainIdx].pt;
    const cv::Vec3d h = H * cv::Vec3d(p.x, p.y, 1.0);
    if (std::hypot(h[0] / h[2] - q.x, h[1] / h[2] - q.y) < tol) ++pc.correct;
  }
  return pc;
}

// Rotation about the image centre by deg (counter-clockwise on screen), same canvas size; returns the 3x3 map.
inline cv::Matx33d rotate_image(const cv::Mat& in, double deg, cv::Mat* out) {
  const cv::Point2f centre((in.cols - 1) * 0.5f, (in.rows - 1) * 0.5f);
  const cv::Mat A = cv::getRotationMatrix2D(centre, deg, 1.0);
  cv::warpAffine(in, *out, A, in.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return cv::Matx33d(A.at<double>(0, 0), A.at<double>(0, 1), A.at<double>(0, 2), A.at<double>(1, 0),
                     A.at<double>(1, 1), A.at<double>(1, 2), 0, 0, 1);
}

// cv::SIFT on a colour-invariant channel (converted to 8 bit), for the preprocessing comparison.
class ChannelSift final : public FeatureExtractor {
 public:
  explicit ChannelSift(ColourChannel c) : sift_(make_opencv_sift()) { ci_.channel = c; }
  FeatureSet extract(const cv::Mat& image) const override {
    cv::Mat f = colour_channel_image(image, ci_), u8;
    f.convertTo(u8, CV_8U, 255.0);
    return sift_->extract(u8);
  }
  std::string name() const override { return "sift/" + to_string(ci_.channel); }

 private:
  ColourInvariantOptions ci_;
  std::unique_ptr<FeatureExtractor> sift_;
};

// One method under study.
struct Method {
  std::string name;
  std::shared_ptr<FeatureExtractor> extractor;
  bool rotation = true;  // also run the rotation tests
};

struct Totals {
  double features = 0, matches = 0, judged = 0, correct = 0;
  int pairs = 0;
  double ms = 0;  // extraction time, summed over every extraction counted
  int extractions = 0;
  void add(const PairCounts& c) {
    features += 0.5 * (c.features_a + c.features_b);
    matches += c.matches;
    judged += c.judged;
    correct += c.correct;
    ++pairs;
  }
  double per_pair(double v) const { return pairs ? v / pairs : 0.0; }
  double precision() const { return judged > 0 ? correct / judged : 0.0; }
};

struct StudyOptions {
  std::filesystem::path root;        // tum_fr1_xyz folder
  std::vector<int> ks;               // first frames
  std::vector<int> gaps = {5, 15};
  std::vector<double> angles = {30, 45, 60, 90};  // rotation tests (pair k -> k+5 with k+5 rotated; and k vs k rotated)
  MatchOptions match;                // Lowe 0.8
  double max_dt_m = 0.02, max_drot_deg = 1.0;
  int min_inliers = 30;
  bool verbose = true;
};

struct PairReference {
  int k = 0, gap = 0;
  bool accepted = false;
  int inliers = 0;
  double dt_cm = 0, drot_deg = 0;
  RigidPose T;  // refined T_{k+gap,k}
};

struct StudyResult {
  std::vector<std::string> methods;
  std::map<int, std::vector<Totals>> by_gap;             // gap -> per method
  std::map<int, std::vector<Totals>> raw_mocap_by_gap;   // same pairs, judged against raw mocap
  std::map<double, std::vector<Totals>> by_angle;        // pose + rotation (k -> rotated k+5)
  std::map<double, std::vector<Totals>> by_angle_self;   // homography (k -> rotated k)
  std::vector<PairReference> references;
};

inline StudyResult run_study(const std::vector<Method>& methods, const StudyOptions& o) {
  const Intrinsics cam;
  const auto frames = load_frames(o.root);
  const Groundtruth gt = load_groundtruth(o.root / "groundtruth.txt");
  StudyResult res;
  for (const auto& m : methods) res.methods.push_back(m.name);
  const size_t M = methods.size();
  std::map<int, std::vector<Extracted>> cache;  // frame -> per method
  std::map<int, std::pair<cv::Mat, cv::Mat>> images;
  auto image = [&](int i) -> const std::pair<cv::Mat, cv::Mat>& {
    auto it = images.find(i);
    if (it != images.end()) return it->second;
    cv::Mat bgr = cv::imread(frames.at(i).rgb, cv::IMREAD_COLOR);
    cv::Mat d = cv::imread(frames.at(i).depth, cv::IMREAD_UNCHANGED);
    if (bgr.empty() || d.empty() || d.type() != CV_16UC1) throw std::runtime_error("cannot read frame " + frames.at(i).rgb);
    return images[i] = {bgr, d};
  };
  auto features = [&](int i) -> const std::vector<Extracted>& {
    auto it = cache.find(i);
    if (it != cache.end()) return it->second;
    std::vector<Extracted> v;
    const auto& im = image(i);
    for (const auto& m : methods) v.push_back(extract(*m.extractor, im.first, im.second, cam));
    return cache[i] = std::move(v);
  };
  for (int gap : o.gaps) {
    res.by_gap[gap].assign(M, {});
    res.raw_mocap_by_gap[gap].assign(M, {});
  }
  for (double a : o.angles) {
    res.by_angle[a].assign(M, {});
    res.by_angle_self[a].assign(M, {});
  }
  for (int k : o.ks) {
    for (int gap : o.gaps) {
      if (k + gap >= static_cast<int>(frames.size())) continue;
      const auto& fa = features(k);
      const auto& fb = features(k + gap);
      std::vector<std::vector<cv::DMatch>> mt(M);
      std::vector<Correspondence> pool;
      for (size_t j = 0; j < M; ++j) {
        mt[j] = match_features(fa[j].f, fb[j].f, o.match);
        for (const auto& d : mt[j])
          if (fa[j].has_depth[d.queryIdx])
            pool.push_back({fa[j].X[d.queryIdx], {fb[j].und[d.trainIdx].x, fb[j].und[d.trainIdx].y}});
      }
      RigidPose Ta, Tb;
      PairReference ref;
      ref.k = k;
      ref.gap = gap;
      if (!gt.at(frames[k].t_rgb, &Ta) || !gt.at(frames[k + gap].t_rgb, &Tb)) continue;
      const RigidPose mocap = Tb.inverse() * Ta;  // T_{k+gap,k}
      RigidPose T = mocap;
      ref.inliers = refine_pose(pool, cam, &T);
      ref.dt_cm = 100.0 * (T.t - mocap.t).norm();
      ref.drot_deg = rotation_deg(T.R * mocap.R.transpose());
      ref.accepted = ref.inliers >= o.min_inliers && ref.dt_cm <= 100.0 * o.max_dt_m && ref.drot_deg <= o.max_drot_deg;
      ref.T = T;
      res.references.push_back(ref);
      if (o.verbose)
        std::fprintf(stderr, "pair %3d -> %3d: %s, %d inliers, refinement moved %.2f cm / %.2f deg\n", k, k + gap,
                     ref.accepted ? "kept" : "DROPPED", ref.inliers, ref.dt_cm, ref.drot_deg);
      if (!ref.accepted) continue;
      for (size_t j = 0; j < M; ++j) {
        res.by_gap[gap][j].add(judge(fa[j], fb[j], mt[j], T, cam));
        res.by_gap[gap][j].ms += fa[j].f.ms_detect + fa[j].f.ms_describe + fb[j].f.ms_detect + fb[j].f.ms_describe;
        res.by_gap[gap][j].extractions += 2;
        res.raw_mocap_by_gap[gap][j].add(judge(fa[j], fb[j], mt[j], mocap, cam));
      }
      if (gap != 5) continue;
      // Rotation: frame k+5 warped about its centre; the prediction goes through the refined pose and the warp.
      for (double a : o.angles) {
        cv::Mat rot;
        const cv::Matx33d H = rotate_image(image(k + gap).first, a, &rot);
        cv::Mat rot_self;
        const cv::Matx33d Hs = rotate_image(image(k).first, a, &rot_self);
        for (size_t j = 0; j < M; ++j) {
          if (!methods[j].rotation) continue;
          Extracted b = extract(*methods[j].extractor, rot, cv::Mat(), cam);
          res.by_angle[a][j].add(judge(fa[j], b, match_features(fa[j].f, b.f, o.match), T, cam, &H));
          const FeatureSet s = methods[j].extractor->extract(rot_self);
          res.by_angle_self[a][j].add(judge_homography(fa[j].f, s, match_features(fa[j].f, s, o.match), Hs));
        }
      }
    }
    // Frames no longer needed.
    for (auto it = cache.begin(); it != cache.end();) it = it->first <= k ? cache.erase(it) : std::next(it);
    for (auto it = images.begin(); it != images.end();) it = it->first <= k ? images.erase(it) : std::next(it);
  }
  return res;
}

}  // namespace vinav::study
