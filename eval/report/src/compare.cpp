// Run-folder comparison tables (see compare.h).
#include "vinav/eval/report/compare.h"

#include <fmt/format.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "vinav/sensors/errors.h"
#include "vinav/sensors/state_csv.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

bool CompareOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (runs.empty()) return fail("compare needs at least one RUN_DIR");
  if (!(rpe_delta_s > 0)) return fail("compare --delta must be > 0 s");
  if (!(max_difference_s > 0)) return fail("compare --max-dt must be > 0 s");
  return true;
}

const std::vector<std::string>& run_trajectory_files() {
  static const std::vector<std::string> files = {"vo.tum",     "fused_frames.tum", "fused.tum",     "smoothed.tum",
                                                 "window.tum", "window_lag.tum",   "batch.tum"};
  return files;
}

namespace {

struct Reference {
  std::string name;
  std::vector<StampedPose> poses;
};

Reference read_reference(const std::filesystem::path& path) {
  Reference r;
  r.name = path.string();
  if (path.extension() == ".csv") {
    for (const StateRecord& s : read_state_csv(path)) r.poses.push_back({s.t, s.q, s.p});
  } else {
    TumReadOptions o;
    o.tum_tool_semantics = true;
    r.poses = read_tum_trajectory(path, o).poses;
  }
  if (r.poses.size() < 2) throw InputError(path, 0, "the reference holds fewer than two poses");
  return r;
}

// The groundtruth a run folder's summary.json names as an input, or empty.
std::filesystem::path folder_groundtruth(const std::filesystem::path& run) {
  const auto summary = run / "summary.json";
  if (!std::filesystem::exists(summary)) return {};
  std::ifstream in(summary);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw InputError(summary, 0, std::string("not JSON: ") + e.what());
  }
  if (!j.contains("inputs")) return {};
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
  try {
    const AteResult ate = compute_ate(ref.poses, est.poses, o.align, o.max_difference_s);
    c.pairs = ate.pairs();
    c.ate_rmse = ate.trans.rmse;
    c.ate_max = ate.trans.max;
    const RpeResult rpe = compute_rpe(ref.poses, est.poses, o.rpe_delta_s, DeltaUnit::Seconds);
    c.rpe_pairs = rpe.pairs();
    c.rpe_trans_rmse = rpe.trans.rmse;
    c.rpe_rot_rmse_deg = rpe.rot_deg.rmse;
  } catch (const std::invalid_argument& e) {
    c.note = e.what();
  }
  return c;
}

}  // namespace

std::vector<RunComparison> compare_runs(const CompareOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  std::optional<Reference> given;
  if (!o.gt.empty()) given = read_reference(o.gt);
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
    for (const auto& f : files)
      if (!(reference_is_batch && f.filename() == "batch.tum")) rc.rows.push_back(compare_one(f, ref, o));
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
  }
  if (runs.size() > 1) {
    // The study table: one row per run, one ATE RMSE column per trajectory any run has.
    std::vector<std::string> cols;
    for (const std::string& f : run_trajectory_files())
      for (const RunComparison& r : runs)
        for (const TrajectoryComparison& c : r.rows)
          if (c.file == f && std::find(cols.begin(), cols.end(), f) == cols.end()) cols.push_back(f);
    md += "## study: ATE RMSE (m) per run\n\n| run |";
    for (const auto& c : cols) md += " " + c + " |";
    md += "\n|---|";
    for (size_t i = 0; i < cols.size(); ++i) md += "---|";
    md += "\n";
    for (const RunComparison& r : runs) {
      md += "| " + r.run.string() + " |";
      for (const auto& col : cols) {
        std::string cell = " – |";
        for (const TrajectoryComparison& c : r.rows)
          if (c.file == col && c.note.empty()) cell = fmt::format(" {:.4f} |", c.ate_rmse);
        md += cell;
      }
      md += "\n";
    }
  }
  return md;
}

}  // namespace vinav
