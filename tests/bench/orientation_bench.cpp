// The paper's Φ-Ω-K similarity adjustment (frontend/absolute_orientation.h: a hand-written Gauss-Newton over
// (Φ, Ω, K, λ, ΔX) from the four-far-apart-points start) against Ceres solving the same least squares: the same
// residual dst − (λ·R·src + t) (automatic differentiation), rotation on the quaternion manifold, the same start,
// Levenberg-Marquardt with DENSE_QR, one thread, at most the same 30 iterations. Both are checked against the
// closed-form optimum of that cost (Umeyama), which the VO uses by default. Input: synthetic 3-D/3-D
// correspondences with known truth (100 points in a 3 m box, 5 mm noise per axis, a random motion; rigid and with
// scale). main() prints the time ratio and each method's distance to the optimum.
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <cstdio>
#include <random>
#include <vector>

#include "ratio_reporter.h"
#include "vinav/frontend/absolute_orientation.h"
#include "vinav/sensors/geometry.h"

namespace vinav {
namespace {

constexpr int kSets = 50;

struct PointSet {
  std::vector<Vec3> src, dst;
  SimilarityTransform start;    ///< the four-point initial solution both methods start from
  SimilarityTransform optimum;  ///< the closed-form least-squares optimum (Umeyama)
};

std::vector<PointSet> make_sets(bool scale) {
  std::mt19937 rng(scale ? 31 : 29);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  AbsoluteOrientationOptions o;
  o.estimate_scale = scale;
  std::vector<PointSet> sets(kSets);
  for (PointSet& s : sets) {
    const Mat3 R = so3_exp(0.6 * Vec3(n01(rng), n01(rng), n01(rng))).toRotationMatrix();
    const Vec3 t(n01(rng), n01(rng), n01(rng));
    const double lambda = scale ? 1.0 + 0.1 * n01(rng) : 1.0;
    for (int i = 0; i < 100; ++i) {
      const Vec3 x(u(rng), u(rng), 2.0 + u(rng));
      s.src.push_back(x);
      s.dst.push_back(lambda * (R * x) + t + 0.005 * Vec3(n01(rng), n01(rng), n01(rng)));
    }
    s.start = four_point_initial(s.src, s.dst, o).transform;
    s.optimum = umeyama(s.src, s.dst, scale).transform;
  }
  return sets;
}
const std::vector<PointSet>& sets(bool scale) {
  static const std::vector<PointSet> rigid = make_sets(false), similarity = make_sets(true);
  return scale ? similarity : rigid;
}

struct PointCost {
  Vec3 src, dst;
  template <typename T>
  bool operator()(const T* q, const T* t, const T* log_scale, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> Q(q);
    const Eigen::Matrix<T, 3, 1> x = exp(log_scale[0]) * (Q * src.cast<T>()) + Eigen::Matrix<T, 3, 1>(t[0], t[1], t[2]);
    for (int k = 0; k < 3; ++k) r[k] = T(dst[k]) - x[k];
    return true;
  }
};

SimilarityTransform adjust_with_ceres(const PointSet& s, bool scale, int max_iterations) {
  Quat q(s.start.R);
  double qv[4] = {q.x(), q.y(), q.z(), q.w()};  // Eigen's storage order, as EigenQuaternionManifold expects
  double t[3] = {s.start.t.x(), s.start.t.y(), s.start.t.z()};
  double log_scale = std::log(s.start.scale);
  ceres::Problem problem;
  problem.AddParameterBlock(qv, 4, new ceres::EigenQuaternionManifold());
  problem.AddParameterBlock(t, 3);
  problem.AddParameterBlock(&log_scale, 1);
  if (!scale) problem.SetParameterBlockConstant(&log_scale);
  for (size_t i = 0; i < s.src.size(); ++i)
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PointCost, 3, 4, 3, 1>(new PointCost{s.src[i], s.dst[i]}), nullptr, qv, t,
        &log_scale);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  SimilarityTransform out;
  out.R = Quat(qv[3], qv[0], qv[1], qv[2]).normalized().toRotationMatrix();
  out.t = Vec3(t[0], t[1], t[2]);
  out.scale = std::exp(log_scale);
  return out;
}

// Each method's largest distance to the closed-form optimum (rotation rad, translation m, scale), per case.
struct Distance {
  double rot = 0, trans = 0, scale = 0;
  bool filled = false;
};
Distance& distance(int method, bool scale) {
  static Distance d[2][2];
  return d[method][scale ? 1 : 0];
}

template <typename Adjust>
void time_adjustment(benchmark::State& state, int method, bool scale, Adjust adjust) {
  std::vector<SimilarityTransform> out(kSets);
  size_t k = 0;
  for (auto _ : state) {
    out[k] = adjust(sets(scale)[k]);
    k = (k + 1) % kSets;
  }
  Distance& d = distance(method, scale);
  d = Distance{};
  for (int i = 0; i < kSets && i < static_cast<int>(state.iterations()); ++i) {
    const SimilarityTransform& o = sets(scale)[i].optimum;
    d.rot = std::max(d.rot, Eigen::AngleAxisd(o.R.transpose() * out[i].R).angle());
    d.trans = std::max(d.trans, (o.t - out[i].t).norm());
    d.scale = std::max(d.scale, std::abs(o.scale - out[i].scale));
  }
  d.filled = state.iterations() >= kSets;
}

void BM_PaperAdjustmentHandWritten(benchmark::State& state) {
  const bool scale = state.range(0) != 0;
  AbsoluteOrientationOptions o;
  o.method = AbsoluteOrientationMethod::PaperAdjustment;
  o.estimate_scale = scale;
  time_adjustment(state, 0, scale, [&](const PointSet& s) {
    const AbsoluteOrientationResult r = paper_similarity_adjustment(s.src, s.dst, s.start, o);
    if (!r.ok) state.SkipWithError(r.reason.c_str());
    return r.transform;
  });
}
BENCHMARK(BM_PaperAdjustmentHandWritten)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

void BM_PaperAdjustmentCeres(benchmark::State& state) {
  const bool scale = state.range(0) != 0;
  const int iterations = AbsoluteOrientationOptions{}.max_iterations;
  time_adjustment(state, 1, scale, [&](const PointSet& s) { return adjust_with_ceres(s, scale, iterations); });
}
BENCHMARK(BM_PaperAdjustmentCeres)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

void print_comparison(const bench::RatioReporter& reporter) {
  for (int scale = 0; scale <= 1; ++scale) {
    const std::string a = "BM_PaperAdjustmentHandWritten/" + std::to_string(scale);
    const std::string b = "BM_PaperAdjustmentCeres/" + std::to_string(scale);
    const char* what = scale ? "similarity (scale estimated)" : "rigid (scale 1, as the VO)";
    if (reporter.has(a) && reporter.has(b))
      std::printf("%s: time ratio hand-written / Ceres: CPU %.3f (%.1f vs %.1f us), wall %.3f\n", what,
                  reporter.cpu_ms(a) / reporter.cpu_ms(b), reporter.cpu_ms(a), reporter.cpu_ms(b),
                  reporter.wall_ms(a) / reporter.wall_ms(b));
    const Distance &h = distance(0, scale), &c = distance(1, scale);
    if (h.filled && c.filled)
      std::printf("%s: largest distance to the closed-form optimum over %d sets: hand-written %.2g rad / %.2g m / "
                  "%.2g, Ceres %.2g rad / %.2g m / %.2g (rotation / translation / scale)\n",
                  what, kSets, h.rot, h.trans, h.scale, c.rot, c.trans, c.scale);
  }
}

}  // namespace
}  // namespace vinav

int main(int argc, char** argv) { return vinav::bench::run_benchmarks_then(argc, argv, vinav::print_comparison); }
