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
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  data::GenerateOptions o;
  FlagReader r(*flags);
  r.require("task", o.task)
      .read("demos", o.demos, 1, 100'000'000)
      .require("out", o.out)
      .read_seed("seed", o.seed)
      .read("workers", o.workers, 1, 256)
      .read("shard-size", o.shard_size, 1, 1'000'000)
      .read("max-tries", o.max_tries, 1, 1'000'000)
      .read("tasks", o.tasks, 0, 100'000'000);
  if (!r.ok()) return report_error("generate", r.error());
  o.force = flags->has("force");
  o.quiet = flags->has("quiet");
  o.teleport = flags->has("teleport");
  o.freeze_distractors = flags->has("freeze-distractors");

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
