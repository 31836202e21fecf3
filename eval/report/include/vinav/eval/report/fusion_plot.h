// Plots of a fusion run (filter.png): what a reader of filter.csv would otherwise plot by hand.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vinav/estimation/fusion.h"

namespace vinav {

/// filter.png of a run: NIS per epoch (log scale) with the 95 % band of χ²(dof), the fading factors, the position
/// sigmas, against time since the first epoch. Writes nothing when no epoch had a measurement.
void plot_filter_epochs(const std::filesystem::path& png, const std::vector<EpochReport>& epochs,
                        const std::string& title);

}  // namespace vinav
