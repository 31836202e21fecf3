// Monte-Carlo study of 2-D EKF-SLAM: seeded runs in parallel (TBB), aggregated errors and consistency.
#include "vinav/estimation/slam2d/montecarlo.h"

#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "vinav/estimation/nees.h"
#include "vinav/sensors/field_check.h"

namespace vinav::slam2d {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double vehicle_nees(const Eigen::Vector3d& e, const Eigen::Matrix3d& P) {
  const Eigen::LLT<Eigen::Matrix3d> llt(P);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  const double nees = e.dot(llt.solve(e));
  return std::isfinite(nees) ? nees : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

bool MonteCarloOptions::IsValid(std::string* error) const {
  const bool points_finite =
      std::all_of(control_points.begin(), control_points.end(), [](const Point2& p) { return p.allFinite(); });
  return FieldCheck(error)
      .integer("runs", runs, 1)
      .rule("trace_run", trace_run < runs, "must be < runs (or -1)")
      .number("window_s", window_s, Bounds::positive())
      .rule("control_points", points_finite, "must be finite")
      .ok();
}

void AssociationCounts::add(const AssociationCounts& o) {
  associated += o.associated;
  wrong += o.wrong;
  added += o.added;
  duplicates += o.duplicates;
  discarded += o.discarded;
}

RunResult run_once(const World& world, const SimOptions& sim_options, const FilterOptions& filter, std::uint64_t seed,
                   const TruePath& path, const std::vector<std::vector<int>>& control_at_step, RunTrace* trace) {
  const auto t0 = std::chrono::steady_clock::now();
  RunResult res;
  Simulator sim(world, sim_options, seed);
  Ekf ekf(filter, sim_options.Q(), sim_options.R(), sim_options.vehicle.wheelbase);
  std::vector<int> slot_origin;
  std::vector<char> id_mapped(world.landmarks.size(), 0);
  int n_control = 0;
  for (const auto& v : control_at_step) n_control += static_cast<int>(v.size());
  res.control_error.assign(n_control, Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
  size_t n_scans = 0;
  for (char s : path.scan) n_scans += s ? 1 : 0;
  res.ex.reserve(n_scans);
  res.ey.reserve(n_scans);
  res.ephi.reserve(n_scans);
  res.nees.reserve(n_scans);
  res.lambda.reserve(n_scans);
  if (trace) {
    *trace = RunTrace{};
    trace->truth.reserve(path.poses.size());
    trace->estimate.reserve(path.poses.size());
    trace->truth.push_back(Pose2::Zero());
    trace->estimate.push_back(ekf.pose());
  }
  SimStep step;
  try {
    while (sim.next(&step)) {
      ekf.predict(step.v_noisy, step.g_noisy, sim_options.vehicle.dt);
      if (step.scan) {
        const ScanReport rep = ekf.process_scan(step.observations);
        for (size_t i = 0; i < rep.outcomes.size(); ++i) {
          const ObservationOutcome& o = rep.outcomes[i];
          const int id = step.observations[i].landmark_id;
          switch (o.kind) {
            case ObservationOutcome::Kind::Associated:
              ++res.association.associated;
              if (slot_origin[o.slot] != id) ++res.association.wrong;
              break;
            case ObservationOutcome::Kind::NewLandmark:
              ++res.association.added;
              if (id_mapped[id]) ++res.association.duplicates;
              id_mapped[id] = 1;
              slot_origin.push_back(id);
              break;
            case ObservationOutcome::Kind::Discarded: ++res.association.discarded; break;
          }
        }
        res.nis_sum += rep.nis;
        res.nis_dof += rep.nis_dof;
        const Pose2 e = ekf.pose() - step.truth;
        const Eigen::Vector3d err(e.x(), e.y(), wrap_angle(e.z()));
        res.ex.push_back(err.x());
        res.ey.push_back(err.y());
        res.ephi.push_back(err.z());
        res.nees.push_back(vehicle_nees(err, ekf.pose_covariance()));
        res.lambda.push_back(rep.lambda);
        if (trace) {
          trace->scan_steps.push_back(step.step);
          trace->pose_cov.push_back(ekf.pose_covariance());
        }
      }
      if (step.step < static_cast<int>(control_at_step.size()))
        for (int c : control_at_step[step.step]) res.control_error[c] = ekf.pose().head<2>() - step.truth.head<2>();
      if (trace) {
        trace->truth.push_back(step.truth);
        trace->estimate.push_back(ekf.pose());
      }
    }
  } catch (const std::exception& e) {
    res.ok = false;
    res.failure = "step " + std::to_string(step.step) + ": " + e.what();
  }
  for (int j = 0; j < ekf.num_landmarks(); ++j) {
    res.landmark_sq_error += (ekf.landmark(j) - world.landmarks[slot_origin[j]]).squaredNorm();
    ++res.landmark_slots;
    if (trace) {
      trace->landmarks.push_back(ekf.landmark(j));
      trace->landmark_cov.push_back(ekf.landmark_covariance(j));
      trace->landmark_origin.push_back(slot_origin[j]);
    }
  }
  res.wall_ms = 1e3 * seconds_since(t0);
  return res;
}

MonteCarloResult run_monte_carlo(const World& world, const SimOptions& sim, const FilterOptions& filter,
                                 const MonteCarloOptions& options, const ProgressFn& progress) {
  std::string error;
  if (!world.IsValid(&error) || !sim.IsValid(&error) || !filter.IsValid(&error) || !options.IsValid(&error))
    throw std::invalid_argument("slam2d::run_monte_carlo: " + error);
  const auto t0 = std::chrono::steady_clock::now();
  const TruePath path = simulate_true_path(world, sim);
  MonteCarloResult out;
  out.runs = options.runs;

  // Control points: the closest true step in each pass.
  const int n_points = static_cast<int>(options.control_points.size());
  std::vector<std::vector<int>> control_at_step(path.poses.size());
  for (int pass = 0; pass < sim.loops; ++pass)
    for (int c = 0; c < n_points; ++c) {
      const ClosestApproach ca = closest_approach(path, options.control_points[c], pass);
      ControlPointResult cp;
      cp.point = c;
      cp.pass = pass;
      cp.position = options.control_points[c];
      cp.step = ca.step;
      cp.distance = ca.distance;
      if (ca.step >= 0) {
        cp.truth = path.poses[ca.step];
        control_at_step[ca.step].push_back(pass * n_points + c);
      }
      out.control_points.push_back(cp);
    }
  for (size_t k = 0; k < path.poses.size(); ++k)
    if (path.scan[k]) {
      out.scan_t.push_back(static_cast<double>(k) * sim.vehicle.dt);
      out.scan_loop.push_back(path.loop[k]);
    }

  out.run_results.resize(options.runs);
  std::mutex progress_mutex;
  int done = 0;
  auto body = [&](int r) {
    RunTrace* trace = r == options.trace_run ? &out.trace : nullptr;
    out.run_results[r] = run_once(world, sim, filter, options.seed + static_cast<std::uint64_t>(r), path,
                                  control_at_step, trace);
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (progress) progress(done, options.runs);
  };
  if (options.parallel)
    tbb::parallel_for(0, options.runs, body);
  else
    for (int r = 0; r < options.runs; ++r) body(r);

  // Aggregate over the runs that finished.
  const size_t n_scans = out.scan_t.size();
  out.rmse_pos.assign(n_scans, 0.0);
  out.rmse_phi.assign(n_scans, 0.0);
  out.nees_mean.assign(n_scans, 0.0);
  out.lambda_mean.assign(n_scans, 0.0);
  std::vector<int> nees_count(n_scans, 0);
  int ok = 0;
  double lm_sq = 0.0, run_ms = 0.0, nis = 0.0;
  long lm_n = 0, nis_dof = 0;
  for (const RunResult& r : out.run_results) {
    run_ms += r.wall_ms;
    if (!r.ok || r.ex.size() != n_scans) {
      ++out.failed_runs;
      continue;
    }
    ++ok;
    for (size_t k = 0; k < n_scans; ++k) {
      out.rmse_pos[k] += r.ex[k] * r.ex[k] + r.ey[k] * r.ey[k];
      out.rmse_phi[k] += r.ephi[k] * r.ephi[k];
      out.lambda_mean[k] += r.lambda[k];
      if (std::isfinite(r.nees[k])) {
        out.nees_mean[k] += r.nees[k];
        ++nees_count[k];
      }
    }
    for (size_t c = 0; c < out.control_points.size(); ++c) {
      const Eigen::Vector2d& e = r.control_error[c];
      if (!e.allFinite()) continue;
      out.control_points[c].mean_error += e;
      out.control_points[c].mean_abs_error += e.cwiseAbs();
      out.control_points[c].rms_error += e.squaredNorm();
    }
    lm_sq += r.landmark_sq_error;
    lm_n += r.landmark_slots;
    nis += r.nis_sum;
    nis_dof += r.nis_dof;
    out.association.add(r.association);
  }
  out.cpu_run_ms_mean = run_ms / options.runs;
  if (ok > 0) {
    double sum_pos = 0.0, sum_phi = 0.0;
    for (size_t k = 0; k < n_scans; ++k) {
      sum_pos += out.rmse_pos[k];
      sum_phi += out.rmse_phi[k];
      out.rmse_pos[k] = std::sqrt(out.rmse_pos[k] / ok);
      out.rmse_phi[k] = std::sqrt(out.rmse_phi[k] / ok);
      out.lambda_mean[k] /= ok;
      out.nees_mean[k] = nees_count[k] > 0 ? out.nees_mean[k] / nees_count[k] : std::numeric_limits<double>::quiet_NaN();
    }
    if (n_scans > 0) {
      out.time_rmse_pos = std::sqrt(sum_pos / (ok * static_cast<double>(n_scans)));
      out.time_rmse_phi = std::sqrt(sum_phi / (ok * static_cast<double>(n_scans)));
      out.final_rmse_pos = out.rmse_pos.back();
      out.final_rmse_phi = out.rmse_phi.back();
    }
    for (ControlPointResult& cp : out.control_points) {
      cp.mean_error /= ok;
      cp.mean_abs_error /= ok;
      cp.rms_error = std::sqrt(cp.rms_error / ok);
    }
    out.landmark_rmse = lm_n > 0 ? std::sqrt(lm_sq / lm_n) : 0.0;
    out.mean_nis_per_dof = nis_dof > 0 ? nis / nis_dof : 0.0;
    const Chi2Band band = chi2_band_of_mean(3, ok);
    out.nees_lower = band.lo;
    out.nees_upper = band.hi;

    // Consistency overall and per pass.
    auto summarise = [&](int pass) {
      ConsistencySummary s;
      int n = 0;
      for (size_t k = 0; k < n_scans; ++k) {
        if (pass >= 0 && out.scan_loop[k] != pass) continue;
        const double v = out.nees_mean[k];
        if (!std::isfinite(v)) continue;
        s.mean_nees += v;
        s.fraction_above += v > out.nees_upper ? 1.0 : 0.0;
        s.fraction_below += v < out.nees_lower ? 1.0 : 0.0;
        ++n;
      }
      if (n > 0) {
        s.mean_nees /= n;
        s.fraction_above /= n;
        s.fraction_below /= n;
      }
      return s;
    };
    out.overall = summarise(-1);
    for (int pass = 0; pass < sim.loops; ++pass) out.per_pass.push_back(summarise(pass));
    // From when on the trailing-window average of the N-run NEES stays above the upper bound to the end.
    // (The N-run average at neighbouring scans is strongly correlated, so a single excursion says little.)
    size_t begin = 0;
    double sum = 0.0;
    int count = 0;
    double from = -1.0;
    for (size_t k = 0; k < n_scans; ++k) {
      if (std::isfinite(out.nees_mean[k])) {
        sum += out.nees_mean[k];
        ++count;
      }
      while (out.scan_t[k] - out.scan_t[begin] > options.window_s) {
        if (std::isfinite(out.nees_mean[begin])) {
          sum -= out.nees_mean[begin];
          --count;
        }
        ++begin;
      }
      const bool above = count > 0 && sum / count > out.nees_upper;
      if (!above)
        from = -1.0;
      else if (from < 0.0)
        from = out.scan_t[k];
    }
    out.inconsistent_from_s = from;
  }
  if (options.trace_run >= 0 && !out.run_results[options.trace_run].ok) out.trace = RunTrace{};
  out.wall_s = seconds_since(t0);
  return out;
}

}  // namespace vinav::slam2d
