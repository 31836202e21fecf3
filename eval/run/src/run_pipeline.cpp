// One `vinav run`: VO and/or fusion into a run folder, the files appended as they come, summary.json once.
#include "vinav/eval/run/run_pipeline.h"

#include <chrono>
#include <exception>

#include "vinav/eval/run/run_folder.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

namespace {

void write_summary(const std::filesystem::path& out_dir, const nlohmann::json& summary) {
  write_file_atomically(out_dir / "summary.json", summary.dump(2) + "\n");
}

/// Runs the VO, writing frames.csv and vo.tum as the frames come.
VoRunResult run_vo_into(const RunConfig& c, const std::filesystem::path& out_dir, const RunObserver& observer,
                        int* frames_done) {
  FramesCsvWriter csv(out_dir / "frames.csv");
  TumTrajectoryWriter vo_tum(out_dir / "vo.tum", "camera",
                             "vinav " VINAV_VERSION " visual odometry, method " + c.method +
                                 ", T_w_c of the colour camera");
  return run_visual_odometry(c, [&](const VoFrameResult& f, int i, int total) {
    csv.append(f);
    if (f.ok()) vo_tum.append(StampedPose{f.t, f.absolute.q, f.absolute.p});
    *frames_done = i + 1;
    if (observer.frame) observer.frame(f, i, total);
  });
}

}  // namespace

RunOutput run_pipeline(const RunConfig& c, const std::filesystem::path& out_dir, const RunObserver& observer) {
  std::string why;
  if (!c.IsValid(&why)) throw std::invalid_argument(why);
  if (c.dataset.empty() && c.imu.empty()) throw std::invalid_argument("nothing to run: no data set and no IMU log");
  if (c.dataset.empty() && c.poses.empty()) throw std::invalid_argument("an IMU log alone: fuse it with fixes (poses)");
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir))
    throw InputError(out_dir, 0, "cannot create the output folder: " + ec.message());
  const auto t0 = std::chrono::steady_clock::now();
  RunOutput out;
  nlohmann::json& s = out.summary;
  s["vinav_version"] = VINAV_VERSION;
  s["inputs"] = run_inputs_json(c);
  s["config"] = run_config_json(c);
  int frames_done = 0;
  try {
    if (!c.dataset.empty()) {
      out.vo = run_vo_into(c, out_dir, observer, &frames_done);
      const VoRunResult& vo = *out.vo;
      s.update(vo_summary_json(vo, c));
      if (vo.groundtruth)
        out.vo_metrics = trajectory_metrics_json(*vo.groundtruth, vo.trajectory(), &out.metrics_note);
      else
        out.metrics_note = "no groundtruth.txt";
      s["metrics"] = out.vo_metrics;
    }
    if (!c.imu.empty()) {
      std::vector<PoseMeasurement> measurements, motions;
      if (out.vo) {
        motions = out.vo->relative_measurements();
        measurements = resolve_coupling_mode(c.pipeline.fusion.coupling.mode, true, c.pipeline.fusion.smooth) ==
                               CouplingOptions::Mode::Relative
                           ? motions
                           : out.vo->absolute_measurements();
      }
      // The motions serve the batch start of an absolute coupling (run_fusion's vo_motions).
      out.fusion = run_fusion(c, out_dir, out.vo ? &measurements : nullptr, observer.note, out.vo ? &motions : nullptr);
      s["fusion"] = out.fusion->json;
      if (out.vo && out.vo->groundtruth && !out.fusion->fused_frames.empty()) {
        std::string note;
        out.fused_metrics = trajectory_metrics_json(*out.vo->groundtruth, out.fusion->fused_frames, &note);
        s["fusion"]["metrics"] = out.fused_metrics;
      }
    }
  } catch (const std::exception& e) {
    // What was written stays; the summary says where the run stopped and why.
    s["error"] = e.what();
    s["counts"]["frames_done"] = frames_done;
    s["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_summary(out_dir, s);
    throw;
  }
  if (!out.metrics_note.empty()) s["metrics_note"] = out.metrics_note;
  s["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_summary(out_dir, s);
  return out;
}

}  // namespace vinav
