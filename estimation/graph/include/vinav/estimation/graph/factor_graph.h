// Keyframes and factors as one Ceres problem: what is solved (the graph), how (GraphSolverOptions), what happened
// (GraphSolveReport); and the marginalisation of the oldest keyframe into a linear prior (sliding window).
//
// Gauge: the absolute position and yaw of an inertial problem are fixed only by a prior or absolute factors, so
// solve() refuses a graph without a prior factor (a free gauge makes the normal equations singular and Ceres would
// return an arbitrary point of the null space). Keyframes are kept in a deque: ids are consecutive, adding at the
// back and removing at the front keep the other keyframes' parameter blocks where Ceres saw them.
//
// Marginalisation (Schur complement): the factors reading the oldest keyframe m are linearised at the current
// estimate in the vinav error state, H = JᵀJ, g = Jᵀr over [m, rest]; H* = H_rr − H_rm H_mm⁺ H_mr,
// g* = g_r − H_rm H_mm⁺ g_m. Numerically safe: H_mm⁺ and the square root of H* come from eigen-decompositions in
// which eigenvalues below eigen_floor (relative to the largest) are dropped — directions the marginalised factors do
// not inform (e.g. yaw of a fix-less window) stay uninformed instead of becoming huge, noisy information. With
// H* = V Λ Vᵀ the prior is r = Λ^½ Vᵀ (x̄ ⊟ x) + Λ^-½ Vᵀ g*, whose cost is ½ δᵀH*δ + g*ᵀδ + const. The Jacobians
// are evaluated once, at the marginalisation point (no first-estimate Jacobians for the remaining factors).
// A graph that estimates the camera-IMU offset td keeps it in the marginalised set: the prior is then on the next
// keyframe and td (16 columns), so what the dropped measurements said about td stays in the window.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include "vinav/estimation/graph/factors.h"
#include "vinav/sensors/gravity.h"

namespace vinav {

struct GraphSolverOptions {
  enum class LinearSolver { SparseCholesky, DenseCholesky };
  LinearSolver linear_solver = LinearSolver::SparseCholesky;  ///< sparse: SuiteSparse if built in, else Eigen's
  int max_iterations = 30;          ///< Levenberg-Marquardt iterations
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;
  int num_threads = 1;
  bool IsValid(std::string* error) const;
};

struct GraphSolveReport {
  bool usable = false;         ///< Ceres' IsSolutionUsable and every estimate finite
  std::string message;         ///< Ceres' message, or why the graph was not solved
  std::string linear_solver;   ///< what Ceres used (e.g. SPARSE_NORMAL_CHOLESKY (SUITE_SPARSE))
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  double seconds = 0;
  /// With the time offset estimated: its value and 1σ (Ceres' covariance of the td block; NaN when that failed).
  double td_s = std::numeric_limits<double>::quiet_NaN();
  double td_sigma_s = std::numeric_limits<double>::quiet_NaN();
};

/// The sparse linear algebra this Ceres has: "SUITE_SPARSE", "EIGEN_SPARSE", or "" (none).
std::string sparse_backend();

struct MarginalizationOptions {
  double eigen_floor = 1e-10;  ///< eigenvalues below this × the largest are dropped (see the header text)
};

class FactorGraph {
 public:
  /// Appends a keyframe (id = last_id() + 1, or first_id for the first one); its stamp must increase.
  std::int64_t add_keyframe(const NavState& x);
  /// The graph's gravity vector in W (read by every IMU factor): held constant, or with estimate_direction its
  /// direction is a variable (|g| fixed) — then marginalize_oldest() refuses (the window keeps g fixed).
  void set_gravity(const Vec3& g, bool estimate_direction);
  Vec3 gravity() const { return Vec3(gravity_[0], gravity_[1], gravity_[2]); }
  /// The camera-IMU offset td (s) read by the time-offset factors: held constant at td, or with estimate a variable
  /// bounded to [td − bound_s, td + bound_s] (the first-order shift of the pose factors holds for small changes).
  void set_time_offset(double td, bool estimate, double bound_s);
  double time_offset() const { return td_[0]; }
  /// Moves the current value of td (a start for the solver), keeping the bounds' centre.
  void set_time_offset_value(double td) { td_[0] = td; }
  bool estimates_time_offset() const { return estimate_td_; }
  bool estimates_gravity_direction() const { return estimate_gravity_; }
  /// Adds a factor; every keyframe it reads must be in the graph.
  void add_factor(Factor f);
  GraphSolveReport solve(const GraphSolverOptions& options);
  /// Replaces every factor reading the oldest keyframe by a linear prior on the next one, and drops the oldest.
  /// Throws std::logic_error when a factor links the oldest keyframe to any keyframe but the next.
  void marginalize_oldest(const MarginalizationOptions& options = {});

  bool empty() const { return keyframes_.empty(); }
  std::size_t size() const { return keyframes_.size(); }
  std::int64_t first_id() const { return first_id_; }
  std::int64_t last_id() const { return first_id_ + static_cast<std::int64_t>(keyframes_.size()) - 1; }
  const GraphKeyframe& keyframe(std::int64_t id) const;
  GraphKeyframe& keyframe(std::int64_t id);
  const std::vector<Factor>& factors() const { return factors_; }
  int count(Factor::Kind kind) const;

 private:
  std::deque<GraphKeyframe> keyframes_;
  std::int64_t first_id_ = 0;
  std::vector<Factor> factors_;
  std::array<double, 3> gravity_{0, 0, -kStandardGravity};
  bool estimate_gravity_ = false;
  std::array<double, 1> td_{0};
  double td_center_ = 0, td_bound_ = 0;
  bool estimate_td_ = false;
  double* block(const FactorBlock& b);
};

/// The Schur complement of the first m variables of (H, g), with the eigenvalue floor: returns the prior's A, b
/// (rows for the kept eigenvalues only). Exposed for tests.
void schur_marginal_prior(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, int m, double eigen_floor,
                          Eigen::MatrixXd* A, Eigen::VectorXd* b);

}  // namespace vinav
