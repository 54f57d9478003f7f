#include "rpn/base/files.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace rpn {

std::filesystem::path temp_path_for(const std::filesystem::path& path) {
  return path.parent_path() / fmt::format(".{}.tmp.{}", path.filename().string(), getpid());
}

Status commit_atomic(const std::filesystem::path& temp, const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    return Error{fmt::format("cannot move '{}' into place: {}", path.string(), ec.message())};
  }
  return {};
}

Status write_file_atomic(const std::filesystem::path& path, std::string_view contents) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) {
    return Error{fmt::format("cannot create directory '{}': {}", path.parent_path().string(),
                             ec.message())};
  }
  const auto temp = temp_path_for(path);
  FILE* f = std::fopen(temp.c_str(), "wb");
  if (f == nullptr) {
    return Error{fmt::format("cannot write '{}': {}", path.string(), std::strerror(errno))};
  }
  const bool written = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size();
  const bool flushed = std::fflush(f) == 0 && fsync(fileno(f)) == 0;
  std::fclose(f);
  if (!written || !flushed) {
    std::filesystem::remove(temp, ec);
    return Error{fmt::format("cannot write '{}': disk full or I/O error", path.string())};
  }
  return commit_atomic(temp, path);
}

Result<std::string> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{fmt::format("cannot open '{}'", path.string())};
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace rpn
