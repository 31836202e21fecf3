// Run-folder comparison tables (see compare.h).
#include "vinav/eval/report/compare.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "vinav/eval/report/compare_plot.h"
#include "vinav/sensors/enum_names.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/state_csv.h"
#include "vinav/sensors/time.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

bool CompareOptions::IsValid(std::string* error) const {
  return FieldCheck(error)  // spelt as `vinav compare`'s arguments
      .rule("RUN_DIR", !runs.empty(), "compare needs at least one run folder")
      .number("--delta", rpe_delta_s, Bounds::positive(), "s")
      .number("--max-dt", max_difference_s, Bounds::positive(), "s")
      .ok();
}

namespace {
constexpr EnumName<CompareOptions::Clock> kClockNames[] = {{CompareOptions::Clock::Auto, "auto"},
                                                          {CompareOptions::Clock::Camera, "camera"},
                                                          {CompareOptions::Clock::Imu, "imu"}};
}  // namespace

bool parse_reference_clock(const std::string& text, CompareOptions::Clock* clock) {
  return parse_enum_name(kClockNames, text, clock);
}

const std::vector<std::string>& run_trajectory_files() {
  static const std::vector<std::string> files = {"vo.tum",     "fused_frames.tum", "fused.tum",     "smoothed.tum",
                                                 "window.tum", "window_lag.tum",   "batch.tum"};
  return files;
}

namespace {

using Reference = TruthReference;

Reference read_reference(const std::filesystem::path& path) {
  Reference r;
  r.name = path.string();
  if (path.extension() == ".csv") {
    r.state_csv = true;
    for (const StateRecord& s : read_state_csv(path)) r.poses.push_back({s.t, s.q, s.p});
  } else {
    TumReadOptions o;
    o.tum_tool_semantics = true;
    TumTrajectory t = read_tum_trajectory(path, o);
    r.frame = t.frame;
    r.poses = std::move(t.poses);
  }
  if (r.poses.size() < 2) throw InputError(path, 0, "the reference holds fewer than two poses");
  return r;
}

// A run folder's summary.json, or null when it has none.
nlohmann::json read_summary(const std::filesystem::path& run) {
  const auto summary = run / "summary.json";
  if (!std::filesystem::exists(summary)) return {};
  std::ifstream in(summary);
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw InputError(summary, 0, std::string("not JSON: ") + e.what());
  }
}

// The groundtruth a run folder's summary.json names as an input, or empty.
std::filesystem::path folder_groundtruth(const std::filesystem::path& run) {
  const nlohmann::json j = read_summary(run);
  if (!j.is_object() || !j.contains("inputs")) return {};
  for (const auto& i : j["inputs"])
    if (i.value("role", "") == "groundtruth.txt") return i.value("path", "");
  return {};
}

TrajectoryComparison compare_one(const std::filesystem::path& file, const Reference& ref, const CompareOptions& o) {
  TrajectoryComparison c;
  c.file = file.filename().string();
  TumReadOptions ro;
  ro.tum_tool_semantics = true;
  const TumTrajectory est = read_tum_trajectory(file, ro);
  c.frame = est.frame;
  c.poses = static_cast<int>(est.poses.size());
  if (!est.poses.empty()) c.first_ns = est.poses.front().t;
  try {
    const AteResult ate = compute_ate(ref.poses, est.poses, o.align, o.max_difference_s);
    c.pairs = ate.pairs();
    c.ate_rmse = ate.trans.rmse;
    c.ate_max = ate.trans.max;
    for (const StampedPose& p : apply_alignment(ate.alignment, est.poses)) c.aligned_xy.emplace_back(p.p.x(), p.p.y());
    for (size_t k = 0; k < ate.matches.size(); ++k)
      c.error.emplace_back(ref.poses[ate.matches[k].first].t * 1e-9, ate.errors[k]);  // absolute s; shifted later
    const RpeResult rpe = compute_rpe(ref.poses, est.poses, o.rpe_delta_s, DeltaUnit::Seconds);
    c.rpe_pairs = rpe.pairs();
    c.rpe_trans_rmse = rpe.trans.rmse;
    c.rpe_rot_rmse_deg = rpe.rot_deg.rmse;
  } catch (const std::invalid_argument& e) {
    c.note = e.what();
  }
  return c;
}

// The NEES of the estimators against the reference (empty when the reference is the folder's batch).
std::string truth_nees_markdown(const RunComparison& r) {
  const TruthNees& n = r.truth_nees;
  if (n.estimators.empty() && n.note.empty()) return "";
  if (!n.available) return "NEES against the reference: not computed (" + n.note + ").\n\n";
  const NeesBlock& b0 = n.estimators.front().blocks[0];
  const NeesBlock& b1 = n.estimators.front().blocks[1];
  std::string md = fmt::format(
      "### NEES against the reference\n\nalignment: {}. At every row of each covariance table: e = x_ref ⊟ x_est "
      "(vinav error state, R = R_ref·Exp(φ)), the reference interpolated to the row's stamp, against the estimator's "
      "own covariance. Per-epoch 95 % bands: χ²(6) [{:.2f}, {:.2f}], χ²(3) [{:.2f}, {:.2f}]; the mean's band treats "
      "the epochs as independent.\n\n",
      n.gauge_text, b0.lo, b0.hi, b1.lo, b1.hi);
  md += "| estimator | table | epochs | pose NEES (6-D) mean | 95 % band of the mean | inside | position (3-D) mean | "
        "inside | attitude (3-D) mean | inside |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const EstimatorTruthNees& e : n.estimators) {
    const NeesBlock &p = e.blocks[0], &x = e.blocks[1], &a = e.blocks[2];
    if (p.used == 0) {
      md += fmt::format("| {} | {} | 0 of {} | – | – | – | – | – | – | – |\n", e.estimator, e.table, e.rows);
      continue;
    }
    md += fmt::format("| {} | {} | {} of {} | {:.2f} | [{:.2f}, {:.2f}] | {:.0f} % | {:.2f} | {:.0f} % | {:.2f} | "
                      "{:.0f} % |\n",
                      e.estimator, e.table, p.used, e.rows, p.mean, p.mean_lo, p.mean_hi, 100 * p.inside, x.mean,
                      100 * x.inside, a.mean, 100 * a.inside);
  }
  std::string left;
  if (!n.gauge_table.empty())
    left += fmt::format("Gauge from the first pose of {}: yaw {:.3f}°, shift ({:.4f}, {:.4f}, {:.4f}) m. ", n.gauge_table,
                        n.gauge_yaw_shift[0] * 180.0 / M_PI, n.gauge_yaw_shift[1], n.gauge_yaw_shift[2],
                        n.gauge_yaw_shift[3]);
  for (const EstimatorTruthNees& e : n.estimators) {
    if (e.gauge_rows > 0) left += fmt::format("{}: {} row(s) at the start left out. ", e.table, e.gauge_rows);
    if (e.outside > 0) left += fmt::format("{}: {} rows without a reference pose at their stamp. ", e.table, e.outside);
  }
  if (!left.empty()) md += "\n" + left.substr(0, left.size() - 1) + "\n";
  return md + "\n";
}

// The bias errors of the estimates that carry biases (empty without reference biases or bias tables).
std::string bias_markdown(const RunComparison& r) {
  if (r.bias_reference.empty()) return "";
  if (r.biases.empty())
    return "bias errors: the folder has no filter_covariance.csv or batch_covariance.csv (`vinav run --smoother "
           "batch` writes them)\n\n";
  std::string md = fmt::format(
      "bias errors against {} (interpolated linearly to each estimate's stamp; RMS of the error norm, then per "
      "axis x / y / z):\n\n| estimate | epochs | gyro bias RMSE (mrad/s) | per axis | accel bias RMSE (m/s²) | per axis "
      "|\n|---|---|---|---|---|---|\n",
      r.bias_reference);
  for (const BiasComparison& b : r.biases) {
    if (b.epochs == 0) {
      md += fmt::format("| {} | 0 | – (no epoch inside the reference's span) | – | – | – |\n", b.estimator);
      continue;
    }
    const Eigen::Vector3d g = 1e3 * b.gyro_axis_rmse;
    md += fmt::format("| {} | {} | {:.3f} | {:.3f} / {:.3f} / {:.3f} | {:.4f} | {:.4f} / {:.4f} / {:.4f} |\n",
                      b.estimator, b.epochs, 1e3 * b.gyro_rmse, g.x(), g.y(), g.z(), b.accel_rmse,
                      b.accel_axis_rmse.x(), b.accel_axis_rmse.y(), b.accel_axis_rmse.z());
  }
  return md + "\n";
}

// The informed-subspace NEES table (compare_filter.h SubspaceNees): every epoch, each in the directions P_f − P_s
// informs, and the directions dropped named.
std::string subspace_markdown(const FilterNees& n) {
  if (n.subspace.empty()) return "";
  std::string md = fmt::format(
      "informed-subspace NEES over all {} epochs: at each, only the directions of the block (eigenvectors of "
      "P_f^-½ (P_f − P_s) P_f^-½) where P_f − P_s holds at least {:.0f} % of the filter's variance, the NEES there "
      "χ²(d) for the d directions kept (chosen from the covariances alone, never from the error); pooled as "
      "Σ NEES / Σ d against χ²(Σ d) / Σ d. The directions dropped are counted by the error-state component that "
      "dominates each (in units of the filter's σ).\n\n"
      "| block | dof | epochs | directions kept (mean of dof) | NEES per direction | 95 % band | epochs inside "
      "their χ²(d) band | directions dropped |\n|---|---|---|---|---|---|---|---|\n",
      n.matched, 100 * n.min_fraction);
  for (const SubspaceNees& s : n.subspace) {
    std::string dropped;
    for (const auto& [name, count] : s.dropped) dropped += fmt::format("{}{} {}", dropped.empty() ? "" : ", ", name, count);
    if (dropped.empty()) dropped = "none";
    if (s.epochs == 0) {
      md += fmt::format("| {} | {} | 0 | – | – | – | – | {} |\n", s.name, s.dof, dropped);
      continue;
    }
    md += fmt::format("| {} | {} | {} | {:.2f} | {:.2f} | [{:.2f}, {:.2f}] | {:.0f} % | {} |\n", s.name, s.dof,
                      s.epochs, static_cast<double>(s.dof_kept) / s.epochs, s.per_dof, s.per_dof_lo, s.per_dof_hi,
                      100 * s.inside, dropped);
  }
  return md + "\n";
}

// The filter against the smoothers: the difference table and the NEES table (empty without a smoother).
std::string filter_markdown(const RunComparison& r) {
  std::string md;
  if (!r.differences.empty()) {
    md += "### the filter against the smoothers\n\nfused.tum minus each smoother at the IMU-rate stamps both have:\n\n";
    md += "| smoother | samples | position diff RMSE (m) | max (m) | attitude diff RMSE (deg) | max (deg) |\n";
    md += "|---|---|---|---|---|---|\n";
    for (const FilterDifference& d : r.differences)
      md += fmt::format("| {} | {} | {:.4f} | {:.4f} | {:.3f} | {:.3f} |\n", d.smoother, d.samples, d.pos_rmse,
                        d.pos_max, d.att_rmse_deg, d.att_max_deg);
    md += "\n";
  }
  const FilterNees& n = r.nees;
  if (n.available) {
    md += fmt::format(
        "filter NEES against the batch at the {} epochs both tables hold ({} used), e = x_f ⊟ x_batch, covariance "
        "P_f − P_batch (filter_covariance.csv, {}: the smoother's correction is uncorrelated with "
        "its own error, so cov(x_f − x_s) = P_f − P_s, for the same model and data). The mean's band treats the epochs "
        "as independent. A mean far above it says the filter is over-confident where the batch is not, amplified "
        "(P_f − P_s is a small part of P_f).\n\n",
        n.matched, n.used, n.batch_table);
    if (n.batch_table != "batch_covariance.csv")
      md += n.batch_table + " is the batch over the filter's own data (its Huber weights, its rejected epochs left "
                            "out, no robust loss of its own), as P_f − P_s assumes; batch.tum keeps the batch's own "
                            "robust loss.\n\n";
    if (!n.note.empty()) md += n.note + ".\n\n";
    if (!n.data_note.empty()) md += n.data_note + ".\n\n";
    md += "| block | dof | epochs | mean NEES | 95 % band of the mean | epochs inside the 95 % band | per-epoch band |\n";
    md += "|---|---|---|---|---|---|---|\n";
    for (const NeesBlock& b : n.blocks) {
      if (b.used == 0) {
        md += fmt::format("| {} | {} | 0 | – | – | – | [{:.2f}, {:.2f}] |\n", b.name, b.dof, b.lo, b.hi);
        continue;
      }
      md += fmt::format("| {} | {} | {} | {:.2f} | [{:.2f}, {:.2f}] | {:.0f} % | [{:.2f}, {:.2f}] |\n", b.name,
                        b.dof, b.used, b.mean, b.mean_lo, b.mean_hi, 100 * b.inside, b.lo, b.hi);
    }
    md += "\n";
    md += subspace_markdown(n);
  } else if (!r.differences.empty() && !n.note.empty()) {
    md += "filter NEES against the batch: not computed (" + n.note + ").\n\n";
  }
  return md;
}

}  // namespace

std::vector<RunComparison> compare_runs(const CompareOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  std::optional<Reference> given;
  if (!o.gt.empty()) given = read_reference(o.gt);
  BiasReference biases;
  if (!o.gt_biases.empty())
    biases = read_bias_reference(o.gt_biases);
  else if (!o.gt.empty() && o.gt.extension() == ".csv")
    biases = read_bias_reference(o.gt);
  std::vector<RunComparison> out;
  for (const auto& run : o.runs) {
    if (!std::filesystem::is_directory(run)) throw InputError(run, 0, "not a run folder");
    std::vector<std::filesystem::path> files;
    for (const std::string& f : run_trajectory_files())
      if (std::filesystem::exists(run / f)) files.push_back(run / f);
    if (files.empty()) throw InputError(run, 0, "no trajectory (vo.tum, fused.tum, batch.tum, ...) in this folder");
    RunComparison rc;
    rc.run = run;
    Reference ref;
    bool reference_is_batch = false;
    if (given) {
      ref = *given;
    } else if (const auto gt = folder_groundtruth(run); !gt.empty()) {
      ref = read_reference(gt);
    } else if (std::filesystem::exists(run / "batch.tum")) {
      ref = read_reference(run / "batch.tum");
      ref.name = "batch.tum of this folder (no groundtruth: differences to the batch solution)";
      reference_is_batch = true;
    } else {
      throw InputError(run, 0, "no groundtruth (give --gt) and no batch.tum to compare against");
    }
    rc.reference = ref.name;
    // The reference on each clock of the run (t_imu = t_cam + td): the camera-clock files against ref_cam, the
    // IMU-clock files and the covariance tables against ref_imu. A batch.tum reference is on the IMU clock.
    const nlohmann::json summary = read_summary(run);
    if (summary.is_object() && summary.contains("fusion") && summary["fusion"].contains("td_s"))
      rc.td_s = summary["fusion"]["td_s"].get<double>();
    const bool ref_on_imu = reference_is_batch || o.gt_clock == CompareOptions::Clock::Imu ||
                            (o.gt_clock == CompareOptions::Clock::Auto && ref.state_csv);
    const Timestamp td_ns = static_cast<Timestamp>(std::llround(rc.td_s * 1e9));
    auto shifted = [&](Timestamp dt) {
      Reference r = ref;
      for (StampedPose& p : r.poses) p.t += dt;
      return r;
    };
    const Reference ref_cam = ref_on_imu ? shifted(-td_ns) : ref, ref_imu = ref_on_imu ? ref : shifted(td_ns);
    if (td_ns != 0)
      rc.clock_note = fmt::format("the reference is on the {} clock; td = {} s (summary.json): vo.tum and "
                                  "fused_frames.tum (camera clock) and the IMU-clock trajectories and covariance "
                                  "tables are each compared with it moved onto their clock",
                                  ref_on_imu ? "IMU" : "camera", rc.td_s);
    for (const auto& f : files) {
      if (reference_is_batch && f.filename() == "batch.tum") continue;
      const bool camera_clock = f.filename() == "vo.tum" || f.filename() == "fused_frames.tum";
      rc.rows.push_back(compare_one(f, camera_clock ? ref_cam : ref_imu, o));
    }
    rc.t0_ns = std::numeric_limits<std::int64_t>::max();
    Timestamp t1 = std::numeric_limits<Timestamp>::min();
    for (const TrajectoryComparison& c : rc.rows) rc.t0_ns = std::min(rc.t0_ns, c.first_ns);
    if (rc.rows.empty()) rc.t0_ns = ref.poses.front().t;
    for (TrajectoryComparison& c : rc.rows)
      for (Eigen::Vector2d& e : c.error) e.x() -= rc.t0_ns * 1e-9, t1 = std::max(t1, rc.t0_ns + from_seconds(e.x()));
    for (const StampedPose& p : ref.poses)
      if (p.t >= rc.t0_ns && p.t <= t1) rc.reference_xy.emplace_back(p.p.x(), p.p.y());
    if (!reference_is_batch) rc.truth_nees = nees_against_truth(run, ref_imu, o.nees_gauge, summary, rc.t0_ns);
    rc.differences = filter_differences(run, rc.t0_ns);
    rc.nees = filter_nees_against_batch(run, rc.t0_ns);
    if (rc.nees.available && rc.nees.batch_table == "batch_covariance.csv" && summary.is_object())
      rc.nees.data_note = robust_data_note(summary);
    if (!biases.empty()) {
      rc.bias_reference = biases.name;
      rc.biases = compare_biases(run, biases);
    }
    if (!o.plot_dir.empty())
      rc.plots = write_compare_plots(rc, o.plot_dir, fmt::format("{}_{}", o.plot_prefix, out.size() + 1));
    out.push_back(std::move(rc));
  }
  return out;
}

std::string compare_markdown(const std::vector<RunComparison>& runs, const CompareOptions& o) {
  std::string md = "# vinav compare\n\n";
  md += fmt::format("ATE: association {} s, alignment {}; RPE: delta {} s (evaluate_rpe.py --fixed_delta).\n\n",
                    o.max_difference_s, to_string(o.align), o.rpe_delta_s);
  for (const RunComparison& r : runs) {
    md += fmt::format("## {}\n\nreference: {}\n\n", r.run.string(), r.reference);
    if (!r.clock_note.empty()) md += "Clocks: " + r.clock_note + ".\n\n";
    md += "| trajectory | frame | poses | pairs | ATE RMSE (m) | ATE max (m) | RPE trans RMSE (m) | RPE rot RMSE (deg) |\n";
    md += "|---|---|---|---|---|---|---|---|\n";
    for (const TrajectoryComparison& c : r.rows) {
      if (!c.note.empty()) {
        md += fmt::format("| {} | {} | {} | – | – | – | – | – ({}) |\n", c.file, c.frame, c.poses, c.note);
        continue;
      }
      md += fmt::format("| {} | {} | {} | {} | {:.4f} | {:.4f} | {:.4f} | {:.3f} |\n", c.file, c.frame, c.poses,
                        c.pairs, c.ate_rmse, c.ate_max, c.rpe_trans_rmse, c.rpe_rot_rmse_deg);
    }
    md += "\n";
    md += truth_nees_markdown(r);
    md += bias_markdown(r);
    md += filter_markdown(r);
    for (const std::string& png : r.plots) md += fmt::format("![{}]({})\n", png, png);
    if (!r.plots.empty()) md += "\n";
  }
  if (runs.size() > 1) {
    // The study table: one row per run, one ATE RMSE column per trajectory any run has.
    std::vector<std::string> cols;
    for (const std::string& f : run_trajectory_files())
      for (const RunComparison& r : runs)
        for (const TrajectoryComparison& c : r.rows)
          if (c.file == f && std::find(cols.begin(), cols.end(), f) == cols.end()) cols.push_back(f);
    const bool nees = std::any_of(runs.begin(), runs.end(), [](const RunComparison& r) { return r.nees.available; });
    const bool truth =
        std::any_of(runs.begin(), runs.end(), [](const RunComparison& r) { return r.truth_nees.available; });
    // One bias column per estimate with biases that any run has (gyro mrad/s / accel m/s²).
    std::vector<std::string> bias_cols;
    for (const RunComparison& r : runs)
      for (const BiasComparison& b : r.biases)
        if (std::find(bias_cols.begin(), bias_cols.end(), b.estimator) == bias_cols.end())
          bias_cols.push_back(b.estimator);
    md += "## study: ATE RMSE (m) per run\n\n| run |";
    for (const auto& c : cols) md += " " + c + " |";
    if (nees) md += " filter − batch position RMSE (m) | filter pose NEES vs batch: mean (% inside) |";
    if (truth) md += " filter pose NEES vs reference: mean (% inside) | batch pose NEES vs reference |";
    for (const auto& c : bias_cols) md += " " + c + ": bias RMSE gyro (mrad/s) / accel (m/s²) |";
    md += "\n|---|";
    for (size_t i = 0; i < cols.size() + (nees ? 2 : 0) + (truth ? 2 : 0) + bias_cols.size(); ++i) md += "---|";
    md += "\n";
    for (const RunComparison& r : runs) {
      md += "| " + r.run.string() + " |";
      for (const auto& col : cols) {
        std::string cell = " – |";
        for (const TrajectoryComparison& c : r.rows)
          if (c.file == col && c.note.empty()) cell = fmt::format(" {:.4f} |", c.ate_rmse);
        md += cell;
      }
      if (nees) {
        const auto d = std::find_if(r.differences.begin(), r.differences.end(),
                                    [](const FilterDifference& x) { return x.smoother == "batch.tum"; });
        md += d == r.differences.end() ? " – |" : fmt::format(" {:.4f} |", d->pos_rmse);
        md += r.nees.available && r.nees.blocks[0].used > 0
                  ? fmt::format(" {:.2f} ({:.0f} %) |", r.nees.blocks[0].mean, 100 * r.nees.blocks[0].inside)
                  : std::string(" – |");
      }
      if (truth)
        for (const char* table : {"filter_covariance.csv", "batch_covariance.csv"}) {
          std::string cell = " – |";
          for (const EstimatorTruthNees& e : r.truth_nees.estimators)
            if (e.table == table && e.blocks[0].used > 0)
              cell = fmt::format(" {:.2f} ({:.0f} %) |", e.blocks[0].mean, 100 * e.blocks[0].inside);
          md += cell;
        }
      for (const auto& col : bias_cols) {
        std::string cell = " – |";
        for (const BiasComparison& b : r.biases)
          if (b.estimator == col && b.epochs > 0)
            cell = fmt::format(" {:.3f} / {:.4f} |", 1e3 * b.gyro_rmse, b.accel_rmse);
        md += cell;
      }
      md += "\n";
    }
  }
  return md;
}

}  // namespace vinav
