// Horn/Umeyama alignment in SE(3) (as evaluate_ate.py's align()), Sim(3), position + yaw, none; error statistics.
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "vinav/eval/metrics/metrics.h"
#include "vinav/sensors/enum_names.h"

namespace vinav {

namespace {
constexpr EnumName<AlignMode> kAlignNames[] = {
    {AlignMode::SE3, "se3"}, {AlignMode::Sim3, "sim3"}, {AlignMode::PosYaw, "posyaw"}, {AlignMode::None, "none"}};
}  // namespace

const char* to_string(AlignMode mode) { return enum_to_name(kAlignNames, mode); }

std::optional<AlignMode> parse_align_mode(std::string_view text) { return enum_from_name(kAlignNames, text); }

namespace {
int min_points(AlignMode mode) {
  switch (mode) {
    case AlignMode::SE3:
    case AlignMode::Sim3: return 3;
    case AlignMode::PosYaw: return 2;
    case AlignMode::None: return 1;
  }
  return 3;
}
}  // namespace

Alignment align_points(const Eigen::Matrix3Xd& model, const Eigen::Matrix3Xd& data, AlignMode mode) {
  const std::string name = to_string(mode);
  if (model.cols() != data.cols())
    throw std::invalid_argument("align_points: " + std::to_string(model.cols()) + " model points but " +
                                std::to_string(data.cols()) + " data points");
  if (model.cols() < min_points(mode))
    throw std::invalid_argument("alignment " + name + " needs at least " + std::to_string(min_points(mode)) +
                                " point pairs, got " + std::to_string(model.cols()));
  if (!model.allFinite() || !data.allFinite()) throw std::invalid_argument("align_points: non-finite point");
  Alignment a;
  if (mode == AlignMode::None) return a;

  const Eigen::Vector3d mean_m = model.rowwise().mean();
  const Eigen::Vector3d mean_d = data.rowwise().mean();
  const Eigen::Matrix3Xd mc = model.colwise() - mean_m;
  const Eigen::Matrix3Xd dc = data.colwise() - mean_d;

  if (mode == AlignMode::PosYaw) {
    // Maximise Σ d·Rz(θ)m over θ: c·Σ(mx dx + my dy) + s·Σ(mx dy − my dx).
    const double A = (mc.row(0).array() * dc.row(0).array() + mc.row(1).array() * dc.row(1).array()).sum();
    const double B = (mc.row(0).array() * dc.row(1).array() - mc.row(1).array() * dc.row(0).array()).sum();
    if (std::hypot(A, B) <= 1e-300)
      throw std::invalid_argument("alignment posyaw is degenerate: the points do not spread in x-y");
    const double yaw = std::atan2(B, A);
    a.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    a.t = mean_d - a.R * mean_m;
    return a;
  }

  // evaluate_ate.py's align(): R from the SVD of Σ data_c·model_cᵀ, reflection fixed by det (the kernel's fit).
  std::vector<Eigen::Vector3d> src(model.cols()), dst(data.cols());
  for (Eigen::Index i = 0; i < model.cols(); ++i) src[i] = model.col(i), dst[i] = data.col(i);
  const RigidFitResult fit = fit_similarity(src, dst, mode == AlignMode::Sim3);
  if (!fit.ok) throw std::invalid_argument("alignment " + name + " is degenerate: " + fit.reason);
  return fit.transform;
}

std::vector<StampedPose> apply_alignment(const Alignment& a, const std::vector<StampedPose>& poses) {
  std::vector<StampedPose> out;
  out.reserve(poses.size());
  const Eigen::Quaterniond qR(a.R);
  for (const StampedPose& p : poses) {
    StampedPose s = p;
    s.p = a.scale * (a.R * p.p) + a.t;
    s.q = (qR * p.q).normalized();
    out.push_back(s);
  }
  return out;
}

ErrorStats compute_stats(std::vector<double> v) {
  if (v.empty()) throw std::invalid_argument("compute_stats: no values");
  ErrorStats s;
  s.count = static_cast<int>(v.size());
  const double n = static_cast<double>(v.size());
  double sum = 0.0, sq = 0.0;
  for (double x : v) {
    if (!std::isfinite(x)) throw std::invalid_argument("compute_stats: non-finite value");
    sum += x;
    sq += x * x;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sq / n);
  double var = 0.0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(var / n);
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  const size_t h = v.size() / 2;
  s.median = v.size() % 2 ? v[h] : (v[h - 1] + v[h]) / 2.0;
  return s;
}

}  // namespace vinav
