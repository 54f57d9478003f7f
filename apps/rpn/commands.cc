#include "commands.h"

#include <cstdio>
#include <utility>

#include "rpn/base/write_error.h"

namespace rpn::cli {

int report_error(std::string_view command, const Error& error, int code) {
  if (is_write_failure(error)) code = kExitFailure;  // one code for a full disk, every command
  std::fprintf(stderr, "rpn %.*s: %s\n", static_cast<int>(command.size()), command.data(),
               error.message.c_str());
  return code;
}

ParsedFlags::ParsedFlags(const FlagParser& parser, const Context& ctx) {
  auto flags = parser.parse(ctx.args);
  if (!flags.ok()) {
    exit_code_ = report_error(parser.command(), flags.error());
  } else if (flags->help_requested()) {
    std::printf("%s", parser.help().c_str());
  } else {
    flags_ = std::move(flags).value();
  }
}

Result<std::unique_ptr<envs::Env>> task_env(const Flags& flags, const Context& ctx) {
  auto task = flags.require("task");
  if (!task.ok()) return task.error();
  return ctx.tasks.make(*task);
}

const std::vector<Command>& all_commands() {
  static const std::vector<Command> commands = {
      {"list", "list the tasks, domains and models", cmd_list},
      {"generate", "record expert demonstrations with labels into an HDF5 dataset", cmd_generate},
      {"goal", "validate a goal against a domain and print its canonical form", cmd_goal},
      {"bench", "throughput benchmarks (rates per CPU-second)", cmd_bench},
      {"eval", "evaluate a planner on seeded expert-solvable instances of a task", cmd_eval},
      {"plan", "run one episode and print every decision's regression trace", cmd_plan},
      {"render", "draw a task instance (ASCII on stdout, PNG with --out)", cmd_render},
#ifdef RPN_WITH_TORCH
      {"train", "train a planner network (rpn, ss-only, rp-only, e2e) on a dataset", cmd_train},
      {"reproduce", "reproduce the paper's grid table: data, training, evaluation", cmd_reproduce},
#endif
      {"completion", "print a bash completion script (source <(rpn completion bash))",
       cmd_completion},
  };
  return commands;
}

}  // namespace rpn::cli
