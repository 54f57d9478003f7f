#pragma once
// Runs build/rpn as a user would and captures its exit code, stdout and stderr.

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace rpn::testing {

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string shell_quote(const std::string& s) {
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

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `build/rpn args...` with stdin closed.
inline RunResult run_rpn(const std::vector<std::string>& args, const TempDir& dir) {
  std::string cmd = shell_quote((binary_dir() / "rpn").string());
  for (const auto& a : args) cmd.append(" ").append(shell_quote(a));
  const auto out = dir / "stdout.txt";
  const auto err = dir / "stderr.txt";
  cmd.append(" </dev/null >").append(shell_quote(out.string()));
  cmd.append(" 2>").append(shell_quote(err.string()));
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// A one-line error: exactly one newline, at the end.
inline bool is_one_line(const std::string& s) {
  return !s.empty() && s.back() == '\n' && s.find('\n') == s.size() - 1;
}

}  // namespace rpn::testing
