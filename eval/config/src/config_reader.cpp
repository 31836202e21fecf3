// ConfigReader: yaml-cpp maps read with type, range and unknown-key checks; errors carry file, line and key.
#include "vinav/eval/config/config_reader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace vinav {
namespace {

/// 1-based line of a node, or -1 when yaml-cpp has no mark for it (e.g. an implicit null).
int mark_line(const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? m.line + 1 : -1;
}

/// How a value is shown after "got": the scalar text (shortened), or its kind.
std::string show(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar: {
      std::string s = node.Scalar();
      if (s.size() > 40) s = s.substr(0, 37) + "...";
      const bool quoted = node.Tag() == "!";
      return (quoted ? "the quoted string '" : "'") + s + "'";
    }
    default:
      return "an undefined value";
  }
}

bool plain_scalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "!"; }

/// Parses a whole plain scalar as a double (YAML forms: 1, -2.5, +3e-4, .5; also .inf/.nan, rejected later).
bool parse_double(const std::string& text, double& out) {
  std::string s = text;
  if (s == ".inf" || s == ".Inf" || s == ".INF" || s == "+.inf" || s == "+.Inf" || s == "+.INF") {
    out = std::numeric_limits<double>::infinity();
    return true;
  }
  if (s == "-.inf" || s == "-.Inf" || s == "-.INF") {
    out = -std::numeric_limits<double>::infinity();
    return true;
  }
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  if (s.empty()) return false;
  // from_chars rejects a leading '.', which YAML allows (".5"); normalise to "0.5".
  if (s[0] == '.') s.insert(0, "0");
  if (s.size() > 1 && s[0] == '-' && s[1] == '.') s.insert(1, "0");
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out, std::chars_format::general);
  return r.ec == std::errc() && r.ptr == end;
}

bool parse_integer(const std::string& text, long long& out) {
  std::string s = text;
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out, 10);
  return r.ec == std::errc() && r.ptr == end;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string join_quoted(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", '" : "'") + v[i] + "'";
  return s;
}

}  // namespace

struct ConfigReader::Entry {
  std::string key;
  YAML::Node key_node, value;
  int line = 0;        ///< 1-based line of the key
  bool known = false;  ///< asked for by a get/require/section/accept
};

ConfigReader::ConfigReader(ConfigReader&&) noexcept = default;
ConfigReader& ConfigReader::operator=(ConfigReader&&) noexcept = default;
ConfigReader::~ConfigReader() = default;

ConfigReader::ConfigReader(YAML::Node map, std::filesystem::path file, std::string prefix, int line)
    : file_(std::move(file)), prefix_(std::move(prefix)), line_(line), is_map_(map.IsMap()) {
  // The entries hold the nodes (yaml-cpp nodes share their document), so the map itself need not be kept.
  if (!map.IsDefined() || map.IsNull()) return;  // an absent section: empty
  for (auto it = map.begin(); it != map.end(); ++it) {
    Entry e;
    e.key_node = it->first;
    e.value = it->second;
    e.line = std::max(mark_line(e.key_node), 0);
    if (!e.key_node.IsScalar())
      throw InputError(file_, e.line, (prefix_.empty() ? std::string("the top level") : "key '" + prefix_ + "'") +
                                          ": keys must be plain names, got " + show(e.key_node));
    e.key = e.key_node.Scalar();
    if (const Entry* first = find(e.key))
      throw InputError(file_, e.line, "key '" + full_key(e.key) + "': given twice (first on line " +
                                          std::to_string(first->line) + ")");
    entries_.push_back(std::move(e));
  }
}

ConfigReader ConfigReader::parse(const std::string& text, const std::filesystem::path& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    const std::string where = e.mark.column >= 0 ? " at column " + std::to_string(e.mark.column + 1) : "";
    throw InputError(file, line, "YAML syntax error" + where + ": " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull())
    throw InputError(file, 0, "the file is empty; expected a map of keys (key: value lines)");
  if (!root.IsMap())
    throw InputError(file, std::max(mark_line(root), 0),
                     "the top level must be a map of keys (key: value lines), got " + show(root));
  return ConfigReader(root, file, "", 0);
}

ConfigReader ConfigReader::open(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw InputError(file, 0, "config file not found");
  if (std::filesystem::is_directory(file, ec)) throw InputError(file, 0, "is a folder, expected a YAML config file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, 0, "cannot open the config file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(file, 0, "read error");
  return parse(text.str(), file);
}

std::string ConfigReader::full_key(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

ConfigReader::Entry* ConfigReader::find(const std::string& key) {
  for (Entry& e : entries_)
    if (e.key == key) return &e;
  return nullptr;
}

const ConfigReader::Entry* ConfigReader::find(const std::string& key) const {
  for (const Entry& e : entries_)
    if (e.key == key) return &e;
  return nullptr;
}

int ConfigReader::line(const std::string& key) const {
  const Entry* e = find(key);
  return e ? e->line : line_;
}

bool ConfigReader::has(const std::string& key) const { return find(key) != nullptr; }
bool ConfigReader::is_map(const std::string& key) const {
  const Entry* e = find(key);
  return e && e->value.IsMap();
}
bool ConfigReader::is_scalar(const std::string& key) const {
  const Entry* e = find(key);
  return e && e->value.IsScalar();
}
bool ConfigReader::is_sequence(const std::string& key) const {
  const Entry* e = find(key);
  return e && e->value.IsSequence();
}

void ConfigReader::accept(const std::string& key) {
  if (Entry* e = find(key)) e->known = true;
}

void ConfigReader::fail(const std::string& key, const std::string& what) const {
  throw InputError(file_, line(key), "key '" + full_key(key) + "': " + what);
}

ConfigReader::Entry* ConfigReader::lookup(const std::string& key) {
  Entry* e = find(key);
  if (e) {
    e->known = true;
  } else if (std::find(absent_.begin(), absent_.end(), key) == absent_.end()) {
    absent_.push_back(key);
  }
  return e;
}

void ConfigReader::require_present(const std::string& key) {
  if (!find(key)) {
    const std::string where = prefix_.empty() ? std::string() : " in section '" + prefix_ + "'";
    throw InputError(file_, line_, "missing required key '" + full_key(key) + "'" + where);
  }
}

bool ConfigReader::get(const std::string& key, double& out, const Bounds& bounds) {
  Entry* e = lookup(key);
  if (!e) return false;
  const std::string range = bounds.describe();
  const std::string expected = "expected a number" + (range.empty() ? std::string() : " " + range);
  double v = 0.0;
  if (!plain_scalar(e->value) || !parse_double(e->value.Scalar(), v)) fail(key, expected + ", got " + show(e->value));
  if (!std::isfinite(v)) fail(key, expected + ", got " + show(e->value) + " (values must be finite)");
  if (!bounds.contains(v)) fail(key, expected + ", got " + show(e->value));
  out = v;
  return true;
}

bool ConfigReader::get(const std::string& key, float& out, const Bounds& bounds) {
  double v = out;
  Bounds b = bounds;
  // A finite double may still overflow a float.
  b.lo = std::max(b.lo, -static_cast<double>(std::numeric_limits<float>::max()));
  b.hi = std::min(b.hi, static_cast<double>(std::numeric_limits<float>::max()));
  if (!get(key, v, b)) return false;
  out = static_cast<float>(v);
  return true;
}

bool ConfigReader::get_integer(const std::string& key, long long& out, long long min, long long max) {
  Entry* e = lookup(key);
  if (!e) return false;
  std::string expected = "expected an integer";
  if (min > std::numeric_limits<int>::min() && max < std::numeric_limits<int>::max())
    expected += " in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  else if (min > std::numeric_limits<int>::min())
    expected += " >= " + std::to_string(min);
  else if (max < std::numeric_limits<int>::max())
    expected += " <= " + std::to_string(max);
  long long v = 0;
  if (!plain_scalar(e->value) || !parse_integer(e->value.Scalar(), v) || v < min || v > max)
    fail(key, expected + ", got " + show(e->value));
  out = v;
  return true;
}

bool ConfigReader::get(const std::string& key, bool& out) {
  Entry* e = lookup(key);
  if (!e) return false;
  const std::string s = e->value.IsScalar() ? e->value.Scalar() : std::string();
  if (plain_scalar(e->value) && (s == "true" || s == "True" || s == "TRUE")) {
    out = true;
  } else if (plain_scalar(e->value) && (s == "false" || s == "False" || s == "FALSE")) {
    out = false;
  } else {
    fail(key, "expected true or false, got " + show(e->value));
  }
  return true;
}

bool ConfigReader::get_name(const std::string& key, std::string& out, const std::vector<std::string>& names) {
  Entry* e = lookup(key);
  if (!e) return false;
  const std::string expected = names.empty() ? "expected a string" : "expected one of " + join_quoted(names);
  if (!e->value.IsScalar()) fail(key, expected + ", got " + show(e->value));
  const std::string& s = e->value.Scalar();
  if (!names.empty() && std::find(names.begin(), names.end(), s) == names.end())
    fail(key, expected + ", got " + show(e->value));
  out = s;
  return true;
}

bool ConfigReader::get(const std::string& key, std::string& out, const std::vector<std::string>& allowed) {
  return get_name(key, out, allowed);
}

bool ConfigReader::get_path(const std::string& key, std::filesystem::path& out) {
  std::string s;
  if (!get_name(key, s, {})) return false;
  if (s.empty()) fail(key, "expected a file path, got an empty string");
  std::filesystem::path p(s);
  if (p.is_relative()) p = file_.parent_path() / p;
  out = p.lexically_normal();
  return true;
}

bool ConfigReader::get_vector(const std::string& key, std::vector<double>& out, const Bounds& bounds,
                              std::size_t min_size, std::size_t max_size) {
  Entry* e = lookup(key);
  if (!e) return false;
  std::string count;
  if (min_size == max_size)
    count = std::to_string(min_size);
  else if (max_size == std::numeric_limits<std::size_t>::max())
    count = "at least " + std::to_string(min_size);
  else
    count = std::to_string(min_size) + " to " + std::to_string(max_size);
  const std::string range = bounds.describe();
  const std::string expected =
      "expected a list of " + count + " numbers" + (range.empty() ? std::string() : " " + range);
  if (!e->value.IsSequence()) fail(key, expected + ", got " + show(e->value));
  const std::size_t n = e->value.size();
  if (n < min_size || n > max_size) fail(key, expected + ", got a list of " + std::to_string(n));
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = item_number(e->value[i], full_key(key) + "[" + std::to_string(i) + "]", e->line, bounds);
  out = std::move(v);
  return true;
}

double ConfigReader::item_number(const YAML::Node& item, const std::string& name, int fallback_line,
                                 const Bounds& bounds) const {
  const int item_line = mark_line(item) > 0 ? mark_line(item) : fallback_line;
  const std::string range = bounds.describe();
  const std::string prefix = "key '" + name + "': expected a number" + (range.empty() ? std::string() : " " + range);
  double v = 0.0;
  if (!plain_scalar(item) || !parse_double(item.Scalar(), v))
    throw InputError(file_, item_line, prefix + ", got " + show(item));
  if (!std::isfinite(v))
    throw InputError(file_, item_line, prefix + ", got " + show(item) + " (values must be finite)");
  if (!bounds.contains(v)) throw InputError(file_, item_line, prefix + ", got " + show(item));
  return v;
}

bool ConfigReader::get_matrix(const std::string& key, Eigen::MatrixXd& out, int rows, int cols,
                              const Bounds& bounds) {
  Entry* e = lookup(key);
  if (!e) return false;
  const std::string expected = "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix as " +
                               std::to_string(rows) + " lists of " + std::to_string(cols) + " numbers";
  if (!e->value.IsSequence()) fail(key, expected + ", got " + show(e->value));
  if (static_cast<int>(e->value.size()) != rows)
    fail(key, expected + ", got a list of " + std::to_string(e->value.size()));
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    const YAML::Node row = e->value[i];
    const int row_line = mark_line(row) > 0 ? mark_line(row) : e->line;
    const std::string row_name = full_key(key) + "[" + std::to_string(i) + "]";
    if (!row.IsSequence() || static_cast<int>(row.size()) != cols)
      throw InputError(file_, row_line, "key '" + row_name + "': " + expected + "; row " + std::to_string(i) +
                                            " is " + (row.IsSequence() ? "a list of " + std::to_string(row.size())
                                                                       : show(row)));
    for (int j = 0; j < cols; ++j)
      m(i, j) = item_number(row[j], row_name + "[" + std::to_string(j) + "]", row_line, bounds);
  }
  out = m;
  return true;
}

ConfigReader& ConfigReader::section(const std::string& key) {
  for (auto& s : sections_)
    if (s.first == key) return *s.second;
  Entry* e = lookup(key);
  YAML::Node node;  // undefined: an absent section
  int line = line_;
  if (e) {
    if (!e->value.IsMap()) fail(key, "expected a map of keys (a section), got " + show(e->value));
    node = e->value;
    line = e->line;
  }
  sections_.emplace_back(key, std::unique_ptr<ConfigReader>(new ConfigReader(node, file_, full_key(key), line)));
  return *sections_.back().second;
}

ConfigReader& ConfigReader::require_section(const std::string& key) {
  require_present(key);
  return section(key);
}

void ConfigReader::collect_unknown(std::vector<std::pair<std::string, int>>* unknown,
                                   std::vector<std::string>* known) const {
  for (const Entry& e : entries_) {
    if (e.known)
      known->push_back(full_key(e.key));
    else
      unknown->emplace_back(full_key(e.key), e.line);
  }
  for (const std::string& a : absent_) known->push_back(full_key(a));
  for (const auto& s : sections_) s.second->collect_unknown(unknown, known);
}

void ConfigReader::finish() const {
  std::vector<std::pair<std::string, int>> unknown;
  std::vector<std::string> known;
  collect_unknown(&unknown, &known);
  if (unknown.empty()) return;
  std::sort(unknown.begin(), unknown.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  const std::string& first = unknown.front().first;
  std::string msg = "unknown key '" + first + "'";
  // Suggest the nearest known key of the same section when it is a plausible typo.
  const std::string section = first.substr(0, first.rfind('.') == std::string::npos ? 0 : first.rfind('.') + 1);
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const std::string& k : known) {
    if (k.compare(0, section.size(), section) != 0 || k.find('.', section.size()) != std::string::npos) continue;
    const std::size_t d = edit_distance(k, first);
    if (d < best_d) best_d = d, best = k;
  }
  const std::size_t bare = first.size() - section.size();  // length of the key without its section
  if (!best.empty() && best_d < bare && best_d <= std::max<std::size_t>(1, bare / 3))
    msg += " (did you mean '" + best + "'?)";
  if (unknown.size() > 1) {
    msg += "; also unknown:";
    for (std::size_t i = 1; i < unknown.size(); ++i)
      msg += (i > 1 ? ", '" : " '") + unknown[i].first + "' (line " + std::to_string(unknown[i].second) + ")";
  }
  throw InputError(file_, unknown.front().second, msg);
}

void ConfigReader::collect_absent(std::vector<std::string>* out) const {
  for (const std::string& a : absent_) out->push_back(full_key(a));
  for (const auto& s : sections_) s.second->collect_absent(out);
}

std::vector<std::string> ConfigReader::absent_keys() const {
  std::vector<std::string> out;
  collect_absent(&out);
  return out;
}

void ConfigReader::reject(const std::string& what, const std::string& reason) const {
  const std::size_t colon = reason.find(": ");
  if (colon != std::string::npos) {
    // Walk the dotted path down the sections read so far; report at the key when it is present.
    std::string path = reason.substr(0, colon);
    const ConfigReader* map = this;
    for (std::size_t dot = path.find('.'); map && dot != std::string::npos; dot = path.find('.')) {
      const std::string head = path.substr(0, dot);
      const ConfigReader* next = nullptr;
      for (const auto& s : map->sections_)
        if (s.first == head) next = s.second.get();
      map = next;
      path.erase(0, dot + 1);
    }
    if (map && map->has(path)) map->fail(path, reason.substr(colon + 2));
    // The key is absent (a rule across keys, broken by a default): at the deepest section of the path given.
    if (map && map != this && map->is_map_)
      throw InputError(file_, map->line_, "invalid section '" + map->prefix_ + "': " + path + ": " + reason.substr(colon + 2));
  }
  throw InputError(file_, line(""), "invalid " + what + ": " + reason);
}

}  // namespace vinav
