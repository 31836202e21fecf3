// filter_covariance.csv / batch_covariance.csv writer and reader (see state_covariance_csv.h).
#include "vinav/eval/run/state_covariance_csv.h"

#include <fmt/format.h>

#include <cmath>

#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/csv_table.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/time.h"

namespace vinav {

namespace {

const std::vector<std::string>& header() {
  static const std::vector<std::string> h = [] {
    std::vector<std::string> names = {"t",   "px",  "py",  "pz",  "qx",  "qy",  "qz",  "qw",  "vx",
                                      "vy",  "vz",  "bgx", "bgy", "bgz", "bax", "bay", "baz"};
    for (int i = 0; i < kErrorDim; ++i)
      for (int j = i; j < kErrorDim; ++j) names.push_back(fmt::format("c_{}_{}", i, j));
    return names;
  }();
  return h;
}

constexpr int kStateColumns = 17;

}  // namespace

void write_state_covariance_csv(const std::filesystem::path& path, const std::vector<StateWithCovariance>& rows,
                                const std::vector<std::string>& comments) {
  std::string out;
  for (const std::string& c : comments) out += "# " + c + "\n";
  const auto& h = header();
  for (size_t i = 0; i < h.size(); ++i) out += (i ? "," : "") + h[i];
  out += "\n";
  for (const StateWithCovariance& r : rows) {
    const NavState& x = r.x;
    out += format_ns_as_seconds(x.t);
    for (double v : {x.p.x(), x.p.y(), x.p.z(), x.q.x(), x.q.y(), x.q.z(), x.q.w(), x.v.x(), x.v.y(), x.v.z(),
                     x.bg.x(), x.bg.y(), x.bg.z(), x.ba.x(), x.ba.y(), x.ba.z()})
      out += fmt::format(",{:.17g}", v);
    for (int i = 0; i < kErrorDim; ++i)
      for (int j = i; j < kErrorDim; ++j) out += fmt::format(",{:.9g}", 0.5 * (r.P(i, j) + r.P(j, i)));
    out += "\n";
  }
  write_file_atomically(path, out);
}

std::vector<StateWithCovariance> read_state_covariance_csv(const std::filesystem::path& path) {
  const CsvTable table = read_csv_table(path);
  table.expect_header(header());
  std::vector<StateWithCovariance> out;
  out.reserve(table.rows.size());
  for (size_t k = 0; k < table.rows.size(); ++k) {
    const CsvTable::Row& row = table.rows[k];
    const auto t = parse_seconds_to_ns(row.cells[0]);
    if (!t)
      throw InputError(path, row.line, fmt::format("column {}: t is '{}', expected seconds", row.columns[0],
                                                   row.cells[0]));
    double v[kStateColumns];
    for (int i = 1; i < kStateColumns; ++i) v[i] = table.number(k, header()[i]);
    StateWithCovariance r;
    r.x.t = *t;
    r.x.p = Vec3(v[1], v[2], v[3]);
    r.x.q = Quat(v[7], v[4], v[5], v[6]);
    if (std::abs(r.x.q.norm() - 1.0) > 1e-3)
      throw InputError(path, row.line, fmt::format("column {}: quaternion norm {} is not 1", row.columns[4],
                                                   r.x.q.norm()));
    r.x.q.normalize();
    r.x.v = Vec3(v[8], v[9], v[10]);
    r.x.bg = Vec3(v[11], v[12], v[13]);
    r.x.ba = Vec3(v[14], v[15], v[16]);
    size_t c = kStateColumns;
    for (int i = 0; i < kErrorDim; ++i)
      for (int j = i; j < kErrorDim; ++j, ++c) r.P(i, j) = r.P(j, i) = table.number(k, header()[c]);
    for (int i = 0; i < kErrorDim; ++i)
      if (r.P(i, i) < 0) {
        const std::string name = fmt::format("c_{}_{}", i, i);
        throw InputError(path, row.line,
                         fmt::format("column {}: variance {} is negative", row.columns[table.column(name)], name));
      }
    if (!out.empty() && r.x.t <= out.back().x.t)
      throw InputError(path, row.line, "stamps must increase strictly (" + row.cells[0] + " after " +
                                           format_ns_as_seconds(out.back().x.t) + ")");
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace vinav
