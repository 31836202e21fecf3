// associate_stamps: TUM associate.py's greedy one-to-one matching, with the script's double arithmetic.
#include "vinav/sensors/association.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <tuple>

namespace vinav {

std::vector<std::pair<int, int>> associate_stamps(const std::vector<double>& a, const std::vector<double>& b,
                                                  double offset, double max_difference) {
  if (!std::isfinite(offset) || !std::isfinite(max_difference) || max_difference < 0.0)
    throw std::invalid_argument("associate_stamps: offset and max_difference must be finite, max_difference >= 0");
  // b sorted by value (index order kept for equal values), so each a only scans the window near a - offset.
  for (double x : b)
    if (!std::isfinite(x)) throw std::invalid_argument("associate_stamps: non-finite stamp in b");
  std::vector<int> b_order(b.size());
  std::iota(b_order.begin(), b_order.end(), 0);
  std::stable_sort(b_order.begin(), b_order.end(), [&](int x, int y) { return b[x] < b[y]; });
  std::vector<double> b_sorted(b.size());
  for (size_t k = 0; k < b.size(); ++k) b_sorted[k] = b[b_order[k]];

  struct Candidate {
    double diff;
    int ia, ib;
  };
  std::vector<Candidate> candidates;
  // The window is widened by a margin so that rounding in (b + offset) cannot hide a pair; the exact test below is
  // the script's: abs(a - (b + offset)) < max_difference.
  const double margin = 1e-6 + 4.0 * max_difference;
  for (size_t ia = 0; ia < a.size(); ++ia) {
    if (!std::isfinite(a[ia])) throw std::invalid_argument("associate_stamps: non-finite stamp in a");
    const double centre = a[ia] - offset;
    auto lo = std::lower_bound(b_sorted.begin(), b_sorted.end(), centre - max_difference - margin);
    for (auto it = lo; it != b_sorted.end() && *it <= centre + max_difference + margin; ++it) {
      const int ib = b_order[it - b_sorted.begin()];
      const double diff = std::abs(a[ia] - (b[ib] + offset));
      if (diff < max_difference) candidates.push_back({diff, static_cast<int>(ia), ib});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [&](const Candidate& x, const Candidate& y) {
    return std::make_tuple(x.diff, a[x.ia], b[x.ib], x.ia, x.ib) < std::make_tuple(y.diff, a[y.ia], b[y.ib], y.ia, y.ib);
  });
  std::vector<char> used_a(a.size(), 0), used_b(b.size(), 0);
  std::vector<std::pair<int, int>> out;
  for (const Candidate& c : candidates) {
    if (used_a[c.ia] || used_b[c.ib]) continue;
    used_a[c.ia] = used_b[c.ib] = 1;
    out.emplace_back(c.ia, c.ib);
  }
  std::sort(out.begin(), out.end(), [&](const std::pair<int, int>& x, const std::pair<int, int>& y) {
    return std::make_pair(a[x.first], x.first) < std::make_pair(a[y.first], y.first);
  });
  return out;
}

}  // namespace vinav
