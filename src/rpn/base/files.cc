#include "rpn/base/files.h"

#include <fcntl.h>
#include <sys/file.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "rpn/base/write_error.h"

namespace rpn {

namespace fs = std::filesystem;

namespace {

// Whether a process with this id runs (or exists under another user: EPERM).
bool process_alive(long pid) {
  if (pid <= 0) return false;
  return kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// An existing path that is not a regular file (symlinks followed): never replaced.
bool exists_not_regular(const fs::path& path, std::string* kind) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st) || fs::is_regular_file(st)) return false;
  *kind = fs::is_directory(st)        ? "a directory"
          : fs::is_character_file(st) ? "a character device"
          : fs::is_block_file(st)     ? "a block device"
          : fs::is_fifo(st)           ? "a FIFO"
          : fs::is_socket(st)         ? "a socket"
                                      : "not a regular file";
  return true;
}

// Creates `dir` (and parents) and a probe file in it (temp_path_for's name for `probe_target`,
// removed at once); the system's reason when either fails.
std::optional<std::string> cannot_create_in(const fs::path& dir, const fs::path& probe_target) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) return std::string("not a directory");
  fs::create_directories(dir, ec);
  if (ec) return ec.message();
  const fs::path probe = temp_path_for(dir / probe_target.filename());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return std::string(std::strerror(errno));
  ::close(fd);
  fs::remove(probe, ec);
  return std::nullopt;
}

}  // namespace

std::optional<TempName> parse_temp_name(std::string_view name) {
  constexpr std::string_view kMid = ".tmp.";
  if (name.size() < 2 || name[0] != '.') return std::nullopt;
  const size_t mid = name.rfind(kMid);
  if (mid == std::string_view::npos || mid < 2) return std::nullopt;
  const std::string_view digits = name.substr(mid + kMid.size());
  if (digits.empty() || digits.size() > 9) return std::nullopt;
  long pid = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return std::nullopt;
    pid = pid * 10 + (c - '0');
  }
  return TempName{std::string(name.substr(1, mid - 1)), pid};
}

int remove_stale_temps(const fs::path& path) {
  std::error_code ec;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const std::string target = path.filename().string();
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const auto t = parse_temp_name(entry.path().filename().string());
    if (t && t->target == target && t->pid != getpid() && !process_alive(t->pid) &&
        entry.is_regular_file(ec)) {
      stale.push_back(entry.path());
    }
  }
  int removed = 0;
  for (const auto& p : stale) removed += fs::remove(p, ec) ? 1 : 0;
  return removed;
}

fs::path temp_path_for(const fs::path& path) {
  remove_stale_temps(path);
  return path.parent_path() / fmt::format(".{}.tmp.{}", path.filename().string(), getpid());
}

Status check_output_file(const fs::path& path, bool force, std::string_view flag) {
  std::string kind;
  if (exists_not_regular(path, &kind)) {
    return Error{fmt::format("{} {}: is {}, not a regular file (never replaced)", flag,
                             path.string(), kind)};
  }
  std::error_code ec;
  if (!force && fs::exists(path, ec)) {
    return Error{fmt::format("{} {}: exists (use --force to overwrite)", flag, path.string())};
  }
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (const auto why = cannot_create_in(dir, path)) {
    return Error{fmt::format("{} {}: cannot write in '{}': {}", flag, path.string(), dir.string(),
                             *why)};
  }
  return ok_status();
}

Status check_output_directory(const fs::path& dir, std::string_view flag) {
  if (const auto why = cannot_create_in(dir, ".rpn-probe")) {
    return Error{fmt::format("{} {}: cannot write there: {}", flag, dir.string(), *why)};
  }
  return ok_status();
}

Status clear_owned_directory(const fs::path& dir,
                             const std::function<bool(std::string_view name)>& owned,
                             std::string_view flag) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (ec || !fs::exists(st)) return ok_status();
  if (!fs::is_directory(st)) {
    return Error{fmt::format("{} {}: exists and is not a directory", flag, dir.string())};
  }
  // Everything in `dir` must be ours before anything is removed.
  std::vector<fs::path> mine;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto temp = parse_temp_name(name);
    const bool ours = owned(name) || (temp && owned(temp->target));
    if (!ours || !entry.is_regular_file(ec) || entry.is_symlink(ec)) {
      return Error{
          fmt::format("{} {}: holds '{}', which rpn did not write there; --force only "
                      "removes rpn's own files (move it away first)",
                      flag, dir.string(), name)};
    }
    mine.push_back(entry.path());
  }
  if (ec) return Error{fmt::format("{} {}: cannot list: {}", flag, dir.string(), ec.message())};
  for (const auto& p : mine) {
    fs::remove(p, ec);
    if (ec) return Error{fmt::format("{} {}: cannot remove: {}", flag, p.string(), ec.message())};
  }
  return ok_status();
}

Status commit_atomic(const fs::path& temp, const fs::path& path) {
  std::error_code ec;
  std::string kind;
  if (exists_not_regular(path, &kind)) {
    fs::remove(temp, ec);
    return Error{fmt::format("cannot write '{}': it is {}, not a regular file (never replaced)",
                             path.string(), kind)};
  }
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
    return write_failure(fmt::format("'{}'", path.string()));
  }
  return commit_atomic(temp, path);
}

Status check_input_file(const std::filesystem::path& path) {
  std::string kind;
  if (exists_not_regular(path, &kind)) {
    return Error{fmt::format("cannot read '{}': it is {}, not a regular file", path.string(), kind)};
  }
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return Error{fmt::format("cannot read '{}': no such file", path.string())};
  }
  return ok_status();
}

Result<std::string> read_file(const std::filesystem::path& path) {
  RPN_RETURN_IF_ERROR(check_input_file(path));
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{fmt::format("cannot open '{}': {}", path.string(), std::strerror(errno))};
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Error{fmt::format("cannot read '{}'", path.string())};
  return ss.str();
}

Result<DirectoryLock> DirectoryLock::acquire(const std::filesystem::path& dir,
                                            std::string_view what) {
  const std::filesystem::path file = dir / ".rpn.lock";
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return Error{fmt::format("{}: {}", file.string(), std::strerror(errno))};
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd, buf, sizeof(buf) - 1, 0);
    ::close(fd);
    if (err != EWOULDBLOCK) return Error{fmt::format("{}: {}", file.string(), std::strerror(err))};
    std::string pid = n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string("?");
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    return Error{fmt::format("{} is in use by another {} (pid {}); wait for it or stop it first",
                             dir.string(), what, pid)};
  }
  const std::string pid = fmt::format("{}\n", static_cast<long>(::getpid()));
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int err = errno;
    ::close(fd);
    return Error{fmt::format("{}: {}", file.string(), std::strerror(err))};
  }
  return DirectoryLock(fd);
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

}  // namespace rpn
