// Range rules of option structs, written once: IsValid checks each field and names the one that breaks its rule.
#pragma once

#include <limits>
#include <string>

namespace vinav {

/// The interval a number must lie in, each end open or closed; describe() words it for error messages.
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Bounds any() { return {}; }
  static Bounds closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Bounds open(double lo, double hi) { return {lo, hi, true, true}; }
  static Bounds at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Bounds greater_than(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
  static Bounds less_than(double hi) { return {-std::numeric_limits<double>::infinity(), hi, false, true}; }
  static Bounds positive() { return greater_than(0.0); }
  static Bounds negative() { return less_than(0.0); }
  static Bounds non_negative() { return at_least(0.0); }
  /// (lo, hi]: e.g. a ratio that must be > 0 and may be 1.
  static Bounds open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  /// [lo, hi): e.g. a fraction that may be 0 and must stay below 1.
  static Bounds closed_open(double lo, double hi) { return {lo, hi, false, true}; }

  bool contains(double v) const;
  /// "in [0, 1]", "> 0", ">= 0.5", "in (0, 1]", "" for any().
  std::string describe() const;
};

/// Checks the fields of an options struct in order and keeps the first broken rule as "<field>: <reason>", the
/// field spelt as its config key. A member struct's own reason gets the member's key in front ("fading.rho: ..."),
/// so eval/config reports any of them at the line of the key (a dotted path below the section it read).
/// After the first failure the remaining checks do nothing.
///
///   bool FadingOptions::IsValid(std::string* error) const {
///     return FieldCheck(error).number("rho", rho, Bounds::open(0, 1)).number("beta", beta, Bounds::non_negative()).ok();
///   }
class FieldCheck {
 public:
  explicit FieldCheck(std::string* error) : error_(error) {}

  /// A finite number inside bounds: "<field>: expected a number <bounds>[ (<note>)], got <v>".
  FieldCheck& number(const char* field, double v, const Bounds& bounds, const char* note = nullptr);
  /// An integer in [min, max]: "<field>: expected an integer in [min, max], got <v>".
  FieldCheck& integer(const char* field, long long v, long long min,
                      long long max = std::numeric_limits<long long>::max());
  /// Any other rule on a field (one that involves other fields): "<field>: <what>" unless holds.
  FieldCheck& rule(const char* field, bool holds, const std::string& what);
  /// A member's own IsValid, its reason under the member's key: "<key>.<field>: ..." (or "<key>: <reason>");
  /// key "" for a member whose fields are keys of this struct itself.
  template <typename T>
  FieldCheck& member(const char* key, const T& m) {
    if (!ok_) return *this;
    std::string why;
    if (!m.IsValid(&why)) fail_member(key, why);
    return *this;
  }

  bool ok() const { return ok_; }

 private:
  void fail(const std::string& reason);
  void fail_member(const char* key, const std::string& why);

  std::string* error_;
  bool ok_ = true;
};

}  // namespace vinav
