// Stamp association exactly as TUM's associate.py (greedy by smallest |Δt|, each stamp used once).
#pragma once

#include <utility>
#include <vector>

namespace vinav {

/// Indices (ia, ib) of pairs with |a - (b + offset)| < max_difference, taken greedily in ascending order of
/// (|Δ|, a, b) when both are unused, returned sorted by a. Stamps are the doubles the text parses to.
std::vector<std::pair<int, int>> associate_stamps(const std::vector<double>& a, const std::vector<double>& b,
                                                  double offset = 0.0, double max_difference = 0.02);

}  // namespace vinav
