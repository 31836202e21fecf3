// Atomic file writes (temp + rename) for every output of a run folder.
#pragma once

#include <filesystem>
#include <string>

namespace vinav {

/// Writes contents to path via a temporary file in the same folder and a rename; throws InputError on failure.
void write_file_atomically(const std::filesystem::path& path, const std::string& contents);

}  // namespace vinav
