// `rpn eval` / `rpn plan` on bad input: a one-line error and exit code 2 (docs/cli.md).

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

#include "support/cli_util.h"

namespace rpn::testing {
namespace {

TEST(EvalCli, BadInputIsOneLineExitTwo) {
  TempDir dir;
  {
    std::ofstream bad(dir / "bad.pt");
    bad << "not a checkpoint";
  }
  const std::vector<std::vector<std::string>> cases = {
      {"eval", "--planner", "oracle", "--task", "doorkey-d9"},
      {"eval", "--planner", "oracle", "--task", "doorkey-d2", "--model", "x.pt"},
      {"eval", "--planner", "magic", "--task", "doorkey-d2"},
      {"eval", "--task", "doorkey-d2"},
      {"eval", "--task", "doorkey-d2", "--model", (dir / "missing.pt").string()},
      {"eval", "--task", "doorkey-d2", "--model", (dir / "bad.pt").string()},
      {"eval", "--planner", "oracle", "--task", "doorkey-d2", "--serialization", "greedy"},
      {"plan", "--planner", "oracle", "--task", "nowhere"},
      {"plan", "--planner", "oracle", "--task", "doorkey-d2", "--seed", "-1"},
      // More episodes than the aggregation may hold (docs/decisions.md RL-4).
      {"eval", "--planner", "oracle", "--task", "doorkey-d2", "--trials", "10000000", "--seeds",
       "1000"},
  };
  for (const auto& args : cases) {
    auto r = run_rpn(args, dir);
    std::string cmd;
    for (const auto& a : args) cmd.append(a).append(" ");
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << cmd << "\n" << r.err;
  }
}

// --out on a FIFO (a device node alike) is refused with one line, also with --force, and the
// FIFO stays.
TEST(EvalCli, OutThatIsNotARegularFileIsNeverReplaced) {
  TempDir dir;
  const auto fifo = dir / "fifo.json";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  auto r = run_rpn({"eval", "--planner", "oracle", "--task", "doorkey-d2", "--trials", "2",
                    "--seeds", "1", "--out", fifo.string(), "--force"},
                   dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
  EXPECT_TRUE(std::filesystem::is_fifo(fifo));
}

}  // namespace
}  // namespace rpn::testing
