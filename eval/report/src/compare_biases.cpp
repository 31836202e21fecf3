// Bias errors against reference biases (see compare_biases.h).
#include "vinav/eval/report/compare_biases.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "vinav/eval/run/state_covariance_csv.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/imu_csv.h"
#include "vinav/sensors/state_csv.h"

namespace vinav {
namespace {

// Fields of the first line that is not a comment (state CSV: 17, bias table: 7).
int first_row_fields(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open the bias reference");
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#' && line.find_first_not_of(" \t\r") != std::string::npos)
      return static_cast<int>(std::count(line.begin(), line.end(), ',')) + 1;
  throw InputError(path, 0, "the bias reference holds no row");
}

// The reference at t, linear between its neighbours; false outside its span.
bool reference_at(const BiasReference& r, Timestamp t, Eigen::Vector3d* bg, Eigen::Vector3d* ba) {
  if (r.t.empty() || t < r.t.front() || t > r.t.back()) return false;
  const size_t j = std::lower_bound(r.t.begin(), r.t.end(), t) - r.t.begin();
  if (r.t[j] == t) {
    *bg = r.bg[j];
    *ba = r.ba[j];
    return true;
  }
  const double w = static_cast<double>(t - r.t[j - 1]) / static_cast<double>(r.t[j] - r.t[j - 1]);
  *bg = (1 - w) * r.bg[j - 1] + w * r.bg[j];
  *ba = (1 - w) * r.ba[j - 1] + w * r.ba[j];
  return true;
}

}  // namespace

BiasReference read_bias_reference(const std::filesystem::path& path) {
  BiasReference r;
  r.name = path.string();
  if (first_row_fields(path) == 17) {
    for (const StateRecord& s : read_state_csv(path)) {
      r.t.push_back(s.t);
      r.bg.push_back(s.bg);
      r.ba.push_back(s.ba);
    }
  } else {
    for (const ImuSample& s : read_imu_csv(path).samples) {
      r.t.push_back(s.t);
      r.bg.push_back(s.gyro);
      r.ba.push_back(s.accel);
    }
  }
  if (r.t.size() < 2) throw InputError(path, 0, "the bias reference holds fewer than two rows");
  return r;
}

std::vector<BiasComparison> compare_biases(const std::filesystem::path& run, const BiasReference& reference) {
  std::vector<BiasComparison> out;
  const std::pair<const char*, const char*> tables[] = {{"filter_covariance.csv", "filter (posterior at its epochs)"},
                                                         {"batch_covariance.csv", "batch (keyframes)"}};
  for (const auto& [file, estimator] : tables) {
    if (!std::filesystem::exists(run / file)) continue;
    BiasComparison c;
    c.source = file;
    c.estimator = estimator;
    double sg = 0, sa = 0;
    Eigen::Vector3d ag = Eigen::Vector3d::Zero(), aa = Eigen::Vector3d::Zero();
    for (const StateWithCovariance& s : read_state_covariance_csv(run / file)) {
      Eigen::Vector3d bg, ba;
      if (!reference_at(reference, s.x.t, &bg, &ba)) continue;
      const Eigen::Vector3d eg = s.x.bg - bg, ea = s.x.ba - ba;
      sg += eg.squaredNorm();
      sa += ea.squaredNorm();
      ag += eg.cwiseAbs2();
      aa += ea.cwiseAbs2();
      ++c.epochs;
    }
    if (c.epochs > 0) {
      c.gyro_rmse = std::sqrt(sg / c.epochs);
      c.accel_rmse = std::sqrt(sa / c.epochs);
      c.gyro_axis_rmse = (ag / c.epochs).cwiseSqrt();
      c.accel_axis_rmse = (aa / c.epochs).cwiseSqrt();
    }
    out.push_back(c);
  }
  return out;
}

}  // namespace vinav
