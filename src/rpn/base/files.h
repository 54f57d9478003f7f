#pragma once
// Atomic file output: write to ".<name>.tmp.<pid>" in the same directory, flush, then rename over
// the target, so a reader never sees a half-written file and an interrupted job leaves no
// truncated result behind. Temporaries of processes that died (kill -9) are removed the next time
// the same target is written. Outputs that exist and are not regular files (device nodes, FIFOs,
// directories) are never replaced, and run directories are only ever cleared of files rpn wrote
// there (docs/decisions.md R-1).

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "rpn/base/result.h"

namespace rpn {

// Writes `contents` to `path` atomically. Creates missing parent directories.
Status write_file_atomic(const std::filesystem::path& path, std::string_view contents);

// Whether `path` can be opened as an input file: "cannot read '<path>': no such file" when it
// does not exist, "...: it is a directory, not a regular file" (a device node, FIFO, socket
// alike; symlinks followed) when it is not a regular file. Every reader of a named input
// (read_file, datasets, checkpoints) starts with it.
Status check_input_file(const std::filesystem::path& path);

// Reads a whole file (check_input_file first).
Result<std::string> read_file(const std::filesystem::path& path);

// A temporary sibling path for `path`, unique to this process, for writers that need a real file
// (HDF5). Call commit_atomic() to move it into place. Removes the temporaries for `path` that
// processes no longer running left behind (remove_stale_temps).
std::filesystem::path temp_path_for(const std::filesystem::path& path);
// Renames `temp` over `path`; refuses (and removes `temp`) when `path` exists and is not a
// regular file.
Status commit_atomic(const std::filesystem::path& temp, const std::filesystem::path& path);

// The file name `name` without its temporary suffix when it is one of temp_path_for's names
// (".<target>.tmp.<pid>"), with that pid; nullopt otherwise.
struct TempName {
  std::string target;
  long pid = 0;
};
std::optional<TempName> parse_temp_name(std::string_view name);
// Removes `path`'s temporaries whose process no longer runs; returns how many were removed.
int remove_stale_temps(const std::filesystem::path& path);

// Whether `path` may be written as an output file: an existing path that is not a regular file
// (a directory, device node, FIFO, socket; symlinks followed) is refused, an existing file is
// refused without `force`, and so is a directory the file cannot be created in (read-only, no
// permission; missing parents are created). Errors name `flag` ("--out") and the path. Commands
// call it before any work, so an unwritable output is an input error, not a failed job.
Status check_output_file(const std::filesystem::path& path, bool force,
                         std::string_view flag = "--out");

// Whether rpn can create files in the directory `dir` (created with its parents when missing):
// a path that exists and is not a directory, or where a probe file cannot be created, is refused
// with one line naming `flag` and the system's reason.
Status check_output_directory(const std::filesystem::path& dir, std::string_view flag);

// A directory rpn writes its own files into (a training run, generate's shard parts). `owned`
// says whether a file name is one rpn writes there; temporaries of owned names count as owned.
// Refuses, removing nothing, when `dir` is not a directory or holds anything else (another file,
// a subdirectory, a non-regular file); otherwise removes the owned files. A missing `dir` is ok.
Status clear_owned_directory(const std::filesystem::path& dir,
                             const std::function<bool(std::string_view name)>& owned,
                             std::string_view flag = "--out");

// An exclusive lock on a directory some long job writes (`rpn reproduce --out DIR`): flock(2) on
// DIR/.rpn.lock, which holds the owner's pid, released when the object dies or the process ends
// (kill -9 included: the kernel drops the lock, the file stays and is reused). A second process
// asking for the same directory is refused at once instead of racing the first one's stages.
class DirectoryLock {
 public:
  // Errors: the directory is locked by another process (its pid named), or the lock file cannot
  // be created. `what` names the job in the message ("rpn reproduce").
  static Result<DirectoryLock> acquire(const std::filesystem::path& dir, std::string_view what);
  DirectoryLock(DirectoryLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  DirectoryLock& operator=(DirectoryLock&&) = delete;
  DirectoryLock(const DirectoryLock&) = delete;
  ~DirectoryLock();

 private:
  explicit DirectoryLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace rpn
