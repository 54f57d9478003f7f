#pragma once
// The rpn subcommands. Each lives in its own cmd_<name>.cc and is listed once in commands.cc.
// Exit codes (docs/cli.md): 0 ok, 1 runtime failure, 2 usage or input error, 70 internal error.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flags.h"

#include "rpn/base/result.h"
#include "rpn/envs/task_registry.h"

namespace rpn::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the job ran and failed (I/O error, disk full)
inline constexpr int kExitUsage = 2;     // bad flag, malformed goal, unknown task, bad file
inline constexpr int kExitInternal = 70; // a bug: an internal check failed

struct Context {
  std::vector<std::string> args;  // after the subcommand name
  std::string command_line;       // the whole invocation, for provenance
  const envs::TaskRegistry& tasks;
};

// Prints "rpn <command>: <message>" on one line to stderr and returns `code`.
int report_error(std::string_view command, const Error& error, int code = kExitUsage);

// A command's flags, parsed from ctx.args. done() means "return exit_code() now": after printing
// --help (kExitOk), or after reporting a usage error as one line "rpn <command>: ..."
// (kExitUsage).
//
//   const ParsedFlags flags(parser, ctx);
//   if (flags.done()) return flags.exit_code();
//   auto task = flags->require("task");
class ParsedFlags {
 public:
  ParsedFlags(const FlagParser& parser, const Context& ctx);
  bool done() const { return !flags_.has_value(); }
  int exit_code() const { return exit_code_; }
  const Flags& operator*() const { return *flags_; }
  const Flags* operator->() const { return &*flags_; }

 private:
  std::optional<Flags> flags_;
  int exit_code_ = kExitOk;
};

// The env of the task that the required --task names. Errors: --task missing, an unknown task.
Result<std::unique_ptr<envs::Env>> task_env(const Flags& flags, const Context& ctx);

struct Command {
  std::string name;
  std::string summary;
  int (*run)(const Context&);
};

// All subcommands, in the order `rpn --help` lists them.
const std::vector<Command>& all_commands();

int cmd_goal(const Context& ctx);
int cmd_list(const Context& ctx);
int cmd_bench(const Context& ctx);
int cmd_eval(const Context& ctx);
int cmd_plan(const Context& ctx);
int cmd_generate(const Context& ctx);
int bench_generate(const Context& ctx);
int cmd_render(const Context& ctx);
int bench_grid(const Context& ctx);
int bench_eval(const Context& ctx);
int bench_graph(const Context& ctx);
int bench_image(const Context& ctx);
int bench_kitchen(const Context& ctx);  // RPN_WITH_BULLET builds only
int cmd_train(const Context& ctx);   // RPN_WITH_TORCH builds only
int bench_train(const Context& ctx); // RPN_WITH_TORCH builds only
int cmd_reproduce(const Context& ctx);  // RPN_WITH_TORCH builds only
int cmd_completion(const Context& ctx);

}  // namespace rpn::cli
