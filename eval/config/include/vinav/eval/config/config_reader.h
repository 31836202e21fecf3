// Validated reading of YAML config files: typed values with ranges, errors naming file, line and key, unknown keys.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "vinav/sensors/errors.h"
#include "vinav/sensors/field_check.h"

namespace YAML {
class Node;  // yaml-cpp stays private to vinav_config: only config_reader.cpp sees its header
}

namespace vinav {

/// One YAML map of a config file, read key by key with validation.
///
/// Every value must be finite and of the asked type; numbers are checked against Bounds, strings against a list of
/// allowed values. `get` reads an optional key: when the key is absent the output keeps its value (the struct
/// default), so a file only needs the keys it changes. `require` reads a key that must be present. A quoted scalar
/// ("1.5") is a string, never a number or a bool; booleans are exactly true or false. After reading, `finish()`
/// rejects every key of the file that nothing asked for (a misspelt key is an error, not a silently ignored line).
/// Errors are InputError(file, line, "key 'a.b': expected ..., got '...'") with 1-based lines from yaml-cpp's marks.
///
/// Sections are nested readers owned by their parent; `finish()` checks the whole tree.
/// Usage:
///   auto r = ConfigReader::open("config/pipelines/default.yaml");
///   r.get("rate_hz", imu.rate_hz, Bounds::positive());
///   ConfigReader& fe = r.section("frontend");
///   fe.get("ratio", opt.ratio, Bounds::open_closed(0, 1));
///   r.finish();
class ConfigReader {
 public:
  /// Reads and parses a file whose top level must be a map (an empty file is an error).
  /// Throws InputError for a missing or unreadable file and for YAML syntax errors (with yaml-cpp's line and column).
  static ConfigReader open(const std::filesystem::path& file);
  /// Parses YAML text; `file` names it in messages and is the base for relative paths (get_path).
  static ConfigReader parse(const std::string& text, const std::filesystem::path& file);

  ConfigReader(ConfigReader&&) noexcept;
  ConfigReader& operator=(ConfigReader&&) noexcept;
  ConfigReader(const ConfigReader&) = delete;
  ConfigReader& operator=(const ConfigReader&) = delete;
  ~ConfigReader();

  const std::filesystem::path& file() const { return file_; }
  /// The dotted path of this map ("" at the top level, "frontend", "vo.keyframe").
  const std::string& prefix() const { return prefix_; }
  /// "prefix.key", or key at the top level.
  std::string full_key(const std::string& key) const;
  /// 1-based line of the key (of the map itself when the key is absent; 0 = the whole file).
  int line(const std::string& key) const;

  bool has(const std::string& key) const;
  bool is_map(const std::string& key) const;
  bool is_scalar(const std::string& key) const;
  bool is_sequence(const std::string& key) const;
  /// Marks a key as known without reading it (e.g. a key another reader of the same map handles).
  void accept(const std::string& key);

  // Optional keys: return true when the key is present (and read), false when absent (out unchanged).
  bool get(const std::string& key, double& out, const Bounds& bounds = Bounds::any());
  bool get(const std::string& key, float& out, const Bounds& bounds = Bounds::any());
  bool get(const std::string& key, bool& out);
  /// allowed empty = any string; otherwise the value must be one of them.
  bool get(const std::string& key, std::string& out, const std::vector<std::string>& allowed = {});
  template <typename T, typename = std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>>>
  bool get(const std::string& key, T& out, long long min = static_cast<long long>(std::numeric_limits<T>::min()),
           long long max = max_as_long_long<T>());
  /// A string naming one of the enumerators: get_enum(key, opt.mode, {{"off", Mode::Off}, {"global", Mode::Global}}).
  template <typename E>
  bool get_enum(const std::string& key, E& out, const std::vector<std::pair<std::string, E>>& names);
  /// A file path; a relative path is taken relative to the folder of this config file. Must not be empty.
  bool get_path(const std::string& key, std::filesystem::path& out);
  /// A list of exactly N numbers.
  template <std::size_t N>
  bool get_array(const std::string& key, std::array<double, N>& out, const Bounds& bounds = Bounds::any());
  /// A list of numbers with min_size <= size <= max_size.
  bool get_vector(const std::string& key, std::vector<double>& out, const Bounds& bounds = Bounds::any(),
                  std::size_t min_size = 0, std::size_t max_size = std::numeric_limits<std::size_t>::max());
  /// A rows x cols matrix written as a list of `rows` lists of `cols` numbers ([[1, 0], [0, 1]] or one row a line).
  bool get_matrix(const std::string& key, Eigen::MatrixXd& out, int rows, int cols,
                  const Bounds& bounds = Bounds::any());

  // Required keys: as get, but an absent key is an error.
  template <typename... Args>
  void require(const std::string& key, Args&&... args) {
    require_present(key);
    get(key, std::forward<Args>(args)...);
  }
  template <typename E>
  void require_enum(const std::string& key, E& out, const std::vector<std::pair<std::string, E>>& names) {
    require_present(key);
    get_enum(key, out, names);
  }
  void require_path(const std::string& key, std::filesystem::path& out) {
    require_present(key);
    get_path(key, out);
  }
  void require_matrix(const std::string& key, Eigen::MatrixXd& out, int rows, int cols,
                      const Bounds& bounds = Bounds::any()) {
    require_present(key);
    get_matrix(key, out, rows, cols, bounds);
  }
  template <std::size_t N>
  void require_array(const std::string& key, std::array<double, N>& out, const Bounds& bounds = Bounds::any()) {
    require_present(key);
    get_array(key, out, bounds);
  }

  /// The nested map under key. An absent key gives an empty section (every get keeps its default); a key holding
  /// anything but a map is an error. Calling it twice returns the same reader.
  ConfigReader& section(const std::string& key);
  /// As section, but the key must be present.
  ConfigReader& require_section(const std::string& key);

  /// Throws InputError for the first key of this map, or of any section read from it, that nothing asked for;
  /// the message lists every unknown key with its line and suggests the nearest known key.
  void finish() const;
  /// Keys asked for (get/require/section) that were absent, dotted, in the order asked, sections included.
  std::vector<std::string> absent_keys() const;

  /// Throws InputError at the key's line: "key 'a.b': <what>".
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  /// Throws for a struct's IsValid reason. A reason "<key>: <what>" (FieldCheck's form; the key may be a dotted
  /// path through sections already read from this map) whose key is present is reported at that key's line as
  /// fail(key, what); an absent key under a section present at that section's line ("invalid section 'a.b': key:
  /// ..."); any other reason at this map's line as "invalid <what>: <reason>".
  [[noreturn]] void reject(const std::string& what, const std::string& reason) const;

 private:
  struct Entry;
  ConfigReader(YAML::Node map, std::filesystem::path file, std::string prefix, int line);
  template <typename T>
  static constexpr long long max_as_long_long() {
    if constexpr (sizeof(T) >= sizeof(long long) && std::is_unsigned_v<T>)
      return std::numeric_limits<long long>::max();
    else
      return static_cast<long long>(std::numeric_limits<T>::max());
  }

  Entry* find(const std::string& key);
  const Entry* find(const std::string& key) const;
  /// Finds the key, marks it known, records it when absent; nullptr when absent.
  Entry* lookup(const std::string& key);
  void require_present(const std::string& key);
  bool get_integer(const std::string& key, long long& out, long long min, long long max);
  bool get_name(const std::string& key, std::string& out, const std::vector<std::string>& names);
  /// Parses one list item as a number, or throws naming "key[index]" and the item's line.
  double item_number(const YAML::Node& item, const std::string& name, int fallback_line, const Bounds& bounds) const;
  void collect_unknown(std::vector<std::pair<std::string, int>>* unknown, std::vector<std::string>* known) const;
  void collect_absent(std::vector<std::string>* out) const;

  std::filesystem::path file_;
  std::string prefix_;
  int line_ = 0;  ///< of this map's key in the parent, 0 at the top level
  bool is_map_ = false;  ///< the file has this section as a map (false: absent)
  std::vector<Entry> entries_;  ///< in file order
  std::vector<std::string> absent_;
  std::vector<std::pair<std::string, std::unique_ptr<ConfigReader>>> sections_;
};

/// The struct's IsValid, reported through reader.reject(what, reason): the range rules live in IsValid only.
template <typename T>
void check_valid(const ConfigReader& reader, const T& value, const std::string& what) {
  std::string why;
  if (!value.IsValid(&why)) reader.reject(what, why);
}

template <typename T, typename>
bool ConfigReader::get(const std::string& key, T& out, long long min, long long max) {
  long long v = 0;
  if (!get_integer(key, v, min, max)) return false;
  out = static_cast<T>(v);
  return true;
}

template <typename E>
bool ConfigReader::get_enum(const std::string& key, E& out, const std::vector<std::pair<std::string, E>>& names) {
  std::vector<std::string> allowed;
  for (const auto& n : names) allowed.push_back(n.first);
  std::string s;
  if (!get_name(key, s, allowed)) return false;
  for (const auto& n : names)
    if (n.first == s) out = n.second;
  return true;
}

template <std::size_t N>
bool ConfigReader::get_array(const std::string& key, std::array<double, N>& out, const Bounds& bounds) {
  std::vector<double> v;
  if (!get_vector(key, v, bounds, N, N)) return false;
  for (std::size_t i = 0; i < N; ++i) out[i] = v[i];
  return true;
}

}  // namespace vinav
