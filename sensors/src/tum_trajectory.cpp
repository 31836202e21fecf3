// TUM trajectory reader/writer: exact ns stamps plus the doubles the text parses to, '# frame:' header.
#include "vinav/sensors/tum_trajectory.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "record_reader.h"
#include "text_parse.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/time.h"

namespace vinav {

namespace {

struct Record {
  StampedPose pose;
  double stamp_s = 0.0;
};

}  // namespace

TumTrajectory read_tum_trajectory(const std::filesystem::path& path, const TumReadOptions& options) {
  TumTrajectory out;
  std::vector<Record> records;
  detail::StampOrder order;
  const auto on_comment = [&](std::string_view line) {
    std::string_view rest = detail::trim(line.substr(1));
    if (rest.rfind("frame:", 0) == 0 && out.frame.empty()) out.frame = std::string(detail::trim(rest.substr(6)));
  };
  const auto on_record = [&](int line_no, const std::vector<detail::Field>& fields, auto bad) {
    if (const std::string e = detail::field_count_error(fields, 8, "timestamp tx ty tz qx qy qz qw"); !e.empty())
      return bad(e);
    const std::optional<Timestamp> t = parse_seconds_to_ns(fields[0].text);
    const std::optional<double> t_s = detail::parse_double(fields[0].text);
    if (!t || !t_s) return bad(detail::bad_stamp_error(fields[0].column, fields[0].text));
    std::array<double, 7> v{};
    static const char* kNames[7] = {"tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    for (int k = 0; k < 7; ++k) {
      const detail::Field& f = fields[k + 1];
      const std::optional<double> x = detail::parse_double(f.text);
      if (!x)
        return bad("column " + std::to_string(f.column) + ": " + kNames[k] + " " + detail::quoted(f.text) +
                   " is not a number");
      if (!std::isfinite(*x))
        return bad("column " + std::to_string(f.column) + ": " + kNames[k] + " is " + detail::quoted(f.text) +
                   ", expected a finite number");
      v[k] = *x;
    }
    Record r;
    r.pose.t = *t;
    r.stamp_s = *t_s;
    r.pose.p = Eigen::Vector3d(v[0], v[1], v[2]);
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    const double n = q.norm();
    if (!(n > 1e-6))
      return bad("quaternion (" + std::string(fields[4].text) + " " + std::string(fields[5].text) + " " +
                 std::string(fields[6].text) + " " + std::string(fields[7].text) + ") has (near) zero norm");
    r.pose.q = q.normalized();
    if (!options.tum_tool_semantics) {
      if (const std::string e = order.check(*t, fields[0].text, fields[0].column); !e.empty()) return bad(e);
    }
    order.accept(*t, line_no);
    records.push_back(r);
  };
  detail::for_each_record(path, /*commas=*/true, options.policy, &out.skipped, on_record, on_comment);

  if (options.tum_tool_semantics) {
    // The scripts key a dict by float(stamp): sort by that double, and for equal doubles the later line wins.
    std::vector<size_t> order(records.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return records[a].stamp_s < records[b].stamp_s; });
    std::vector<Record> kept;
    kept.reserve(records.size());
    for (size_t k = 0; k < order.size(); ++k) {
      if (k + 1 < order.size() && records[order[k + 1]].stamp_s == records[order[k]].stamp_s) continue;
      kept.push_back(records[order[k]]);
    }
    records.swap(kept);
  }
  out.poses.reserve(records.size());
  out.stamps_s.reserve(records.size());
  for (const Record& r : records) {
    out.poses.push_back(r.pose);
    out.stamps_s.push_back(r.stamp_s);
  }
  return out;
}

namespace {

std::string tum_header(const std::string& frame, const std::string& comment) {
  std::string s = "# frame: " + frame + "\n";
  size_t start = 0;
  while (start < comment.size()) {
    size_t end = comment.find('\n', start);
    if (end == std::string::npos) end = comment.size();
    s += "# " + comment.substr(start, end - start) + "\n";
    start = end + 1;
  }
  return s + "# timestamp tx ty tz qx qy qz qw\n";
}

/// Appends one `t tx ty tz qx qy qz qw` line; InputError naming the file and the pose when it is not finite.
void append_tum_line(std::string& s, const std::filesystem::path& path, size_t index, const StampedPose& p) {
  const Eigen::Quaterniond q = p.q.normalized();
  if (!p.p.allFinite() || !q.coeffs().allFinite())
    throw InputError(path, 0, "pose " + std::to_string(index) + " (t = " + format_ns_as_seconds(p.t) +
                                  ") has non-finite values; refusing to write it");
  char buf[256];
  std::snprintf(buf, sizeof buf, " %.9f %.9f %.9f %.12f %.12f %.12f %.12f\n", p.p.x(), p.p.y(), p.p.z(), q.x(),
                q.y(), q.z(), q.w());
  s += format_ns_as_seconds(p.t);
  s += buf;
}

}  // namespace

void write_tum_trajectory(const std::filesystem::path& path, const std::vector<StampedPose>& poses,
                          const std::string& frame, const std::string& comment) {
  std::string s = tum_header(frame, comment);
  s.reserve(s.size() + 96 * poses.size());
  for (size_t i = 0; i < poses.size(); ++i) append_tum_line(s, path, i, poses[i]);
  write_file_atomically(path, s);
}

TumTrajectoryWriter::TumTrajectoryWriter(const std::filesystem::path& path, const std::string& frame,
                                         const std::string& comment)
    : path_(path), out_(path, std::ios::trunc) {
  if (!out_) throw InputError(path, 0, "cannot create the trajectory file");
  out_ << tum_header(frame, comment) << std::flush;
}

void TumTrajectoryWriter::append(const StampedPose& pose) {
  std::string line;
  append_tum_line(line, path_, static_cast<size_t>(written_), pose);
  out_ << line << std::flush;
  if (!out_) throw InputError(path_, 0, "write failed");
  ++written_;
}

double tum_stamp_seconds(Timestamp t) {
  const std::string text = format_ns_as_seconds(t);
  return *detail::parse_double(text);
}

TumTrajectory make_tum_trajectory(std::vector<StampedPose> poses, std::string frame) {
  TumTrajectory out;
  out.frame = std::move(frame);
  out.stamps_s.reserve(poses.size());
  for (const StampedPose& p : poses) out.stamps_s.push_back(tum_stamp_seconds(p.t));
  out.poses = std::move(poses);
  return out;
}

}  // namespace vinav
