#include "commands.h"

#include <cstdio>

namespace rpn::cli {

int report_error(std::string_view command, const Error& error, int code) {
  std::fprintf(stderr, "rpn %.*s: %s\n", static_cast<int>(command.size()), command.data(),
               error.message.c_str());
  return code;
}

const std::vector<Command>& all_commands() {
  static const std::vector<Command> commands = {
      {"list", "list the tasks, domains and models", cmd_list},
      {"goal", "validate a goal against a domain and print its canonical form", cmd_goal},
      {"bench", "throughput benchmarks (rates per CPU-second)", cmd_bench},
  };
  return commands;
}

}  // namespace rpn::cli
