// rpn bench train: optimizer steps (batch 128 by default) per CPU-second for each model kind, on
// a freshly generated dataset or a dataset file, through the trainer's data path (step store,
// SampleSet, the epoch order of its sampler, BatchLoader) with the settings given (docs/cli.md).

#include <fmt/format.h>
#include <torch/torch.h>

#include <sys/resource.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "flags.h"
#include "rpn/base/rng.h"
#include "rpn/base/timer.h"
#include "rpn/data/recorder.h"
#include "rpn/data/step_store.h"
#include "rpn/models/batch.h"
#include "rpn/models/modules.h"
#include "rpn/train/epoch_order.h"
#include "rpn/train/flat_adam.h"
#include "rpn/train/losses.h"
#include "rpn/train/trainer.h"

namespace rpn::cli {

namespace {

struct BenchTrainOptions {
  int demos = 0, threads = 1, workers = 1;
  int64_t steps = 0, warmup = 0, batch = 0;
  uint64_t seed = 0;
  std::vector<models::ModelKind> kinds;
  train::Sampler sampler = train::Sampler::kAuto;  // as requested (auto resolved per store)
};

// Flags -> options; errors in the order read.
Status read_bench_flags(const Flags& flags, BenchTrainOptions& o) {
  FlagReader r(flags);
  r.read("demos", o.demos, 1, 1000000)
      .read("steps", o.steps, 1, 1000000)
      .read("warmup", o.warmup, 0, 1000000)
      .read("batch", o.batch, 1, 65536)
      .read("threads", o.threads, 1, 64)
      .read("workers", o.workers, 0, 64)
      .read_seed("seed", o.seed);
  if (!r.ok()) return r.error();
  for (const auto& item : split_list(*flags.get("models"))) {
    auto k = models::parse_model_kind(item);
    if (!k.ok()) return Error{"--models: " + k.error().message};
    o.kinds.push_back(*k);
  }
  auto sampler = train::parse_sampler(*flags.get("sampler"));
  if (!sampler.ok()) return sampler.error();
  o.sampler = *sampler;
  return ok_status();
}

// The step store: a dataset file as `rpn train` opens it, or demonstrations generated here.
struct BenchStore {
  std::shared_ptr<const data::StepStore> store;
  std::string domain, task, source;
};

Result<BenchStore> open_or_generate(const Context& ctx, const Flags& flags,
                                    const BenchTrainOptions& o) {
  BenchStore b;
  const Stopwatch gen_wall;
  if (flags.has("data")) {
    auto opened = data::StepStore::open(*flags.get("data"), data::StoreOptions{});
    if (!opened.ok()) return opened.error();
    b.store = *opened;
    b.domain = b.store->info().domain;
    b.task = b.store->info().task;
    b.source = fmt::format("{} ({} episodes, opened in {:.2f} s)", *flags.get("data"),
                           b.store->num_episodes(), gen_wall.seconds());
    return b;
  }
  auto env = ctx.tasks.make(*flags.get("task"));
  if (!env.ok()) return env.error();
  std::vector<data::Episode> episodes;
  for (int i = 0; i < o.demos; ++i) {
    auto ep =
        data::record_demonstration(**env, derive_seed(o.seed, "demo", static_cast<uint64_t>(i)), i);
    if (!ep.ok()) return ep.error();
    episodes.push_back(std::move(*ep));
  }
  const auto& dom = *(*env)->domain();
  auto made = data::StepStore::from_episodes(episodes, dom.num_entities(), dom.num_predicates());
  if (!made.ok()) return made.error();
  b.store = *made;
  b.domain = dom.name();
  b.task = (*env)->task().name;
  b.source = fmt::format("{} demos (generated in {:.2f} s)", o.demos, gen_wall.seconds());
  return b;
}

// Times `o.steps` training steps of one model kind after `o.warmup` untimed ones; one table row.
void time_kind(const BenchTrainOptions& o, const BenchStore& b, const models::SampleSet& set,
               train::Sampler sampler, models::ModelKind kind) {
  const auto& info = b.store->info();
  auto config =
      models::default_model_config(kind, b.domain, b.task, info.num_objects, info.num_entities,
                                   info.num_predicates, set.observation_shape());
  models::PlannerNet net = models::make_planner_net(config, derive_seed(o.seed, "init", 0));
  net->train();
  train::FlatAdam opt(*net, train::AdamOptions{});
  int64_t params = 0;
  for (const auto& p : net->parameters()) params += p.numel();

  const int64_t warm = o.warmup, timed = o.steps;
  const int64_t needed = (warm + timed) * o.batch;
  // The trainer's orders of epochs 1, 2, ... until enough samples (batches of one pass).
  std::vector<int64_t> order;
  for (int epoch = 1; static_cast<int64_t>(order.size()) < needed; ++epoch) {
    const auto e = train::epoch_order(set, sampler, o.seed, epoch);
    order.insert(order.end(), e.begin(), e.end());
  }
  order.resize(static_cast<size_t>(needed));
  models::BatchLoader loader(set, std::move(order), static_cast<int>(o.batch),
                             derive_seed(o.seed, "train", 1), o.workers);
  double cpu0 = 0;
  Stopwatch wall;
  train::Metrics metrics;
  int64_t crops = 0, distinct = 0, samples = 0;
  for (int64_t s = 0; s < warm + timed; ++s) {
    if (s == warm) {
      cpu0 = process_cpu_seconds();
      wall.reset();
    }
    auto batch = loader.next();
    if (s >= warm) {
      samples += batch->size();
      if (batch->crop_index.defined()) {
        crops += batch->crop_index.numel();
        distinct += batch->crops.size(0);
      }
    }
    auto out = net->forward(*batch);
    auto losses = train::compute_losses(out, *batch);
    opt.zero_grad();
    losses.total.backward();
    opt.step();
    metrics.add(out, *batch, losses);
  }
  const double cpu = process_cpu_seconds() - cpu0, secs = wall.seconds();
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const std::string sharing =
      distinct > 0 ? fmt::format("{:.2f}", static_cast<double>(crops) / distinct) : "-";
  std::printf("%-8s %12.2f %14.1f %10.2f %10.1f %7s %10lld %9.0f\n",
              std::string(models::model_kind_name(kind)).c_str(), timed / cpu, samples / cpu,
              timed / secs, 1e3 * secs / timed, sharing.c_str(), static_cast<long long>(params),
              usage.ru_maxrss / 1024.0);
}

}  // namespace

int bench_train(const Context& ctx) {
  FlagParser parser("bench train",
                    "[--task doorkey-d2] [--demos 200] [--data FILE] [--steps 300] [options]",
                    "Generate demonstrations in memory (or open --data), then time training steps\n"
                    "per model kind.\n"
                    "Prints steps and samples per CPU-second (process CPU, all threads), steps per\n"
                    "wall second, the crops per distinct crop of image batches and the peak RSS.");
  parser.value("task", "task to generate", "doorkey-d2")
      .value("demos", "demonstrations", "200")
      .value("data", "dataset file to train on instead of generating (--task, --demos unused)")
      .value("sampler", "training order: auto, iid or runs (as rpn train)", "auto")
      .value("steps", "timed steps per model", "300")
      .value("warmup", "untimed steps per model before the timed ones", "20")
      .value("batch", "batch size", "128")
      .value("models", "comma-separated kinds", "rpn,ss-only,rp-only,e2e")
      .value("threads", "torch intra-op threads", "1")
      .value("workers", "batch-building threads", "1")
      .value("seed", "seed", "0");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  BenchTrainOptions o;
  if (auto st = read_bench_flags(*flags, o); !st.ok()) {
    return report_error("bench train", st.error());
  }
  torch::set_num_threads(o.threads);
  if (!train::tune_allocator_for_training()) {
    std::fprintf(stderr, "bench train: warning: glibc refused an allocator setting\n");
  }
  auto b = open_or_generate(ctx, *flags, o);
  if (!b.ok()) return report_error("bench train", b.error());
  auto set = models::SampleSet::create(b->store);
  if (!set.ok()) return report_error("bench train", set.error());
  const train::Sampler sampler = train::resolve_sampler(o.sampler, b->store->images());
  std::printf(
      "bench train: %s, %s, %lld samples, batch %lld, sampler %s, threads %lld, workers %lld\n",
      b->task.c_str(), b->source.c_str(), static_cast<long long>(set->size()),
      static_cast<long long>(o.batch), std::string(train::sampler_name(sampler)).c_str(),
      static_cast<long long>(o.threads), static_cast<long long>(o.workers));
  std::printf("%-8s %12s %14s %10s %10s %7s %10s %9s\n", "model", "steps/CPU-s", "samples/CPU-s",
              "steps/s", "ms/step", "sharing", "params", "RSS MiB");
  for (auto kind : o.kinds) time_kind(o, *b, *set, sampler, kind);
  return kExitOk;
}

}  // namespace rpn::cli
