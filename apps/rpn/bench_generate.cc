// rpn bench generate: labelled expert demonstrations written to disk per CPU-second, one worker,
// through the same code path as `rpn generate` (record, label, shard file, merge, final file).

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "flags.h"
#include "rpn/base/timer.h"
#include "rpn/data/generate.h"

namespace rpn::cli {

int bench_generate(const Context& ctx) {
  FlagParser parser("bench generate", "[--demos N] [--tasks a,b,c] [--seed S]",
                    "Demonstrations with labels written to disk per CPU-second on one worker, and "
                    "the peak RSS.");
  parser.value("demos", "demonstrations per task", "2000")
      .value("tasks", "comma-separated tasks", "doorkey-d2,doorkey-d6,roomgoal-train")
      .value("seed", "base seed", "0");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  int64_t demos = 0;
  uint64_t seed = 0;
  FlagReader r(*flags);
  r.read("demos", demos, 1, 10'000'000).read_seed("seed", seed);
  if (!r.ok()) return report_error("bench generate", r.error());
  std::vector<std::string> tasks = split_list(*flags->get("tasks"));
  std::erase(tasks, "");
  for (const auto& t : tasks) {
    if (ctx.tasks.find(t) == nullptr) {
      return report_error("bench generate",
                          Error{"unknown task '" + t + "' (valid: " + ctx.tasks.names() + ")"});
    }
  }

  const auto dir =
      std::filesystem::temp_directory_path() / ("rpn-bench-generate-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::printf("%-16s %8s %10s %12s %12s %10s %10s\n", "task", "demos", "CPU-s", "demos/CPU-s",
              "steps/CPU-s", "KiB/demo", "rejected");
  int rc = kExitOk;
  for (const auto& t : tasks) {
    data::GenerateOptions o;
    o.task = t;
    o.demos = demos;
    o.seed = seed;
    o.workers = 1;
    o.out = dir / (t + ".h5");
    o.force = true;
    o.quiet = true;
    auto stats = data::generate_dataset(ctx.tasks, o);
    if (!stats.ok()) {
      rc = report_error("bench generate", stats.error(), kExitFailure);
      break;
    }
    const double kib = static_cast<double>(std::filesystem::file_size(o.out)) / 1024.0;
    std::printf("%-16s %8lld %10.2f %12.0f %12.0f %10.2f %10lld\n", t.c_str(),
                static_cast<long long>(stats->demos), stats->cpu_seconds,
                static_cast<double>(stats->demos) / stats->cpu_seconds,
                static_cast<double>(stats->steps) / stats->cpu_seconds,
                kib / static_cast<double>(stats->demos), static_cast<long long>(stats->rejected));
    std::fflush(stdout);
  }
  std::printf("peak RSS %.1f MiB\n", peak_rss_mib());
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return rc;
}

}  // namespace rpn::cli
