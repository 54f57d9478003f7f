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
    {"grid", "grid resets, expert demos and A* searches per cpu-s (doorkey-d2)", bench_grid},
    {"generate", "labelled demos written to disk per CPU-s, one worker (doorkey-d2/d6, roomgoal-train)", bench_generate},
    {"eval", "evaluation episodes/s per core and planning latency (doorkey-d6)", bench_eval},
    {"graph", "subgoal serializations (cliques, block DAG, order) per cpu-s, K = 5..20", bench_graph},
    {"image", "PNG and GIF encoding, frames per cpu-s (320 x 320)", bench_image},
#ifdef RPN_WITH_BULLET
    {"kitchen", "kitchen-i3-d2 expert episodes/s per core (teleport, motion planning), render fps", bench_kitchen},
#endif
#ifdef RPN_WITH_TORCH
    {"train", "training steps (batch 128) per CPU-s per model on generated doorkey-d2", bench_train},
#endif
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
