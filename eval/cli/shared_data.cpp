// Where the real data folder (../shared/data) and its parts are, for the subcommands that read it.
#include "shared_data.h"

#include <cstdlib>
#include <vector>

#include "vinav/sensors/errors.h"

namespace vinav::cli {

std::filesystem::path find_data_dir(const std::string& given, const std::string& sub) {
  namespace fs = std::filesystem;
  if (!given.empty()) return given;
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("VINAV_SHARED_DATA")) candidates.push_back(fs::path(env) / sub);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back(exe.parent_path().parent_path().parent_path() / "shared" / "data" / sub);
  candidates.push_back(fs::path("..") / "shared" / "data" / sub);
  for (const auto& c : candidates)
    if (fs::is_directory(c, ec)) return c.lexically_normal();
  std::string tried;
  for (const auto& c : candidates) tried += " " + c.string();
  throw InputError(sub, 0, "data folder not found (tried:" + tried + "); pass it with --data / --tables");
}

}  // namespace vinav::cli
