// rpn bench <what>: throughput benchmarks that print rates per CPU-second (docs/cli.md).
// Each benchmark kind lives in its own bench_<kind>.cc and is listed in kBenchmarks below.

#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"

namespace rpn::cli {

namespace {

struct Benchmark {
  const char* name;
  const char* summary;
  int (*run)(const Context&);
};

// Add one line per benchmark kind.
const std::vector<Benchmark> kBenchmarks = {
};

}  // namespace

int cmd_bench(const Context& ctx) {
  if (ctx.args.empty() || ctx.args[0] == "--help" || ctx.args[0] == "-h") {
    std::printf("usage: rpn bench <kind> [options]\n\nkinds:\n");
    for (const auto& b : kBenchmarks) std::printf("  %-10s %s\n", b.name, b.summary);
    return ctx.args.empty() ? kExitUsage : kExitOk;
  }
  for (const auto& b : kBenchmarks) {
    if (ctx.args[0] == b.name) {
      Context sub{std::vector<std::string>(ctx.args.begin() + 1, ctx.args.end()), ctx.command_line,
                  ctx.tasks};
      return b.run(sub);
    }
  }
  return report_error("bench", Error{"unknown benchmark kind '" + ctx.args[0] + "'"});
}

}  // namespace rpn::cli
