// rpn: Regression Planning Networks. main() builds the task registry, dispatches to a
// subcommand and maps failures to the exit codes of docs/cli.md.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "commands.h"
#include "rpn/base/check.h"
#include "rpn/base/provenance.h"
#include "rpn/envs/grid/grid_tasks.h"
#ifdef RPN_WITH_BULLET
#include "rpn/envs/kitchen/task_registration.h"
#endif
#include "rpn/envs/task_registry.h"

namespace {

void print_help() {
  std::printf(
      "usage: rpn <command> [options]\n\n"
      "Regression Planning Networks: learn to plan backward from symbolic goals.\n"
      "'rpn --version' prints the version and git revision.\n\ncommands:\n");
  for (const auto& c : rpn::cli::all_commands()) {
    std::printf("  %-10s %s\n", c.name.c_str(), c.summary.c_str());
  }
  std::printf("\n'rpn <command> --help' describes a command. Exit codes: 0 ok, 1 failure,\n"
              "2 usage or input error, 70 internal error (docs/cli.md).\n");
}

rpn::envs::TaskRegistry build_registry() {
  rpn::envs::TaskRegistry registry;
  // Domains register their tasks here, explicitly (no static self-registration).
  rpn::envs::grid::register_grid_tasks(registry);
#ifdef RPN_WITH_BULLET
  rpn::envs::kitchen::register_kitchen_tasks(registry);
#endif
  return registry;
}

}  // namespace

int main(int argc, char** argv) {
  // One intra-op thread is fastest here; parallelism comes from workers (docs/decisions.md).
  setenv("OMP_NUM_THREADS", "1", 0);
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string command_line = "rpn";
  for (const auto& a : args) command_line += " " + a;
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_help();
    return args.empty() ? rpn::cli::kExitUsage : rpn::cli::kExitOk;
  }
  if (args[0] == "--version" || args[0] == "version") {
    std::printf("rpn %s (git %s)\n", RPN_VERSION, rpn::git_revision());
    return rpn::cli::kExitOk;
  }
  const std::string name = args[0];
  args.erase(args.begin());
  try {
    const auto registry = build_registry();
    for (const auto& c : rpn::cli::all_commands()) {
      if (c.name == name) return c.run({args, command_line, registry});
    }
    std::string valid;
    for (const auto& c : rpn::cli::all_commands()) valid += (valid.empty() ? "" : ", ") + c.name;
    std::fprintf(stderr, "rpn: unknown command '%s' (valid: %s)\n", name.c_str(), valid.c_str());
    return rpn::cli::kExitUsage;
  } catch (const rpn::InvariantError& e) {
    std::fprintf(stderr, "rpn %s: %s\n", name.c_str(), e.what());
    return rpn::cli::kExitInternal;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rpn %s: internal error: %s\n", name.c_str(), e.what());
    return rpn::cli::kExitInternal;
  }
}
