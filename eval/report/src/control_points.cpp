// Control points the paper's way: passes of the true trajectory, the estimate at each pass, the paper's tables.
#include "vinav/eval/report/control_points.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "vinav/sensors/csv_table.h"
#include "vinav/sensors/errors.h"

namespace vinav {

namespace {

Eigen::Vector2d xy(const StampedPose& p) { return p.p.head<2>(); }

// The point of segment a-b closest to w: parameter u in [0, 1] and its distance.
double closest_on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& w, double* u) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  *u = len2 > 0 ? std::clamp((w - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + *u * d - w).norm();
}

}  // namespace

std::vector<ControlPointPass> find_control_point_passes(const std::vector<StampedPose>& truth,
                                                        const std::vector<Eigen::Vector2d>& waypoints,
                                                        const ControlPointOptions& options) {
  if (truth.size() < 2) throw std::invalid_argument("control points: the true trajectory needs at least 2 poses");
  if (waypoints.empty()) throw std::invalid_argument("control points: no waypoints");
  const size_t n = truth.size();
  std::vector<ControlPointPass> passes;
  size_t start = 0;
  for (size_t i = 0; i < waypoints.size(); ++i) {
    const Eigen::Vector2d& w = waypoints[i];
    auto dist = [&](size_t k) { return (xy(truth[k]) - w).norm(); };
    // The first stretch within the radius after the previous pass, and its closest sample.
    size_t best = n;
    for (size_t k = start; k < n; ++k) {
      if (dist(k) > options.pass_radius_m) {
        if (best < n) break;
        continue;
      }
      if (best == n || dist(k) < dist(best)) best = k;
    }
    ControlPointPass pass;
    pass.waypoint = static_cast<int>(i) + 1;
    pass.truth = w;
    if (best == n) {  // never close enough: the closest approach after the previous pass
      pass.within_radius = false;
      best = start;
      for (size_t k = start; k < n; ++k)
        if (dist(k) < dist(best)) best = k;
    }
    // Between samples: the closer of the two adjacent segments.
    double miss = dist(best);
    double t = static_cast<double>(truth[best].t);
    for (size_t a : {best > 0 ? best - 1 : best, best}) {
      const size_t b = a + 1;
      if (b >= n || a < start) continue;
      double u = 0;
      const double d = closest_on_segment(xy(truth[a]), xy(truth[b]), w, &u);
      if (d < miss) {
        miss = d;
        t = static_cast<double>(truth[a].t) + u * static_cast<double>(truth[b].t - truth[a].t);
      }
    }
    pass.t = static_cast<Timestamp>(std::llround(t));
    pass.miss_m = miss;
    passes.push_back(pass);
    start = best;
  }
  return passes;
}

bool planar_position_at(const std::vector<StampedPose>& poses, Timestamp t, Eigen::Vector2d* out) {
  if (poses.empty() || t < poses.front().t || t > poses.back().t) return false;
  const auto it = std::lower_bound(poses.begin(), poses.end(), t,
                                   [](const StampedPose& p, Timestamp s) { return p.t < s; });
  if (it->t == t || it == poses.begin()) {
    *out = xy(*it);
    return true;
  }
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double u = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  *out = (1.0 - u) * xy(a) + u * xy(b);
  return true;
}

ControlPointTable evaluate_control_points(const std::vector<ControlPointPass>& passes,
                                          const std::vector<StampedPose>& estimate, Timestamp hold_ns) {
  ControlPointTable table;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double dist = 0;
  int used = 0;
  for (const ControlPointPass& p : passes) {
    ControlPointRow row;
    row.pass = p;
    row.has_estimate = planar_position_at(estimate, p.t, &row.estimate);
    if (!row.has_estimate && !estimate.empty() && p.t > estimate.back().t && p.t - estimate.back().t <= hold_ns) {
      row.estimate = estimate.back().p.head<2>();
      row.has_estimate = true;
    }
    if (row.has_estimate) {
      row.abs_error = (row.estimate - p.truth).cwiseAbs();
      sum += row.abs_error;
      dist += (row.estimate - p.truth).norm();
      ++used;
    } else {
      ++table.missing;
    }
    table.rows.push_back(row);
  }
  if (used > 0) {
    table.mean_abs_error = sum / used;
    table.mean_distance_m = dist / used;
  }
  return table;
}

Eigen::Vector2d PaperControlPointTable::mean_abs_error(const std::vector<Eigen::Vector2d>& est,
                                                       const std::vector<Eigen::Vector2d>& truth) {
  if (est.size() != truth.size() || est.empty())
    throw std::invalid_argument("paper table: estimate and truth columns differ in length");
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < est.size(); ++i) s += (est[i] - truth[i]).cwiseAbs();
  return s / static_cast<double>(est.size());
}

PaperStatedAverages paper_stated_averages(const std::string& scenario) {
  // Tables 6, 8 and 10 as printed (paper_tables/README.md).
  if (scenario == "line") return {{0.06, 0.02}, {0.02, 0.01}};
  if (scenario == "ellipse") return {{0.55, 0.39}, {0.06, 0.12}};
  if (scenario == "polygon") return {{0.11, 0.22}, {0.06, 0.15}};
  throw std::invalid_argument("no paper averages for scenario '" + scenario + "'");
}

PaperControlPointTable load_paper_control_points(const std::filesystem::path& tables_dir,
                                                 const std::string& scenario) {
  const std::filesystem::path file = tables_dir / (scenario + "_control_points.csv");
  const CsvTable csv = read_csv_table(file);
  csv.expect_header({"waypoint", "true_x", "true_y", "kinect_x", "kinect_y", "imu_kinect_x", "imu_kinect_y"});
  PaperControlPointTable t;
  t.name = scenario;
  for (size_t i = 0; i < csv.rows.size(); ++i) {
    csv.number(i, "waypoint");  // checked like the other cells; the row order numbers the waypoints
    t.truth.emplace_back(csv.number(i, "true_x"), csv.number(i, "true_y"));
    t.kinect.emplace_back(csv.number(i, "kinect_x"), csv.number(i, "kinect_y"));
    t.imu_kinect.emplace_back(csv.number(i, "imu_kinect_x"), csv.number(i, "imu_kinect_y"));
  }
  if (t.truth.empty()) throw InputError(file, 0, "no rows");
  return t;
}

}  // namespace vinav
