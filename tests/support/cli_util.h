#pragma once
// Runs build/rpn as a user would and captures its exit code, stdout and stderr; a small tmpfs for
// full-disk cases.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "test_util.h"

namespace rpn::testing {

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// `s` in single quotes for /bin/sh.
std::string shell_quote(const std::string& s);
// The whole file ("" when it cannot be read).
std::string slurp(const std::filesystem::path& p);

// Runs `build/rpn args...` with stdin closed. Its output goes to dir/stdout.txt and stderr.txt,
// or dir/<name>.out and <name>.err (for runs in parallel).
RunResult run_rpn(const std::vector<std::string>& args, const TempDir& dir,
                  const std::string& name = "");

// A one-line error: exactly one newline, at the end.
bool is_one_line(const std::string& s);

// A tmpfs of `bytes` mounted at dir/<name> for the test's lifetime (a full disk on demand); needs
// root. ok() is false (with why()) where mounting is not allowed: the caller skips.
class SmallTmpfs {
 public:
  SmallTmpfs(const TempDir& dir, const std::string& name, size_t bytes);
  ~SmallTmpfs();
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;
  bool ok() const { return mounted_; }
  const std::string& why() const { return why_; }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& p) const { return path_ / p; }
  // Fills the file system but for about `leave` bytes.
  void fill(size_t leave) const;

 private:
  std::filesystem::path path_;
  bool mounted_ = false;
  std::string why_;
};

}  // namespace rpn::testing
