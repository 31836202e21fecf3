// The graph smoothers of `vinav run --smoother` (see graph_run.h).
#include "vinav/eval/run/graph_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/estimation/graph/sliding_window.h"
#include "vinav/eval/run/state_covariance_csv.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

namespace {

// JSON has no NaN: a σ Ceres could not compute is null.
nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

nlohmann::json counts_json(const GraphCounts& c) {
  return {{"keyframes", c.keyframes}, {"absolute", c.absolute}, {"relative", c.relative},
          {"skipped_status", c.skipped_status}, {"skipped_outside", c.skipped_outside}};
}

}  // namespace

nlohmann::json run_graph_smoothers(const GraphRunOptions& o, const FusionOptions& filter,
                                   const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                                   const NavState& x0, const Mat15& P0, const std::vector<NavState>& filter_states,
                                   const std::vector<double>& filter_weights, const std::filesystem::path& out_dir,
                                   const std::function<void(const std::string&)>& say) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  GraphOptions g = graph_options_for(filter);
  g.estimate_td = o.estimate_td;
  g.td_sigma_s = o.td_sigma_s;
  if (o.huber_probability >= 0) g.huber_probability = o.huber_probability;
  g.keyframe_covariances = true;  // batch_covariance.csv: the filter's NEES against the batch (vinav compare)
  if (!g.IsValid(&why)) throw std::invalid_argument("graph smoother: " + why);
  nlohmann::json j = {{"sparse_backend", sparse_backend().empty() ? "none" : sparse_backend()},
                      {"huber_probability", g.huber_probability}};
  if (g.estimate_td)
    j["time_offset"] = {{"td0_s", g.coupling.td_s}, {"prior_sigma_s", g.td_sigma_s}, {"bound_s", g.td_bound_s}};
  const std::string frame = "body (IMU) B in world W";
  if (o.batch()) {
    say("graph: batch over the whole run ...");
    const BatchOutput b = run_batch(imu, measurements, g, x0, P0, &filter_states);
    if (!b.ok) throw std::runtime_error("batch smoother not solved: " + b.report.message);
    write_tum_trajectory(out_dir / "batch.tum", b.body, frame,
                         "vinav Ceres full batch (IMU preintegration, " + b.report.linear_solver + "), IMU rate");
    if (!b.covariances.empty()) {
      std::vector<StateWithCovariance> rows;
      for (size_t k = 0; k < b.keyframes.size(); ++k) rows.push_back({b.keyframes[k], b.covariances[k]});
      write_state_covariance_csv(out_dir / "batch_covariance.csv", rows,
                                 {"vinav Ceres full batch: solution and marginal covariance at each keyframe",
                                  "covariance: inverse Gauss-Newton information at the solution, vinav error state"});
    } else {
      say("graph: no batch_covariance.csv: " + b.covariance_message);
    }
    j["batch"] = {{"counts", counts_json(b.counts)},
                  {"keyframe_covariances", b.covariances.empty() ? nlohmann::json(b.covariance_message)
                                                                 : nlohmann::json("batch_covariance.csv")}, {"linear_solver", b.report.linear_solver},
                  {"iterations", b.report.iterations}, {"initial_cost", b.report.initial_cost},
                  {"final_cost", b.report.final_cost}, {"solve_s", b.report.seconds},
                  {"message", b.report.message}};
    if (g.estimate_td) {
      j["batch"]["td_s"] = b.report.td_s;
      j["batch"]["td_sigma_s"] = finite_or_null(b.report.td_sigma_s);
      say(fmt::format("graph: batch td = {:.2f} ms ± {:.2f} ms (from {:.2f} ms)", 1e3 * b.report.td_s,
                      1e3 * b.report.td_sigma_s, 1e3 * g.coupling.td_s));
    }
    say(fmt::format("graph: batch {} keyframes, {} iterations, cost {:.4g} -> {:.4g}, {:.2f} s ({})",
                    b.counts.keyframes, b.report.iterations, b.report.initial_cost, b.report.final_cost,
                    b.report.seconds, b.report.linear_solver));
    const bool reweighted = std::any_of(filter_weights.begin(), filter_weights.end(), [](double w) { return w < 1; });
    if (!b.covariances.empty() && filter_weights.size() == measurements.size() &&
        (reweighted || g.huber_probability > 0)) {
      GraphOptions same = g;
      same.huber_probability = 0;
      const BatchOutput s = run_batch(imu, measurements, same, x0, P0, &filter_states, &filter_weights);
      if (s.ok && !s.covariances.empty()) {
        std::vector<StateWithCovariance> rows;
        for (size_t k = 0; k < s.keyframes.size(); ++k) rows.push_back({s.keyframes[k], s.covariances[k]});
        write_state_covariance_csv(out_dir / "batch_filter_data_covariance.csv", rows,
                                   {"vinav Ceres full batch over the filter's data (its Huber weights, its rejections "
                                    "left out, no robust loss of its own): solution and marginal covariance at each "
                                    "keyframe, for the filter's NEES against the batch"});
        j["batch_filter_data"] = {{"weighted_out", s.counts.weighted_out}, {"iterations", s.report.iterations},
                                  {"final_cost", s.report.final_cost}, {"solve_s", s.report.seconds}};
      }
    }
  }
  if (o.window()) {
    WindowOptions w;
    w.size = o.window_size;
    say(fmt::format("graph: sliding window of {} keyframes ...", w.size));
    const WindowOutput r = run_window(imu, measurements, g, w, x0, P0);
    if (!r.ok) throw std::runtime_error("sliding window failed: " + r.message);
    write_tum_trajectory(out_dir / "window.tum", r.body, frame,
                         fmt::format("vinav Ceres sliding window (N = {}), newest state (causal), IMU rate", w.size));
    write_tum_trajectory(out_dir / "window_lag.tum", r.body_lag, frame,
                         fmt::format("vinav Ceres sliding window (N = {}), fixed lag of {} keyframes, IMU rate",
                                     w.size, w.size - 1));
    double total = 0;
    for (double s : r.solve_seconds) total += s;
    j["window"] = {{"size", w.size}, {"counts", counts_json(r.counts)}, {"solve_s_total", total},
                   {"solve_ms_mean", r.solve_seconds.empty() ? 0.0 : 1e3 * total / r.solve_seconds.size()}};
    if (g.estimate_td && !r.td_s.empty()) {
      j["window"]["td_s"] = r.td_s.back();
      j["window"]["td_sigma_s"] = finite_or_null(r.td_sigma_s);
      say(fmt::format("graph: window td = {:.2f} ms ± {:.2f} ms at the end (from {:.2f} ms)", 1e3 * r.td_s.back(),
                      1e3 * r.td_sigma_s, 1e3 * g.coupling.td_s));
    }
    say(fmt::format("graph: window {} keyframes, {:.1f} ms per update", r.counts.keyframes,
                    r.solve_seconds.empty() ? 0.0 : 1e3 * total / r.solve_seconds.size()));
  }
  return j;
}

}  // namespace vinav
