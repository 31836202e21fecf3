// Internal helper of the `vinav` subcommands: where the real data folder (../shared/data) and its parts are.
#pragma once

#include <filesystem>
#include <string>

namespace vinav::cli {

/// A folder of the shared data: `given` when not empty, else $VINAV_SHARED_DATA/<sub>, else ../shared/data/<sub> next
/// to the checkout that built this executable (<checkout>/<build>/vinav), else ../shared/data/<sub> from the working
/// directory (sub may be empty: the data folder itself). Throws InputError listing what was tried.
std::filesystem::path find_data_dir(const std::string& given, const std::string& sub);

}  // namespace vinav::cli
