// The experiment report: report.md (the paper's Tables 1-10 beside ours), tables/*.csv, summary.json, figures.
#include "vinav/eval/report/experiment_report.h"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "experiment_figures.h"
#include "experiment_tables.h"
#include "vinav/eval/report/control_points.h"
#include "vinav/eval/report/experiment_paper.h"
#include "vinav/eval/report/experiment_runs.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/csv_table.h"

namespace vinav {

using namespace report;

namespace {

std::string xy(double x, double y, int prec = 2) { return fmt::format("({:.{}f}, {:.{}f})", x, prec, y, prec); }
std::string xy(const Eigen::Vector2d& v, int prec = 2) { return xy(v.x(), v.y(), prec); }

const char* kTableNumbers[3][2] = {{"5", "6"}, {"7", "8"}, {"9", "10"}};

int scenario_index(const std::string& s) { return s == "line" ? 0 : s == "ellipse" ? 1 : 2; }

// Mean over seeds of the estimate at each control point of one estimator.
std::vector<std::optional<Eigen::Vector2d>> mean_estimates(const std::vector<const nlohmann::json*>& results,
                                                           const std::string& frontend, const std::string& name,
                                                           size_t rows) {
  std::vector<Eigen::Vector2d> sum(rows, Eigen::Vector2d::Zero());
  std::vector<int> n(rows, 0);
  for (const nlohmann::json* r : results) {
    const nlohmann::json* e = estimator_result(*r, frontend, name);
    if (!e || !e->contains("control")) continue;
    const nlohmann::json& c = (*e)["control"];
    for (size_t i = 0; i < rows && i < c.size(); ++i)
      if (c[i]["has_estimate"].get<bool>()) {
        sum[i] += Eigen::Vector2d(c[i]["estimate"][0].get<double>(), c[i]["estimate"][1].get<double>());
        ++n[i];
      }
  }
  std::vector<std::optional<Eigen::Vector2d>> out(rows);
  for (size_t i = 0; i < rows; ++i)
    if (n[i] > 0) out[i] = sum[i] / n[i];
  return out;
}

std::string opt_xy(const std::optional<Eigen::Vector2d>& v) { return v ? xy(*v) : "–"; }

// Failed frames of a front end over the seeds, "3 / 75" (mean failed / frames).
std::string failed_frames(const std::vector<const nlohmann::json*>& results, const std::string& frontend) {
  std::vector<double> failed, frames;
  for (const nlohmann::json* r : results) {
    if (!r->contains("frontends") || !(*r)["frontends"].contains(frontend)) continue;
    failed.push_back((*r)["frontends"][frontend]["vo"]["failed"].get<double>());
    frames.push_back((*r)["frontends"][frontend]["vo"]["frames"].get<double>());
  }
  if (failed.empty()) return "–";
  return fmt::format("{} / {:.0f}", format_mean_sd(mean_sd(failed), 1), mean_sd(frames).mean);
}

void averages_table(std::ostringstream& md, const MergedOutcomes& m, const std::string& scenario,
                    const std::string& frontend, const PaperControlPointTable& paper) {
  const auto results = sim_results(m, scenario);
  const PaperStatedAverages stated = paper_stated_averages(scenario);
  const Eigen::Vector2d rk = PaperControlPointTable::mean_abs_error(paper.kinect, paper.truth);
  const Eigen::Vector2d ri = PaperControlPointTable::mean_abs_error(paper.imu_kinect, paper.truth);
  md << "| estimator | paper, stated x / y | paper, from its table x / y | ours x | ours y | ours mean distance | "
        "ATE RMSE | RPE 1 s | NIS mean | λ mean | points without estimate | seeds ok |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const EstimatorSpec& e : experiment_estimators()) {
    std::string stated_s = "", recomputed = "";
    if (e.name == "kinect") {
      stated_s = fmt::format("{:.2f} / {:.2f}", stated.kinect.x(), stated.kinect.y());
      recomputed = fmt::format("{:.4f} / {:.4f}", rk.x(), rk.y());
    } else if (e.name == "afekf_absolute") {
      stated_s = fmt::format("{:.2f} / {:.2f}", stated.imu_kinect.x(), stated.imu_kinect.y());
      recomputed = fmt::format("{:.4f} / {:.4f}", ri.x(), ri.y());
    }
    const MeanSd ok = over_seeds(results, frontend, e.name, "mean_dist_m");
    const MeanSd missing = over_seeds(results, frontend, e.name, "missing");
    md << fmt::format("| {}{} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} |\n", e.label,
                      e.fused && e.coupling == default_coupling_name() ? " (default coupling)" : "", stated_s,
                      recomputed, format_mean_sd(over_seeds(results, frontend, e.name, "mean_abs.0")),
                      format_mean_sd(over_seeds(results, frontend, e.name, "mean_abs.1")), format_mean_sd(ok),
                      format_mean_sd(over_seeds(results, frontend, e.name, "ate_m")),
                      format_mean_sd(over_seeds(results, frontend, e.name, "rpe_m")),
                      e.fused ? format_mean_sd(over_seeds(results, frontend, e.name, "nis_mean"), 2) : "",
                      e.fused ? format_mean_sd(over_seeds(results, frontend, e.name, "lambda_mean"), 2) : "",
                      missing.n ? fmt::format("{:.1f}", missing.mean) : "–", ok.n,
                      results.size());
  }
}

void features_section(std::ostringstream& md, const MergedOutcomes& m, const std::filesystem::path& tables_dir) {
  md << "## Tables 1-2: improved vs classic SIFT on real fr1_xyz pairs\n\n";
  const nlohmann::json* r = job_result(m, "features");
  if (!r) {
    md << "Not in these results (job `features` failed or was not run).\n\n";
    return;
  }
  const CsvTable paper = read_csv_table(tables_dir / "sift_tables_1_2.csv");
  std::string paper_pts, paper_time;
  for (size_t i = 0; i < paper.rows.size(); ++i) {
    if (paper.at(i, "example") != "2") continue;  // example 2 is the TUM RGB-D pair
    const std::string cell = paper.at(i, "sift") + " → " + paper.at(i, "improved_sift") + " (−" +
                             paper.at(i, "optimization_percent") + " %)";
    (paper.at(i, "quantity") == "feature_points" ? paper_pts : paper_time) = cell;
  }
  md << fmt::format("{} pairs k → k+{} spread over the sequence (mean ± sd over pairs; times in ms for both images "
                    "and every stage, on this machine). Paper, Table 2 (its TUM pair): feature points {}, time {} s.\n\n",
                    (*r)["pairs"].size(), (*r)["step"].get<int>(), paper_pts, paper_time);
  md << "| quantity | classic SIFT (cv::SIFT) | paper's improved SIFT (`paper`) | change vs SIFT | vinav default | "
        "change vs SIFT | paper, Table 2 |\n|---|---|---|---|---|---|---|\n";
  auto stat = [&](const std::string& method, const std::string& key, bool sum_images) {
    std::vector<double> v;
    for (const auto& p : (*r)["methods"][method])
      v.push_back(sum_images ? 0.5 * (p["points1"].get<double>() + p["points2"].get<double>()) : p[key].get<double>());
    return mean_sd(v);
  };
  struct Row {
    const char* label;
    const char* key;
    bool points;
    int prec;
    std::string paper;
  };
  const Row rows[] = {{"feature points per image", "", true, 0, paper_pts},
                      {"ratio-test matches", "matches", false, 0, ""},
                      {"matches with depth", "with_depth", false, 0, ""},
                      {"RANSAC inliers", "inliers", false, 0, ""},
                      {"time detect (ms)", "ms_detect", false, 1, ""},
                      {"time describe (ms)", "ms_describe", false, 1, ""},
                      {"time match (ms)", "ms_match", false, 1, ""},
                      {"time RANSAC (ms)", "ms_ransac", false, 1, ""},
                      {"time total (ms)", "ms_total", false, 1, paper_time + " s"}};
  for (const Row& row : rows) {
    const MeanSd s = stat("sift", row.key, row.points), p = stat("paper", row.key, row.points),
                 d = stat("default", row.key, row.points);
    auto change = [&](const MeanSd& x) {
      return s.mean != 0 ? fmt::format("{:+.1f} %", 100.0 * (x.mean - s.mean) / s.mean) : std::string("–");
    };
    md << fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", row.label, format_mean_sd(s, row.prec),
                      format_mean_sd(p, row.prec), change(p), format_mean_sd(d, row.prec), change(d), row.paper);
  }
  md << "\n";
}

void slam_section(std::ostringstream& md, const MergedOutcomes& m, const std::filesystem::path& tables_dir) {
  md << "## Tables 3-4: 2-D EKF-SLAM vs AFEKF-SLAM (simulation, known association)\n\n";
  const nlohmann::json* ekf = job_result(m, "slam-ekf");
  const nlohmann::json* af = job_result(m, "slam-afekf");
  if (!ekf || !af) {
    md << "Not in these results (a `slam-*` job failed or was not run).\n\n";
    return;
  }
  md << fmt::format("{} Monte-Carlo runs per filter (seeds 1-{}); ours = control point + mean error over runs at the "
                    "step the true vehicle is closest to it (distance in the last column); the AFEKF fades the vehicle "
                    "block.\n\n| point | true | paper EKF | ours EKF | paper AFEKF | ours AFEKF | closest approach |\n"
                    "|---|---|---|---|---|---|---|\n",
                    (*ekf)["runs"].get<int>(), (*ekf)["runs"].get<int>());
  const nlohmann::json& ce = (*ekf)["control"];
  const nlohmann::json& ca = (*af)["control"];
  const CsvTable paper = read_csv_table(tables_dir / "slam_control_points.csv");  // Table 3
  auto paper_xy = [&](size_t i, const std::string& f) {
    return i < paper.rows.size() ? "(" + paper.at(i, f + "_x") + ", " + paper.at(i, f + "_y") + ")" : std::string();
  };
  for (size_t i = 0; i < ce.size() && i < ca.size(); ++i) {
    md << fmt::format("| {} | {} | {} | {} | {} | {} | {:.1f} m |\n", ce[i]["point"].get<int>(),
                      xy(ce[i]["true"][0].get<double>(), ce[i]["true"][1].get<double>(), 0), paper_xy(i, "ekf"),
                      xy(ce[i]["estimate"][0].get<double>(), ce[i]["estimate"][1].get<double>(), 1),
                      paper_xy(i, "afekf"),
                      xy(ca[i]["estimate"][0].get<double>(), ca[i]["estimate"][1].get<double>(), 1),
                      ce[i]["distance_m"].get<double>());
  }
  md << fmt::format("\nTable 4 form, mean absolute error over the control points x / y (m): paper EKF 7.6 / 2.4, "
                    "AFEKF 1.8 / 0.4; ours EKF {:.2f} / {:.2f}, AFEKF {:.2f} / {:.2f}. Mean NEES EKF {:.2f}, AFEKF "
                    "{:.2f} (95 % bounds {:.2f}-{:.2f}); position RMSE over time EKF {:.2f} m, AFEKF {:.2f} m; failed "
                    "runs {} / {}.\n\n",
                    (*ekf)["mean_abs"][0].get<double>(), (*ekf)["mean_abs"][1].get<double>(),
                    (*af)["mean_abs"][0].get<double>(), (*af)["mean_abs"][1].get<double>(),
                    (*ekf)["mean_nees"].get<double>(), (*af)["mean_nees"].get<double>(),
                    (*ekf)["nees_bounds"][0].get<double>(), (*ekf)["nees_bounds"][1].get<double>(),
                    (*ekf)["time_rmse_pos_m"].get<double>(), (*af)["time_rmse_pos_m"].get<double>(),
                    (*ekf)["failed_runs"].get<int>(), (*af)["failed_runs"].get<int>());
}

void scenario_section(std::ostringstream& md, const MergedOutcomes& m, const std::string& scenario,
                      const std::filesystem::path& tables_dir) {
  const int si = scenario_index(scenario);
  const PaperControlPointTable paper = load_paper_control_points(tables_dir, scenario);
  const auto results = sim_results(m, scenario);
  md << fmt::format("## Tables {}-{}: the {} path (1 Hz camera, 100 Hz IMU)\n\n", kTableNumbers[si][0],
                    kTableNumbers[si][1], scenario);
  if (results.empty()) {
    md << "No successful run of this path in these results.\n\n";
    return;
  }
  const nlohmann::json& w = (*results.front())["world"];
  md << fmt::format("{} seed(s); the world of seed {}: {:.1f} s, {:.2f} m, {} frames, speed {:.2f}-{:.2f} m/s. "
                    "Ours = mean over seeds of the estimated position when the true robot passes the waypoint "
                    "(default front end).\n\n",
                    results.size(), (*results.front())["seed"].get<int>(), w["duration_s"].get<double>(),
                    w["path_length_m"].get<double>(), w["frames"].get<int>(), w["speed_min_mps"].get<double>(),
                    w["speed_max_mps"].get<double>());
  const auto specs = experiment_estimators();
  md << fmt::format("Table {} form (m):\n\n| waypoint | true | paper Kinect | ours Kinect | paper IMU/Kinect |",
                    kTableNumbers[si][0]);
  for (size_t e = 1; e < specs.size(); ++e) md << " ours " << specs[e].label.substr(11) << " |";
  md << "\n|---|---|---|---|---|";
  for (size_t e = 1; e < specs.size(); ++e) md << "---|";
  md << "\n";
  std::vector<std::vector<std::optional<Eigen::Vector2d>>> est;
  for (const auto& s : specs) est.push_back(mean_estimates(results, "default", s.name, paper.truth.size()));
  for (size_t i = 0; i < paper.truth.size(); ++i) {
    md << fmt::format("| {} | {} | {} | {} | {} |", i + 1, xy(paper.truth[i]), xy(paper.kinect[i]), opt_xy(est[0][i]),
                      xy(paper.imu_kinect[i]));
    for (size_t e = 1; e < specs.size(); ++e) md << " " << opt_xy(est[e][i]) << " |";
    md << "\n";
  }
  md << fmt::format("\nTable {} form: mean absolute error over the waypoints (m; mean ± sd over seeds), with ATE "
                    "(SE(3)-aligned RMSE, camera stamps) and RPE (1 s) of each run:\n\n",
                    kTableNumbers[si][1]);
  averages_table(md, m, scenario, "default", paper);
  md << fmt::format("\nFailed VO frames (mean over seeds / frames): default {}", failed_frames(results, "default"));
  for (const std::string& f : m.settings.frontends)
    if (f != "default") md << fmt::format("; `{}` {}", f, failed_frames(results, f));
  md << fmt::format(".\nFigures: `figures/{0}_trajectory.png`, `figures/{0}_error.png`, `figures/{0}_lambda.png`.\n\n",
                    scenario);
  for (const std::string& f : m.settings.frontends) {
    if (f == "default") continue;
    md << fmt::format("The same runs with the front end `--method {}` (the paper's improved SIFT, frame to frame):\n\n",
                      f);
    averages_table(md, m, scenario, f, paper);
    md << "\n";
  }
}

void fr1_section(std::ostringstream& md, const MergedOutcomes& m) {
  md << "## The same fusion on real fr1_xyz frames with a semi-real IMU\n\n";
  const nlohmann::json* r = job_result(m, "fr1-fusion");
  if (!r) {
    md << "Not in these results (job `fr1-fusion` failed or was not run).\n\n";
    return;
  }
  md << fmt::format("The first {} real frames of TUM fr1_xyz (30 Hz, default front end, {} failed), an IMU "
                    "synthesised along the mocap trajectory (`vinav simulate imu`: degree-5 spline, Xsens MTi noise, "
                    "100 Hz, body = colour camera; spline fit RMS {:.1f} mm), {} IMU noise draw(s). ATE: SE(3)-aligned "
                    "RMSE against the mocap at the camera stamps; RPE over 1 s.\n\n"
                    "| estimator | ATE RMSE (m) | RPE 1 s (m) | RPE 1 s (deg) | NIS mean | λ mean |\n|---|---|---|---|---|---|\n",
                    (*r)["vo"]["frames"].get<int>(), (*r)["vo"]["failed"].get<int>(),
                    1000 * (*r)["spline_rms_position_m"].get<double>(), (*r)["runs"].size());
  for (const EstimatorSpec& e : experiment_estimators()) {
    std::map<std::string, std::vector<double>> v;
    for (const auto& run : (*r)["runs"]) {
      const nlohmann::json& x = run["estimators"][e.name];
      if (!x.value("ok", false)) continue;
      for (const char* k : {"ate_m", "rpe_m", "rpe_deg", "nis_mean", "lambda_mean"})
        if (x.contains(k)) v[k].push_back(x[k].get<double>());
    }
    md << fmt::format("| {} | {} | {} | {} | {} | {} |\n", e.label, format_mean_sd(mean_sd(v["ate_m"]), 4),
                      format_mean_sd(mean_sd(v["rpe_m"]), 4), format_mean_sd(mean_sd(v["rpe_deg"]), 2),
                      format_mean_sd(mean_sd(v["nis_mean"]), 2), format_mean_sd(mean_sd(v["lambda_mean"]), 2));
  }
  md << "\n";
}

void failures_section(std::ostringstream& md, const MergedOutcomes& m) {
  int failed = 0;
  for (const JobOutcome& o : m.outcomes) failed += o.ok ? 0 : 1;
  std::vector<std::string> est_failures;
  for (const JobOutcome& o : m.outcomes) {
    if (!o.ok || o.job.kind != "sim") continue;
    for (const auto& [f, fe] : o.result["frontends"].items())
      for (const auto& [name, e] : fe["estimators"].items())
        if (!e.value("ok", false))
          est_failures.push_back(fmt::format("`{}` front end `{}`, {}: {}", o.job.id, f, name,
                                             e.value("error", std::string("?"))));
  }
  md << "## Jobs\n\n"
     << fmt::format("{} planned, {} with results, {} failed, {} missing.\n\n", m.planned.size(), m.outcomes.size(),
                    failed, m.missing.size());
  for (const JobOutcome& o : m.outcomes)
    if (!o.ok) md << fmt::format("- failed: `{}`: {}\n", o.job.id, o.error);
  for (const std::string& id : m.missing) md << fmt::format("- missing: `{}` (no slice holds its result)\n", id);
  for (const std::string& s : est_failures) md << "- estimator failed: " << s << "\n";
  md << "\n";
}

}  // namespace

std::string experiment_tables_markdown(const MergedOutcomes& m, const std::filesystem::path& tables_dir) {
  std::ostringstream md;
  const ExperimentSettings& s = m.settings;
  md << fmt::format("Settings: {}{} seed(s) per path, front ends {}, fr1_xyz fusion on {} frames × {} IMU draw(s), "
                    "{} feature pairs, {} SLAM runs per filter. Control points: the estimate when the true robot "
                    "passes each waypoint (within 0.30 m, closest approach); every estimate starts at the true start "
                    "pose (the VO by its first pose, the filters by position and yaw).\n\n",
                    s.quick ? "**quick mode** (fewer seeds, frames, pairs and runs than the full study), " : "",
                    s.seeds, fmt::join(s.frontends, ", "), s.fr1_frames, s.fr1_imu_seeds, s.feature_pairs,
                    s.slam_runs);
  for (const std::string& sc : s.scenarios) scenario_section(md, m, sc, tables_dir);
  fr1_section(md, m);
  features_section(md, m, tables_dir);
  slam_section(md, m, tables_dir);
  failures_section(md, m);
  return md.str();
}

std::string experiment_console_summary(const MergedOutcomes& m, const std::filesystem::path& tables_dir) {
  std::ostringstream out;
  for (const std::string& sc : m.settings.scenarios) {
    const auto results = sim_results(m, sc);
    const PaperStatedAverages stated = paper_stated_averages(sc);
    out << fmt::format("\n{} path: mean |error| at the control points x / y (m), {} seed(s), default front end\n", sc,
                       results.size());
    out << fmt::format("  {:<40} {:>22} {:>24}\n", "estimator", "ours x / y", "paper (stated)");
    for (const EstimatorSpec& e : experiment_estimators()) {
      const MeanSd x = over_seeds(results, "default", e.name, "mean_abs.0");
      const MeanSd y = over_seeds(results, "default", e.name, "mean_abs.1");
      std::string paper;
      if (e.name == "kinect") paper = fmt::format("{:.2f} / {:.2f}", stated.kinect.x(), stated.kinect.y());
      if (e.name == "afekf_absolute")
        paper = fmt::format("{:.2f} / {:.2f}", stated.imu_kinect.x(), stated.imu_kinect.y());
      out << fmt::format("  {:<40} {:>22} {:>24}\n", e.label,
                         x.n ? fmt::format("{:.3f} / {:.3f}", x.mean, y.mean) : std::string("failed"), paper);
    }
  }
  (void)tables_dir;
  return out.str();
}

std::filesystem::path write_experiment_report(const MergedOutcomes& m, const ExperimentReportOptions& o) {
  namespace fs = std::filesystem;
  fs::create_directories(o.out_dir / "figures");
  fs::create_directories(o.out_dir / "tables");
  const std::vector<std::string> figures = write_experiment_figures(m, o.out_dir / "figures");
  write_experiment_csv_tables(m, o.out_dir / "tables");

  std::ostringstream md;
  md << "# vinav: the paper's experiments reproduced\n\n"
     << "Gao, Yu, Guo, Xu, *Mobile Robot Indoor Positioning Based on a Combination of Visual and Inertial Sensors*, "
        "Sensors 2019, 19, 1773: its Tables 1-10 beside vinav's measurements. Made by `"
     << o.command << "`" << (m.shards.size() > 1 ? fmt::format(" from {} slices", m.shards.size()) : "") << ".\n\n";
  md << experiment_tables_markdown(m, o.tables_dir);
  md << experiment_reading(m, o.tables_dir);
  if (!figures.empty()) {
    md << "## Figures\n\n";
    for (const std::string& f : figures) md << fmt::format("![{0}](figures/{0})\n", f);
    md << "\n";
  }
  md << "## Time per job (wall, this machine)\n\n| job | status | seconds |\n|---|---|---|\n";
  for (const JobOutcome& j : m.outcomes)
    md << fmt::format("| {} | {} | {:.1f} |\n", j.job.id, j.ok ? "ok" : "failed", j.seconds);
  md << "\nData behind the tables: `tables/*.csv`, every job's `jobs/<id>/result.json` and run folders.\n";
  const fs::path report = o.out_dir / "report.md";
  write_file_atomically(report, md.str());
  nlohmann::json summary = {{"settings", m.settings.to_json()}, {"shards", m.shards}, {"missing", m.missing},
                            {"jobs", nlohmann::json::array()}};
  for (const JobOutcome& j : m.outcomes)
    summary["jobs"].push_back({{"id", j.job.id}, {"ok", j.ok}, {"error", j.error}, {"seconds", j.seconds},
                               {"dir", j.dir.string()}});
  write_file_atomically(o.out_dir / "summary.json", summary.dump(2) + "\n");
  return report;
}

}  // namespace vinav
