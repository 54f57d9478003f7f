#include "support/cli_util.h"

#include <sys/mount.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace rpn::testing {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q.append("'\\''");
    } else {
      q.push_back(c);
    }
  }
  return q + "'";
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RunResult run_rpn(const std::vector<std::string>& args, const TempDir& dir,
                  const std::string& name) {
  std::string cmd = shell_quote((binary_dir() / "rpn").string());
  for (const auto& a : args) cmd.append(" ").append(shell_quote(a));
  const auto out = dir / (name.empty() ? "stdout.txt" : name + ".out");
  const auto err = dir / (name.empty() ? "stderr.txt" : name + ".err");
  cmd.append(" </dev/null >").append(shell_quote(out.string()));
  cmd.append(" 2>").append(shell_quote(err.string()));
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

bool is_one_line(const std::string& s) {
  return !s.empty() && s.back() == '\n' && s.find('\n') == s.size() - 1;
}

SmallTmpfs::SmallTmpfs(const TempDir& dir, const std::string& name, size_t bytes)
    : path_(dir / name) {
  std::filesystem::create_directories(path_);
  const std::string opts = "size=" + std::to_string(bytes);
  if (::mount("tmpfs", path_.c_str(), "tmpfs", 0, opts.c_str()) == 0) {
    mounted_ = true;
  } else {
    why_ = std::string("cannot mount a tmpfs (needs root): ") + std::strerror(errno);
  }
}

SmallTmpfs::~SmallTmpfs() {
  if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
}

void SmallTmpfs::fill(size_t leave) const {
  std::FILE* f = std::fopen((path_ / "filler").c_str(), "wb");
  if (f == nullptr) return;
  const std::string block(4096, 'x');
  while (std::fwrite(block.data(), 1, block.size(), f) == block.size() && std::fflush(f) == 0) {
  }
  std::fclose(f);
  std::filesystem::resize_file(path_ / "filler",
                               std::filesystem::file_size(path_ / "filler") - leave);
}

}  // namespace rpn::testing
