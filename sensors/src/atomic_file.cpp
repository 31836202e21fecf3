// write_file_atomically: temp file in the same folder, flushed, then renamed over the target.
#include "vinav/sensors/atomic_file.h"

#include <fstream>

#include "vinav/sensors/errors.h"

namespace vinav {

void write_file_atomically(const std::filesystem::path& path, const std::string& contents) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, 0, "cannot open for writing");
    out << contents;
    out.flush();
    if (!out) throw InputError(path, 0, "write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path, 0, "rename from temporary file failed: " + ec.message());
}

}  // namespace vinav
