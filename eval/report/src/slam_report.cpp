// 2-D SLAM study: loading the simulator's data and the paper's Table 3, the text report, CSV and JSON outputs.
#include "vinav/eval/report/slam_report.h"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <ostream>
#include <nlohmann/json.hpp>

#include "vinav/eval/config/config_reader.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/csv_table.h"
#include "vinav/sensors/errors.h"

namespace vinav {

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

std::vector<slam2d::Point2> read_points(const std::filesystem::path& file) {
  const CsvTable csv = read_csv_table(file);
  csv.expect_header({"x", "y"});
  std::vector<slam2d::Point2> pts;
  for (size_t i = 0; i < csv.rows.size(); ++i) pts.emplace_back(csv.number(i, "x"), csv.number(i, "y"));
  if (pts.empty()) throw InputError(file, 0, "no points in the file");
  return pts;
}

/// params.yaml: every entry is a map with a 'value' (and unit/source/comment, not read), through eval/config's
/// reader: a bad or missing value is reported with the file, its line and the key.
class ParamsFile {
 public:
  explicit ParamsFile(const std::filesystem::path& file) : reader_(ConfigReader::open(file)) {}
  double number(const std::string& key) {
    double v = 0;
    reader_.require_section(key).require("value", v);
    return v;
  }
  int integer(const std::string& key) {
    int v = 0;
    reader_.require_section(key).require("value", v);
    return v;
  }
  bool flag(const std::string& key) {
    int v = 0;
    reader_.require_section(key).require("value", v, 0, 1);
    return v == 1;
  }
  int line(const std::string& key) const { return reader_.line(key); }

 private:
  ConfigReader reader_;
};

std::string fmt_xy(const Eigen::Vector2d& p, int decimals = 1) {
  return fmt::format("({:.{}f}, {:.{}f})", p.x(), decimals, p.y(), decimals);
}

}  // namespace

SlamStudyData load_slam_study_data(const std::filesystem::path& bailey_dir, const std::filesystem::path& tables_dir) {
  SlamStudyData d;
  d.bailey_dir = bailey_dir;
  d.tables_dir = tables_dir;
  d.world.landmarks = read_points(bailey_dir / "landmarks.csv");
  d.world.waypoints = read_points(bailey_dir / "waypoints.csv");

  const std::filesystem::path pfile = bailey_dir / "params.yaml";
  ParamsFile p(pfile);
  slam2d::SimOptions& s = d.sim;
  s.vehicle.speed = p.number("V");
  s.vehicle.max_steer = p.number("MAXG");
  s.vehicle.steer_rate = p.number("RATEG");
  s.vehicle.wheelbase = p.number("WHEELBASE");
  s.vehicle.dt = p.number("DT_CONTROLS");
  s.vehicle.at_waypoint = p.number("AT_WAYPOINT");
  s.max_range = p.number("MAX_RANGE");
  s.dt_observe = p.number("DT_OBSERVE");
  s.sigma_v = p.number("sigmaV");
  s.sigma_g = p.number("sigmaG");
  s.sigma_r = p.number("sigmaR");
  s.sigma_b = p.number("sigmaB");
  s.loops = p.integer("NUMBER_LOOPS");
  s.control_noise = p.flag("SWITCH_CONTROL_NOISE");
  s.sensor_noise = p.flag("SWITCH_SENSOR_NOISE");
  std::string why;
  if (!s.IsValid(&why)) throw InputError(pfile, 0, "invalid simulator parameters: " + why);
  if (p.flag("SWITCH_HEADING_KNOWN"))
    throw InputError(pfile, p.line("SWITCH_HEADING_KNOWN"), "SWITCH_HEADING_KNOWN = 1 is not supported by this port");
  if (p.flag("SWITCH_USE_IEKF"))
    throw InputError(pfile, p.line("SWITCH_USE_IEKF"), "SWITCH_USE_IEKF = 1 is not supported by this port");
  if (!p.flag("SWITCH_BATCH_UPDATE"))
    throw InputError(pfile, p.line("SWITCH_BATCH_UPDATE"),
                     "SWITCH_BATCH_UPDATE = 0 (sequential) is not supported by this port (batch only)");
  d.filter.gate_reject = p.number("GATE_REJECT");
  d.filter.gate_augment = p.number("GATE_AUGMENT");
  d.filter.known_association = p.flag("SWITCH_ASSOCIATION_KNOWN");
  if (p.flag("SWITCH_INFLATE_NOISE")) {
    d.filter.q_factor = p.number("INFLATE_Q_FACTOR");
    d.filter.r_factor = p.number("INFLATE_R_FACTOR");
  }
  if (!d.filter.IsValid(&why)) throw InputError(pfile, 0, "invalid filter parameters: " + why);

  const std::filesystem::path tfile = tables_dir / "slam_control_points.csv";
  const CsvTable t = read_csv_table(tfile);
  t.expect_header({"point", "true_x", "true_y", "ekf_x", "ekf_y", "afekf_x", "afekf_y"});
  for (size_t i = 0; i < t.rows.size(); ++i) {
    PaperControlPoint cp;
    cp.point = static_cast<int>(t.number(i, "point"));
    cp.truth = {t.number(i, "true_x"), t.number(i, "true_y")};
    cp.ekf = {t.number(i, "ekf_x"), t.number(i, "ekf_y")};
    cp.afekf = {t.number(i, "afekf_x"), t.number(i, "afekf_y")};
    d.paper.push_back(cp);
  }
  if (d.paper.empty()) throw InputError(tfile, 0, "no control points in the file");
  return d;
}

void print_slam_report(std::ostream& out, const SlamStudyData& data, const slam2d::MonteCarloOptions& mc,
                       const slam2d::MonteCarloResult& r, const SlamReportInfo& info) {
  const int ok = r.runs - r.failed_runs;
  const std::string filter_label =
      info.filter_name == "afekf"
          ? fmt::format("AFEKF-SLAM (fading: {})", info.fade_blocks == "whole"     ? "whole P"
                                                   : info.fade_blocks == "vehicle" ? "vehicle block + cross-covariances"
                                                                                   : "vehicle block only")
                                  : std::string("EKF-SLAM");
  out << fmt::format("2-D SLAM Monte-Carlo: {}, {} runs (seeds {}..{}), {} loop(s), {} association\n", filter_label,
                     r.runs, info.seed, info.seed + r.runs - 1, data.sim.loops,
                     data.filter.known_association ? "known" : "gated nearest-neighbour");
  out << fmt::format("map: {} landmarks, {} waypoints ({}); {} scans over {:.1f} s\n", data.world.landmarks.size(),
                     data.world.waypoints.size(), data.bailey_dir.string(), r.scan_t.size(),
                     r.scan_t.empty() ? 0.0 : r.scan_t.back());
  if (r.failed_runs > 0) {
    out << fmt::format("FAILED runs: {} of {} (excluded from every figure); first: ", r.failed_runs, r.runs);
    for (const auto& rr : r.run_results)
      if (!rr.ok) {
        out << rr.failure << "\n";
        break;
      }
  }
  if (ok == 0) return;

  // Table 3: the paper's control points. Our estimate: the control point plus the mean vehicle error at the
  // moment the true vehicle is closest to it.
  const int n_points = static_cast<int>(mc.control_points.size());
  out << "\nTable 3 form: position at the control points (pass 1), metres. Ours = control point + mean over runs of\n"
         "(estimate - truth) of the vehicle at the step the true vehicle is closest to the point (dist = that distance).\n";
  out << fmt::format("{:>3} {:>14} {:>5} {:>7} {:>6} | {:>14} {:>14} | {:>16} {:>16} {:>7}\n", "pt", "control point",
                     "step", "t [s]", "dist", "paper EKF", "paper AFEKF", "ours", "mean err", "RMS |e|");
  for (const slam2d::ControlPointResult& cp : r.control_points) {
    if (cp.pass != 0) continue;
    const PaperControlPoint* paper = cp.point < static_cast<int>(data.paper.size()) ? &data.paper[cp.point] : nullptr;
    out << fmt::format("{:>3} {:>14} {:>5} {:>7.2f} {:>6.2f} | {:>14} {:>14} | {:>16} {:>16} {:>7.2f}\n", cp.point + 1,
                       fmt_xy(cp.position, 0), cp.step, cp.step * data.sim.vehicle.dt, cp.distance,
                       paper ? fmt_xy(paper->ekf, 0) : "-", paper ? fmt_xy(paper->afekf, 0) : "-",
                       fmt_xy(cp.position + cp.mean_error, 2), fmt_xy(cp.mean_error, 2), cp.rms_error);
  }
  // Table 4: mean absolute coordinate error over the points (the paper's includes point 1).
  Eigen::Vector2d paper_ekf = Eigen::Vector2d::Zero(), paper_afekf = Eigen::Vector2d::Zero();
  for (const PaperControlPoint& p : data.paper) {
    paper_ekf += (p.ekf - p.truth).cwiseAbs();
    paper_afekf += (p.afekf - p.truth).cwiseAbs();
  }
  paper_ekf /= static_cast<double>(data.paper.size());
  paper_afekf /= static_cast<double>(data.paper.size());
  out << "\nTable 4 form: mean absolute error over the control points, x / y [m] (ours: mean over runs of |e|)\n";
  out << fmt::format("  paper EKF-SLAM    {:.1f} / {:.1f}\n  paper AFEKF-SLAM  {:.1f} / {:.1f}\n", paper_ekf.x(),
                     paper_ekf.y(), paper_afekf.x(), paper_afekf.y());
  for (int pass = 0; pass < data.sim.loops; ++pass) {
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    int n = 0;
    for (const auto& cp : r.control_points)
      if (cp.pass == pass && cp.step >= 0) {
        m += cp.mean_abs_error;
        ++n;
      }
    if (n > 0) m /= n;
    out << fmt::format("  ours {:<6} pass {:>2}  {:.2f} / {:.2f}\n", info.filter_name, pass + 1, m.x(), m.y());
  }
  (void)n_points;

  // RMSE and NEES over time.
  out << fmt::format("\nVehicle error over time ({} runs; NEES = {}-run average, 3 dof, 95 % bounds [{:.3f}, {:.3f}])\n",
                     ok, ok, r.nees_lower, r.nees_upper);
  out << fmt::format("{:>8} {:>5} {:>10} {:>12} {:>9} {:>8}\n", "t [s]", "pass", "pos RMSE", "head RMSE", "NEES",
                     "lambda");
  const double total = r.scan_t.back();
  const double every = total > 600.0 ? 60.0 : 20.0;
  double next_t = every;
  for (size_t k = 0; k < r.scan_t.size(); ++k) {
    if (r.scan_t[k] + 1e-9 < next_t && k + 1 != r.scan_t.size()) continue;
    next_t += every;
    out << fmt::format("{:>8.1f} {:>5} {:>8.3f} m {:>8.3f} deg {:>9.2f} {:>8.3f}\n", r.scan_t[k], r.scan_loop[k] + 1,
                       r.rmse_pos[k], r.rmse_phi[k] * kRadToDeg, r.nees_mean[k], r.lambda_mean[k]);
  }
  out << fmt::format("time-RMS over all scans: position {:.3f} m, heading {:.3f} deg; at the end: {:.3f} m, {:.3f} deg\n",
                     r.time_rmse_pos, r.time_rmse_phi * kRadToDeg, r.final_rmse_pos, r.final_rmse_phi * kRadToDeg);
  out << fmt::format("landmark RMSE at the end (all slots of all runs): {:.3f} m\n", r.landmark_rmse);
  out << fmt::format("mean NIS / dof over all updates: {:.3f} (1 when consistent)\n", r.mean_nis_per_dof);

  out << fmt::format("\nConsistency: mean NEES {:.2f} (expected 3); {:.1f} % of scans above the upper bound, {:.1f} % "
                     "below the lower\n",
                     r.overall.mean_nees, 100.0 * r.overall.fraction_above, 100.0 * r.overall.fraction_below);
  if (data.sim.loops > 1)
    for (size_t pass = 0; pass < r.per_pass.size(); ++pass)
      out << fmt::format("  pass {:>2}: mean NEES {:8.2f}, {:5.1f} % above, {:5.1f} % below\n", pass + 1,
                         r.per_pass[pass].mean_nees, 100.0 * r.per_pass[pass].fraction_above,
                         100.0 * r.per_pass[pass].fraction_below);
  if (r.inconsistent_from_s >= 0.0)
    out << fmt::format("  inconsistent from t = {:.1f} s: from then on the trailing {:.0f}-s average of the NEES stays "
                       "above {:.3f} to the end\n",
                       r.inconsistent_from_s, mc.window_s, r.nees_upper);
  else
    out << fmt::format("  at the end the trailing {:.0f}-s average of the NEES is within or below the bounds\n",
                       mc.window_s);

  const auto& a = r.association;
  out << fmt::format("\nAssociation (all runs): {} associated, {} wrong ({:.3f} %), {} new landmarks ({:.1f} per run, "
                     "{} duplicates), {} discarded as ambiguous\n",
                     a.associated, a.wrong, a.associated > 0 ? 100.0 * a.wrong / a.associated : 0.0, a.added,
                     static_cast<double>(a.added) / ok, a.duplicates, a.discarded);
  out << fmt::format("Run time: {:.3f} s wall for {} runs on {} thread(s) ({:.1f} ms per run, measured inside each run)\n",
                     r.wall_s, r.runs, info.threads, r.cpu_run_ms_mean);
}

void write_slam_outputs(const std::filesystem::path& dir, const SlamStudyData& data,
                        const slam2d::MonteCarloOptions& mc, const slam2d::MonteCarloResult& r,
                        const SlamReportInfo& info) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir, 0, "cannot create the output folder: " + ec.message());

  std::string ts = "t,pass,rmse_pos_m,rmse_heading_deg,nees_mean,nees_lower,nees_upper,lambda_mean\n";
  for (size_t k = 0; k < r.scan_t.size(); ++k)
    ts += fmt::format("{:.3f},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}\n", r.scan_t[k], r.scan_loop[k] + 1,
                      r.rmse_pos[k], r.rmse_phi[k] * kRadToDeg, r.nees_mean[k], r.nees_lower, r.nees_upper,
                      r.lambda_mean[k]);
  write_file_atomically(dir / "timeseries.csv", ts);

  std::string cps = "point,pass,cp_x,cp_y,step,t,distance,true_x,true_y,mean_err_x,mean_err_y,mean_abs_err_x,"
                    "mean_abs_err_y,rms_err,paper_ekf_x,paper_ekf_y,paper_afekf_x,paper_afekf_y\n";
  for (const auto& cp : r.control_points) {
    const bool has = cp.point < static_cast<int>(data.paper.size());
    cps += fmt::format("{},{},{},{},{},{:.3f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{},{},{},{}\n",
                       cp.point + 1, cp.pass + 1, cp.position.x(), cp.position.y(), cp.step,
                       cp.step * data.sim.vehicle.dt, cp.distance, cp.truth.x(), cp.truth.y(), cp.mean_error.x(),
                       cp.mean_error.y(), cp.mean_abs_error.x(), cp.mean_abs_error.y(), cp.rms_error,
                       has ? data.paper[cp.point].ekf.x() : NAN, has ? data.paper[cp.point].ekf.y() : NAN,
                       has ? data.paper[cp.point].afekf.x() : NAN, has ? data.paper[cp.point].afekf.y() : NAN);
  }
  write_file_atomically(dir / "control_points.csv", cps);

  std::string runs = "run,seed,ok,time_rms_pos_m,final_pos_err_m,landmark_rmse_m,associated,wrong,added,duplicates,"
                     "discarded,wall_ms,failure\n";
  for (size_t i = 0; i < r.run_results.size(); ++i) {
    const auto& rr = r.run_results[i];
    double sq = 0.0;
    for (size_t k = 0; k < rr.ex.size(); ++k) sq += rr.ex[k] * rr.ex[k] + rr.ey[k] * rr.ey[k];
    const double trms = rr.ex.empty() ? NAN : std::sqrt(sq / rr.ex.size());
    const double fin = rr.ex.empty() ? NAN : std::hypot(rr.ex.back(), rr.ey.back());
    runs += fmt::format("{},{},{},{:.5f},{:.5f},{:.5f},{},{},{},{},{},{:.2f},\"{}\"\n", i, info.seed + i, rr.ok ? 1 : 0,
                        trms, fin, rr.landmark_slots ? std::sqrt(rr.landmark_sq_error / rr.landmark_slots) : 0.0,
                        rr.association.associated, rr.association.wrong, rr.association.added,
                        rr.association.duplicates, rr.association.discarded, rr.wall_ms, rr.failure);
  }
  write_file_atomically(dir / "runs.csv", runs);

  const slam2d::RunTrace& tr = r.trace;
  if (!tr.truth.empty()) {
    std::string t = "step,t,true_x,true_y,true_phi,est_x,est_y,est_phi\n";
    for (size_t k = 0; k < tr.truth.size(); ++k)
      t += fmt::format("{},{:.3f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}\n", k, k * data.sim.vehicle.dt,
                       tr.truth[k].x(), tr.truth[k].y(), tr.truth[k].z(), tr.estimate[k].x(), tr.estimate[k].y(),
                       tr.estimate[k].z());
    write_file_atomically(dir / "trace.csv", t);
    std::string l = "slot,true_id,est_x,est_y,true_x,true_y,cov_xx,cov_xy,cov_yy\n";
    for (size_t j = 0; j < tr.landmarks.size(); ++j) {
      const auto& lt = data.world.landmarks[tr.landmark_origin[j]];
      l += fmt::format("{},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.8g},{:.8g},{:.8g}\n", j, tr.landmark_origin[j] + 1,
                       tr.landmarks[j].x(), tr.landmarks[j].y(), lt.x(), lt.y(), tr.landmark_cov[j](0, 0),
                       tr.landmark_cov[j](0, 1), tr.landmark_cov[j](1, 1));
    }
    write_file_atomically(dir / "landmarks.csv", l);
  }

  nlohmann::json j;
  j["filter"] = info.filter_name;
  if (info.filter_name == "afekf") j["fade_blocks"] = info.fade_blocks;
  j["runs"] = r.runs;
  j["failed_runs"] = r.failed_runs;
  j["seed_first"] = info.seed;
  j["loops"] = data.sim.loops;
  j["known_association"] = data.filter.known_association;
  j["data"] = {{"bailey_slam", data.bailey_dir.string()}, {"paper_tables", data.tables_dir.string()}};
  j["nees"] = {{"lower", r.nees_lower},
               {"upper", r.nees_upper},
               {"mean", r.overall.mean_nees},
               {"fraction_above", r.overall.fraction_above},
               {"fraction_below", r.overall.fraction_below},
               {"inconsistent_from_s", r.inconsistent_from_s >= 0 ? nlohmann::json(r.inconsistent_from_s)
                                                                  : nlohmann::json(nullptr)},
               {"window_s", mc.window_s}};
  nlohmann::json passes = nlohmann::json::array();
  for (const auto& p : r.per_pass)
    passes.push_back({{"mean_nees", p.mean_nees}, {"fraction_above", p.fraction_above},
                      {"fraction_below", p.fraction_below}});
  j["nees"]["per_pass"] = passes;
  j["rmse"] = {{"time_pos_m", r.time_rmse_pos},
               {"time_heading_deg", r.time_rmse_phi * kRadToDeg},
               {"final_pos_m", r.final_rmse_pos},
               {"final_heading_deg", r.final_rmse_phi * kRadToDeg},
               {"landmark_m", r.landmark_rmse}};
  j["mean_nis_per_dof"] = r.mean_nis_per_dof;
  j["association"] = {{"associated", r.association.associated}, {"wrong", r.association.wrong},
                      {"added", r.association.added},           {"duplicates", r.association.duplicates},
                      {"discarded", r.association.discarded}};
  nlohmann::json cps_j = nlohmann::json::array();
  for (const auto& cp : r.control_points)
    cps_j.push_back({{"point", cp.point + 1},
                     {"pass", cp.pass + 1},
                     {"step", cp.step},
                     {"distance_m", cp.distance},
                     {"mean_error", {cp.mean_error.x(), cp.mean_error.y()}},
                     {"mean_abs_error", {cp.mean_abs_error.x(), cp.mean_abs_error.y()}},
                     {"rms_error_m", cp.rms_error}});
  j["control_points"] = cps_j;
  j["wall_s"] = r.wall_s;
  j["run_ms_mean"] = r.cpu_run_ms_mean;
  j["threads"] = info.threads;
  write_file_atomically(dir / "summary.json", j.dump(2) + "\n");

  const std::string title = info.filter_name == "afekf" ? "AFEKF-SLAM (fade " + info.fade_blocks + ")" : "EKF-SLAM";
  if (!r.trace.truth.empty())
    plot_slam_map(dir / "map.png", data, r, title + fmt::format(", run {} (seed {})", mc.trace_run,
                                                                 info.seed + static_cast<std::uint64_t>(mc.trace_run)));
  plot_slam_nees(dir / "nees.png", r, title + fmt::format(": {}-run average vehicle NEES", r.runs - r.failed_runs));
  plot_slam_rmse(dir / "rmse.png", r, title + fmt::format(": vehicle RMSE over {} runs", r.runs - r.failed_runs));
}

}  // namespace vinav
