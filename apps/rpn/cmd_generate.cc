// rpn generate: expert demonstrations of a task, with labels, written to one HDF5 dataset.

#include <cstdio>

#include "commands.h"
#include "flags.h"
#include "rpn/data/generate.h"

namespace rpn::cli {

int cmd_generate(const Context& ctx) {
  FlagParser parser(
      "generate", "--task NAME --demos N --out FILE [--seed S] [--workers W] [--force]",
      "Record N expert demonstrations of a task (demonstration i from seed\n"
      "derive_seed(S, \"demo\", i); unsolvable instances are redrawn) with their regression-trace\n"
      "labels into an HDF5 dataset (docs/data-format.md). The output is byte-identical for any\n"
      "--workers. Validation sets are another seed range, e.g. --seed 1000000.");
  parser.value("task", "a registered task (rpn list), e.g. doorkey-d2")
      .value("demos", "number of demonstrations, >= 1")
      .value("out", "the dataset file to write")
      .value("seed", "base seed", "0")
      .value("workers", "worker threads", "1")
      .value("shard-size", "demonstrations per shard file", "250")
      .value("max-tries", "instances drawn per demonstration before giving up", "1000")
      .toggle("force", "overwrite an existing output (and discard shards of an earlier run)")
      .toggle("quiet", "no progress bar")
      .toggle("teleport", "kitchen: skip motion planning (poses are still collision-checked)")
      .toggle("freeze-distractors",
              "grid ablation: the reference's frozen distractor doors (docs/decisions.md A-1)")
      .value("tasks",
             "grid ablation: K task draws, each over demos/K layouts (the reference's tasks x "
             "episodes, A-2); 0 = a task per demonstration",
             "0");
  int exit_code = kExitOk;
  auto flags = parse_or_exit(parser, ctx, exit_code);
  if (!flags) return exit_code;
  data::GenerateOptions o;
  auto task = flags->require("task");
  if (!task.ok()) return report_error("generate", task.error());
  o.task = *task;
  auto demos = flags->get_int("demos", 1, 100'000'000);
  if (!demos.ok()) return report_error("generate", demos.error());
  o.demos = *demos;
  auto out = flags->require("out");
  if (!out.ok()) return report_error("generate", out.error());
  o.out = *out;
  auto seed = flags->get_seed("seed");
  if (!seed.ok()) return report_error("generate", seed.error());
  o.seed = *seed;
  auto workers = flags->get_int("workers", 1, 256);
  if (!workers.ok()) return report_error("generate", workers.error());
  o.workers = static_cast<int>(*workers);
  auto shard = flags->get_int("shard-size", 1, 1'000'000);
  if (!shard.ok()) return report_error("generate", shard.error());
  o.shard_size = static_cast<int>(*shard);
  auto tries = flags->get_int("max-tries", 1, 1'000'000);
  if (!tries.ok()) return report_error("generate", tries.error());
  o.max_tries = static_cast<int>(*tries);
  o.force = flags->has("force");
  o.quiet = flags->has("quiet");
  o.teleport = flags->has("teleport");
  o.freeze_distractors = flags->has("freeze-distractors");
  auto tasks = flags->get_int("tasks", 0, 100'000'000);
  if (!tasks.ok()) return report_error("generate", tasks.error());
  o.tasks = *tasks;

  auto stats = data::generate_dataset(ctx.tasks, o);
  if (!stats.ok()) return report_error("generate", stats.error());
  std::printf(
      "wrote %s: %lld demos, %lld steps (done records included), %.2f mean actions per "
      "demo, %lld rejected instances, %d shards (%d reused), %.1f s wall, %.1f CPU-s\n",
      o.out.c_str(), static_cast<long long>(stats->demos), static_cast<long long>(stats->steps),
      stats->mean_actions(), static_cast<long long>(stats->rejected), stats->shards,
      stats->shards_reused, stats->wall_seconds, stats->cpu_seconds);
  return kExitOk;
}

}  // namespace rpn::cli
