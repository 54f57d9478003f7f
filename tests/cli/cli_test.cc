// The rpn binary as a user meets it: help, exit codes, one-line errors.

#include <gtest/gtest.h>

#include "support/cli_util.h"

namespace rpn::testing {
namespace {

std::string domain_file() { return (source_dir() / "configs/domains/doorkey.json").string(); }

TEST(Cli, HelpListsCommandsAndExitsZero) {
  TempDir dir;
  auto r = run_rpn({"--help"}, dir);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("goal"), std::string::npos);
  EXPECT_NE(r.out.find("list"), std::string::npos);
  auto none = run_rpn({}, dir);
  EXPECT_EQ(none.exit_code, 2);
}

TEST(Cli, UnknownCommandIsAUsageError) {
  TempDir dir;
  auto r = run_rpn({"frobnicate"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("unknown command 'frobnicate'"), std::string::npos);
}

TEST(Cli, GoalPrintsCanonicalFormAndCells) {
  TempDir dir;
  auto r = run_rpn({"goal", "--domain-file", domain_file(), "Open(door_red) & !Locked(door_red)"},
                   dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')), "!Locked(door_red) & Open(door_red)");
  EXPECT_NE(r.out.find("entity   0 door_red"), std::string::npos);
}

TEST(Cli, BadGoalInputGivesOneLineAndExitTwo) {
  TempDir dir;
  const std::vector<std::vector<std::string>> cases = {
      {"goal", "--domain-file", domain_file(), "Open(door_pink)"},
      {"goal", "--domain-file", domain_file(), "Open(door_red"},
      {"goal", "--domain-file", domain_file(), "Open(door_red) & !Open(door_red)"},
      {"goal", "--domain-file", domain_file(), ""},
      {"goal", "--domain-file", "/nonexistent.json", "Open(door_red)"},
      {"goal", "--domain", "nosuchdomain", "Open(door_red)"},
      {"goal", "--bogus", "x"},
      {"goal", "--domain-file"},
      {"goal", "--domain-file", domain_file()},
  };
  for (const auto& args : cases) {
    auto r = run_rpn(args, dir);
    EXPECT_EQ(r.exit_code, 2) << args.back();
    EXPECT_TRUE(is_one_line(r.err)) << args.back() << ": " << r.err;
    EXPECT_EQ(r.err.rfind("rpn goal: ", 0), 0u) << r.err;
  }
  // A directory as the domain file is named as such (it read as empty, "invalid JSON").
  auto r = run_rpn({"goal", "--domain-file", dir.path().string(), "Open(door_red)"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
}

TEST(Cli, EveryCommandHasHelp) {
  TempDir dir;
  auto top = run_rpn({"--help"}, dir);
  std::istringstream lines(top.out);
  std::string line;
  int commands = 0;
  bool in_commands = false;
  while (std::getline(lines, line)) {
    if (line == "commands:") {
      in_commands = true;
      continue;
    }
    if (in_commands && line.empty()) break;
    if (!in_commands) continue;
    std::istringstream words(line);
    std::string name;
    words >> name;
    auto r = run_rpn({name, "--help"}, dir);
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    EXPECT_NE(r.out.find("usage: rpn " + name), std::string::npos) << name << ": " << r.out;
    ++commands;
  }
  EXPECT_GE(commands, 2);
}

}  // namespace
}  // namespace rpn::testing
