// Per-keyframe marginal covariances of a chain graph (see keyframe_covariance.h).
#include "vinav/estimation/graph/keyframe_covariance.h"

#include <Eigen/Cholesky>
#include <string>

namespace vinav {

namespace {

using Mat30 = Eigen::Matrix<double, 2 * kErrorDim, 2 * kErrorDim>;

// S⁻¹ of a symmetric positive-definite block, or false.
bool spd_inverse(const Mat15& S, Mat15* inv) {
  const Eigen::LLT<Mat15> llt(0.5 * (S + S.transpose()));
  if (llt.info() != Eigen::Success) return false;
  *inv = llt.solve(Mat15::Identity());
  return inv->allFinite();
}

}  // namespace

KeyframeCovariances keyframe_marginal_covariances(const FactorGraph& graph) {
  KeyframeCovariances out;
  if (graph.empty()) {
    out.message = "the graph has no keyframe";
    return out;
  }
  if (graph.estimates_time_offset() || graph.estimates_gravity_direction()) {
    out.message = "td or the gravity direction is a variable: the information is not a keyframe chain";
    return out;
  }
  const std::int64_t first = graph.first_id();
  const int n = static_cast<int>(graph.size());
  std::vector<Mat15> D(n, Mat15::Zero()), B(n > 1 ? n - 1 : 0, Mat15::Zero());
  auto lookup = [&](std::int64_t id) -> const GraphKeyframe& { return graph.keyframe(id); };
  const Vec3 g = graph.gravity();
  for (const Factor& f : graph.factors()) {
    const std::int64_t a = f.first_keyframe(), b = f.last_keyframe();
    if (b - a > 1) {
      out.message = "a factor links keyframes " + std::to_string(a - first) + " and " + std::to_string(b - first) +
                    ": the information is not a chain";
      return out;
    }
    std::vector<std::int64_t> ids = {a};
    if (b != a) ids.push_back(b);
    const LinearizedFactor lin = linearize(f, ids, lookup, g.data());
    const int k = static_cast<int>(a - first);
    if (ids.size() == 1) {
      D[k] += lin.J.transpose() * lin.J;
    } else {
      const Mat30 H = lin.J.transpose() * lin.J;
      D[k] += H.topLeftCorner<kErrorDim, kErrorDim>();
      D[k + 1] += H.bottomRightCorner<kErrorDim, kErrorDim>();
      B[k] += H.topRightCorner<kErrorDim, kErrorDim>();
    }
  }
  std::vector<Mat15> S_inv(n);
  Mat15 S = D[0];
  for (int k = 0; k < n; ++k) {
    if (k > 0) S = D[k] - B[k - 1].transpose() * S_inv[k - 1] * B[k - 1];
    if (!spd_inverse(S, &S_inv[k])) {
      out.message = "the information of keyframe " + std::to_string(k) +
                    " (given the factors before it) is not positive definite: a direction no factor informs";
      return out;
    }
  }
  out.P.assign(n, Mat15::Zero());
  out.P[n - 1] = S_inv[n - 1];
  for (int k = n - 2; k >= 0; --k) {
    const Mat15 G = S_inv[k] * B[k];
    out.P[k] = S_inv[k] + G * out.P[k + 1] * G.transpose();
    out.P[k] = 0.5 * (out.P[k] + out.P[k].transpose()).eval();
  }
  out.ok = true;
  return out;
}

}  // namespace vinav
