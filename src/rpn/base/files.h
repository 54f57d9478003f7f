#pragma once
// Atomic file output: write to "<path>.tmp.<pid>" in the same directory, flush, then rename over
// the target, so a reader never sees a half-written file and an interrupted job leaves no
// truncated result behind.

#include <filesystem>
#include <string>
#include <string_view>

#include "rpn/base/result.h"

namespace rpn {

// Writes `contents` to `path` atomically. Creates missing parent directories.
Status write_file_atomic(const std::filesystem::path& path, std::string_view contents);

// Reads a whole file.
Result<std::string> read_file(const std::filesystem::path& path);

// A temporary sibling path for `path`, unique to this process, for writers that need a real file
// (HDF5). Call commit_atomic() to move it into place.
std::filesystem::path temp_path_for(const std::filesystem::path& path);
Status commit_atomic(const std::filesystem::path& temp, const std::filesystem::path& path);

}  // namespace rpn
