// InputError: the "file:line: what" message format used by every reader.
#include "vinav/sensors/errors.h"

namespace vinav {
namespace {
std::string compose(const std::filesystem::path& file, int line, const std::string& what) {
  std::string s = file.string();
  if (line > 0) s += ":" + std::to_string(line);
  return s + ": " + what;
}
}  // namespace

InputError::InputError(std::filesystem::path file, int line, const std::string& what)
    : std::runtime_error(compose(file, line, what)), file_(std::move(file)), line_(line), detail_(what) {}

}  // namespace vinav
