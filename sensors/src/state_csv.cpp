// 17-column state CSV reader (t[ns], p, q w-first, v, b_g, b_a).
#include "vinav/sensors/state_csv.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

namespace vinav {

std::vector<StateRecord> read_state_csv(const std::filesystem::path& path, const BadRecordPolicy& policy,
                                        SkipReport* skipped) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, 0, "file not found (or not a file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open for reading");
  std::vector<StateRecord> out;
  std::string line;
  int line_no = 0;
  SkipReport local;
  SkipReport& skip = skipped ? *skipped : local;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    auto bad = [&](int column, const std::string& what) {
      const std::string msg = "column " + std::to_string(column) + ": " + what;
      if (!policy.skip_bad) throw InputError(path, line_no, msg);
      skip.add(path.string() + ":" + std::to_string(line_no) + ": " + msg);
    };
    double vals[17];
    long long stamp = 0;
    int n = 0;
    size_t pos = 0;
    bool ok = true;
    while (ok && n < 17 && pos <= line.size()) {
      size_t end = line.find(',', pos);
      if (end == std::string::npos) end = line.size();
      std::string field = line.substr(pos, end - pos);
      const int column = static_cast<int>(pos) + 1;
      const size_t a = field.find_first_not_of(" \t"), b = field.find_last_not_of(" \t");
      field = a == std::string::npos ? "" : field.substr(a, b - a + 1);
      char* e = nullptr;
      errno = 0;
      if (n == 0) {
        stamp = std::strtoll(field.c_str(), &e, 10);
        if (field.empty() || *e != '\0' || errno == ERANGE) {
          bad(column, "expected an integer stamp in ns, got '" + field + "'");
          ok = false;
        }
        vals[0] = 0;
      } else {
        vals[n] = std::strtod(field.c_str(), &e);
        if (field.empty() || *e != '\0' || !std::isfinite(vals[n])) {
          bad(column, "expected a finite number, got '" + field + "'");
          ok = false;
        }
      }
      ++n;
      pos = end + 1;
      if (end == line.size()) break;
    }
    if (!ok) continue;
    if (n != 17 || pos < line.size()) {
      bad(1, "expected 17 comma-separated fields (t,px,py,pz,qw,qx,qy,qz,vx,vy,vz,bwx,bwy,bwz,bax,bay,baz)");
      continue;
    }
    StateRecord r;
    r.t = stamp;
    r.p = Eigen::Vector3d(vals[1], vals[2], vals[3]);
    r.q = Eigen::Quaterniond(vals[4], vals[5], vals[6], vals[7]);
    const double norm = r.q.norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      bad(5, "quaternion norm " + std::to_string(norm) + " is not 1");
      continue;
    }
    r.q.normalize();
    r.v = Eigen::Vector3d(vals[8], vals[9], vals[10]);
    r.bg = Eigen::Vector3d(vals[11], vals[12], vals[13]);
    r.ba = Eigen::Vector3d(vals[14], vals[15], vals[16]);
    if (!out.empty() && r.t <= out.back().t) {
      bad(1, "stamp " + std::to_string(r.t) + " not after the previous row's " + std::to_string(out.back().t));
      continue;
    }
    out.push_back(r);
  }
  if (out.empty()) throw InputError(path, 0, "no state rows");
  return out;
}

std::optional<StateRecord> nearest_state(const std::vector<StateRecord>& s, Timestamp t, Timestamp max_dt_ns) {
  if (s.empty()) return std::nullopt;
  auto it = std::lower_bound(s.begin(), s.end(), t, [](const StateRecord& r, Timestamp x) { return r.t < x; });
  const StateRecord* best = nullptr;
  if (it != s.end()) best = &*it;
  if (it != s.begin() && (!best || t - std::prev(it)->t < best->t - t)) best = &*std::prev(it);
  if (!best || std::llabs(best->t - t) > max_dt_ns) return std::nullopt;
  return *best;
}

}  // namespace vinav
