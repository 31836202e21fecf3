// Simulated trajectories: C2 planar spline through waypoints, the wheeled-robot trajectory, rigid attachment.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "vinav/sensors/errors.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/sim/trajectory.h"

namespace vinav::sim {
namespace {


// Slopes m_i of the C2 cubic Hermite spline through y at knot times t (clamped ends: m0, mN given; or periodic).
std::vector<Eigen::Vector2d> solve_slopes(const std::vector<Eigen::Vector2d>& y, const std::vector<double>& h,
                                          bool closed, const Eigen::Vector2d& m_first, const Eigen::Vector2d& m_last) {
  const int n = static_cast<int>(y.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, 2);
  for (int i = 0; i < n; ++i) {
    if (!closed && (i == 0 || i == n - 1)) {
      A(i, i) = 1.0;
      b.row(i) = (i == 0 ? m_first : m_last).transpose();
      continue;
    }
    const int im = (i - 1 + n) % n, ip = (i + 1) % n;
    const double h0 = h[(i - 1 + n) % n], h1 = h[i];  // segment (i-1 -> i) and (i -> i+1)
    A(i, im) += h1;
    A(i, i) += 2.0 * (h0 + h1);
    A(i, ip) += h0;
    b.row(i) = (3.0 * (h1 * (y[i] - y[im]) / h0 + h0 * (y[ip] - y[i]) / h1)).transpose();
  }
  const Eigen::MatrixXd m = A.partialPivLu().solve(b);
  std::vector<Eigen::Vector2d> out(n);
  for (int i = 0; i < n; ++i) out[i] = m.row(i).transpose();
  return out;
}

double wrap_phase(std::mt19937_64& rng) { return std::uniform_real_distribution<double>(0.0, kTwoPi)(rng); }

}  // namespace

PlanarSpline::PlanarSpline(std::vector<Eigen::Vector2d> points, bool closed, double speed_mps) : closed_(closed) {
  if (!(speed_mps > 0 && std::isfinite(speed_mps))) throw std::invalid_argument("spline speed must be positive");
  for (const auto& p : points)
    if (!p.allFinite()) throw std::invalid_argument("waypoints must be finite");
  // Drop consecutive duplicates, and the closing duplicate of a loop.
  std::vector<Eigen::Vector2d> pts;
  for (const auto& p : points)
    if (pts.empty() || (p - pts.back()).norm() > 1e-9) pts.push_back(p);
  if (closed && pts.size() > 1 && (pts.back() - pts.front()).norm() < 1e-9) pts.pop_back();
  if (pts.size() < 2 || (closed && pts.size() < 3))
    throw std::invalid_argument("a path needs at least 2 distinct waypoints (3 for a loop)");
  points_ = pts;
  const int n = static_cast<int>(pts.size());
  const int segments = closed ? n : n - 1;
  auto end_point = [&](int s) { return pts[(s + 1) % n]; };
  std::vector<double> h(segments);
  for (int s = 0; s < segments; ++s) h[s] = (end_point(s) - pts[s]).norm() / speed_mps;
  const Eigen::Vector2d m_first = speed_mps * (pts[1] - pts[0]).normalized();
  const Eigen::Vector2d m_last = speed_mps * (pts[n - 1] - pts[n - 2]).normalized();

  // Knot times from arc length: start from chords, then rescale each segment by its arc length (3 rounds), so
  // the speed stays close to the nominal one on curved segments too.
  for (int round = 0; round < 4; ++round) {
    const auto m = solve_slopes(pts, h, closed, m_first, m_last);
    coeffs_.assign(segments, Eigen::Matrix<double, 2, 4>::Zero());
    for (int s = 0; s < segments; ++s) {
      const Eigen::Vector2d y0 = pts[s], y1 = end_point(s), m0 = m[s], m1 = m[(s + 1) % n];
      coeffs_[s].col(0) = y0;
      coeffs_[s].col(1) = h[s] * m0;
      coeffs_[s].col(2) = 3.0 * (y1 - y0) - 2.0 * h[s] * m0 - h[s] * m1;
      coeffs_[s].col(3) = 2.0 * (y0 - y1) + h[s] * m0 + h[s] * m1;
    }
    if (round == 3) break;
    for (int s = 0; s < segments; ++s) {  // Simpson's rule on |dp/ds|, 64 intervals
      const int k = 64;
      double len = 0;
      for (int i = 0; i <= k; ++i) {
        const double u = static_cast<double>(i) / k;
        const Eigen::Vector2d d = coeffs_[s].col(1) + 2.0 * u * coeffs_[s].col(2) + 3.0 * u * u * coeffs_[s].col(3);
        len += (i == 0 || i == k ? 1.0 : (i % 2 ? 4.0 : 2.0)) * d.norm();
      }
      len /= 3.0 * k;
      h[s] = len / speed_mps;
    }
  }
  knots_.assign(segments + 1, 0.0);
  for (int s = 0; s < segments; ++s) knots_[s + 1] = knots_[s] + h[s];
}

void PlanarSpline::Evaluate(double t, Eigen::Vector2d* p, Eigen::Vector2d* v, Eigen::Vector2d* a,
                            Eigen::Vector2d* j) const {
  t = std::clamp(t, 0.0, knots_.back());
  int s = static_cast<int>(std::upper_bound(knots_.begin(), knots_.end(), t) - knots_.begin()) - 1;
  s = std::clamp(s, 0, static_cast<int>(coeffs_.size()) - 1);
  const double h = knots_[s + 1] - knots_[s];
  const double u = (t - knots_[s]) / h;
  const auto& c = coeffs_[s];
  if (p) *p = c.col(0) + u * (c.col(1) + u * (c.col(2) + u * c.col(3)));
  if (v) *v = (c.col(1) + u * (2.0 * c.col(2) + 3.0 * u * c.col(3))) / h;
  if (a) *a = (2.0 * c.col(2) + 6.0 * u * c.col(3)) / (h * h);
  if (j) *j = 6.0 * c.col(3) / (h * h * h);
}

bool RobotPathOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("speed_mps", speed_mps, Bounds::open(0.0, 10.0))
      .number("body_height_m", body_height_m, Bounds::any())
      .number("duration_s", duration_s, Bounds::non_negative())
      .number("roll_amplitude_rad", roll_amplitude_rad, Bounds::closed_open(0.0, 0.3))
      .number("pitch_amplitude_rad", pitch_amplitude_rad, Bounds::closed_open(0.0, 0.3))
      .number("jitter_freq1_hz", jitter_freq1_hz, Bounds::closed_open(0.0, 50.0))
      .number("jitter_freq2_hz", jitter_freq2_hz, Bounds::closed_open(0.0, 50.0))
      .ok();
}

RobotTrajectory::RobotTrajectory(const std::vector<Eigen::Vector2d>& waypoints, const RobotPathOptions& options)
    : spline_(waypoints, options.closed, options.speed_mps), options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("robot path options: " + why);
  if (options.duration_s > 0.0) {
    if (!spline_.closed() && options.duration_s > spline_.period() + 1e-9)
      throw std::invalid_argument("the open path takes " + std::to_string(spline_.period()) +
                                  " s at this speed; duration " + std::to_string(options.duration_s) +
                                  " s does not fit (lower the speed or use a loop)");
    duration_ = options.duration_s;
  } else {
    duration_ = spline_.period();
  }
  std::mt19937_64 rng(options.jitter_seed);
  for (double& ph : phase_) ph = wrap_phase(rng);
  min_speed_ = 1e300;
  max_speed_ = 0;
  const int k = 4000;
  for (int i = 0; i <= k; ++i) {
    Eigen::Vector2d v;
    spline_.Evaluate(spline_.period() * i / k, nullptr, &v, nullptr, nullptr);
    min_speed_ = std::min(min_speed_, v.norm());
    max_speed_ = std::max(max_speed_, v.norm());
  }
  if (min_speed_ < 0.2 * options.speed_mps)
    throw std::invalid_argument("the spline through the waypoints nearly stops (speed " + std::to_string(min_speed_) +
                                " m/s): the heading is undefined; space the waypoints more evenly");
}

KinematicState RobotTrajectory::Evaluate(double t) const {
  t = std::clamp(t, 0.0, duration_);
  double ts = t;
  if (spline_.closed()) ts = std::fmod(t, spline_.period());
  Eigen::Vector2d p, v, a, j;
  spline_.Evaluate(ts, &p, &v, &a, &j);
  const double s2 = v.squaredNorm();
  const double cross = v.x() * a.y() - v.y() * a.x();
  const double psi = std::atan2(v.y(), v.x());
  const double psi_d = cross / s2;
  const double psi_dd = ((v.x() * j.y() - v.y() * j.x()) * s2 - cross * 2.0 * v.dot(a)) / (s2 * s2);

  // Jitter: two sinusoids each for roll and pitch.
  const double w1 = kTwoPi * options_.jitter_freq1_hz, w2 = kTwoPi * options_.jitter_freq2_hz;
  auto sines = [&](double amp, double ph1, double ph2, double* d, double* dd) {
    const double s1 = std::sin(w1 * t + ph1), c1 = std::cos(w1 * t + ph1);
    const double s2v = std::sin(w2 * t + ph2), c2 = std::cos(w2 * t + ph2);
    *d = amp * (w1 * c1 + w2 * c2);
    *dd = -amp * (w1 * w1 * s1 + w2 * w2 * s2v);
    return amp * (s1 + s2v);
  };
  double phi_d, phi_dd, th_d, th_dd;
  const double phi = sines(options_.roll_amplitude_rad, phase_[0], phase_[1], &phi_d, &phi_dd);
  const double th = sines(options_.pitch_amplitude_rad, phase_[2], phase_[3], &th_d, &th_dd);

  KinematicState st;
  st.q_w_b = Quat(Eigen::AngleAxisd(psi, Vec3::UnitZ()) * Eigen::AngleAxisd(th, Vec3::UnitY()) *
                  Eigen::AngleAxisd(phi, Vec3::UnitX()));
  st.p_w = Vec3(p.x(), p.y(), options_.body_height_m);
  st.v_w = Vec3(v.x(), v.y(), 0.0);
  st.a_w = Vec3(a.x(), a.y(), 0.0);
  // ZYX Euler rates -> body rate: ω_b = E [φ̇ θ̇ ψ̇]ᵀ, and its derivative.
  const double sf = std::sin(phi), cf = std::cos(phi), sth = std::sin(th), cth = std::cos(th);
  Mat3 E;
  E << 1, 0, -sth, 0, cf, sf * cth, 0, -sf, cf * cth;
  Mat3 Ed;
  Ed << 0, 0, -cth * th_d, 0, -sf * phi_d, cf * cth * phi_d - sf * sth * th_d, 0, -cf * phi_d,
      -sf * cth * phi_d - cf * sth * th_d;
  const Vec3 rates(phi_d, th_d, psi_d), rates_d(phi_dd, th_dd, psi_dd);
  st.omega_b = E * rates;
  st.alpha_b = Ed * rates + E * rates_d;
  return st;
}

KinematicState attach(const KinematicState& body, const Pose& T_b_x) {
  const Mat3 R_w_b = body.q_w_b.toRotationMatrix();
  const Mat3 R_b_x = T_b_x.q.toRotationMatrix();
  const Vec3& r = T_b_x.p;
  KinematicState x;
  x.q_w_b = (body.q_w_b * T_b_x.q).normalized();
  x.p_w = body.p_w + R_w_b * r;
  x.v_w = body.v_w + R_w_b * body.omega_b.cross(r);
  x.a_w = body.a_w + R_w_b * (body.alpha_b.cross(r) + body.omega_b.cross(body.omega_b.cross(r)));
  x.omega_b = R_b_x.transpose() * body.omega_b;
  x.alpha_b = R_b_x.transpose() * body.alpha_b;
  return x;
}

std::vector<Eigen::Vector2d> read_waypoints(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open the waypoint file");
  std::vector<Eigen::Vector2d> out;
  std::string line;
  int line_no = 0, col_x = 0, col_y = 1;
  bool seen_data_or_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> tok;
    {
      std::string cur;
      for (char ch : line) {
        if (ch == ',' || ch == ' ' || ch == '\t' || ch == ';') {
          if (!cur.empty()) tok.push_back(cur);
          cur.clear();
        } else {
          cur += ch;
        }
      }
      if (!cur.empty()) tok.push_back(cur);
    }
    auto numeric = [](const std::string& s, double* v) {
      char* end = nullptr;
      *v = std::strtod(s.c_str(), &end);
      return end != s.c_str() && *end == '\0' && std::isfinite(*v);
    };
    double dummy;
    if (!seen_data_or_header && !tok.empty() && !numeric(tok[0], &dummy)) {  // header line
      seen_data_or_header = true;
      int ix = -1, iy = -1;
      for (int i = 0; i < static_cast<int>(tok.size()); ++i) {
        if (tok[i] == "true_x" || (ix < 0 && tok[i] == "x")) ix = i;
        if (tok[i] == "true_y" || (iy < 0 && tok[i] == "y")) iy = i;
      }
      if (ix < 0 || iy < 0) throw InputError(path, line_no, "header names no x/y (or true_x/true_y) column");
      col_x = ix;
      col_y = iy;
      continue;
    }
    seen_data_or_header = true;
    const int need = std::max(col_x, col_y) + 1;
    if (static_cast<int>(tok.size()) < need)
      throw InputError(path, line_no, "expected at least " + std::to_string(need) + " columns, got " +
                                          std::to_string(tok.size()));
    Eigen::Vector2d p;
    if (!numeric(tok[col_x], &p.x()) || !numeric(tok[col_y], &p.y()))
      throw InputError(path, line_no, "x and y must be finite numbers");
    out.push_back(p);
  }
  if (out.size() < 2) throw InputError(path, line_no, "a waypoint file needs at least 2 waypoints");
  return out;
}

std::vector<Eigen::Vector2d> paper_waypoints(const std::string& scenario) {
  if (scenario == "line")  // Table 5
    return {{0, 0}, {0, 0.2}, {0, 0.4}, {0, 0.6}, {0, 0.7}, {0, 1.0}};
  if (scenario == "ellipse")  // Table 7, returns to (0, 0)
    return {{0, 0}, {-2, -1}, {-3.5, -4}, {-3, -6}, {-1, -7}, {1, -4}, {1.4, -2}, {0, 0}};
  if (scenario == "polygon")  // Table 9, clockwise
    return {{0, 0}, {2.5, 0}, {3.7, 1}, {3.7, 2.3}, {3, 3}, {2, 3}, {1.3, 2.2}, {0, 1.5}, {0, 0}};
  throw std::invalid_argument("unknown paper scenario '" + scenario + "' (line, ellipse, polygon)");
}

bool paper_scenario_closed(const std::string& scenario) { return scenario == "ellipse" || scenario == "polygon"; }

Pose default_T_b_c() {
  Mat3 R_b_c;
  R_b_c.col(0) = Vec3(0, -1, 0);  // camera x (right) = −body y
  R_b_c.col(1) = Vec3(0, 0, -1);  // camera y (down)  = −body z
  R_b_c.col(2) = Vec3(1, 0, 0);   // camera z (forward) = body x
  return Pose(Quat(R_b_c), Vec3(0.10, 0.0, 0.20));
}

}  // namespace vinav::sim
