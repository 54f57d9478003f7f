// rpn bench train: optimizer steps (batch 128 by default) per CPU-second for each model kind, on
// a freshly generated dataset or a dataset file, through the trainer's data path (step store,
// SampleSet, the epoch order of its sampler, BatchLoader) with the settings given (docs/cli.md).

#include <fmt/format.h>
#include <torch/torch.h>

#include <sys/resource.h>

#include <cstdio>
#include <memory>
#include <sstream>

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
  int exit_code = kExitOk;
  auto flags = parse_or_exit(parser, ctx, exit_code);
  if (!flags) return exit_code;
  auto demos = flags->get_int("demos", 1, 1000000);
  auto steps = flags->get_int("steps", 1, 1000000);
  auto warmup = flags->get_int("warmup", 0, 1000000);
  auto batch = flags->get_int("batch", 1, 65536);
  auto threads = flags->get_int("threads", 1, 64);
  auto workers = flags->get_int("workers", 0, 64);
  auto seed = flags->get_seed("seed");
  for (const auto* r : {&demos, &steps, &warmup, &batch, &threads, &workers}) {
    if (!r->ok()) return report_error("bench train", r->error());
  }
  if (!seed.ok()) return report_error("bench train", seed.error());
  std::vector<models::ModelKind> kinds;
  {
    std::stringstream ss(*flags->get("models"));
    std::string item;
    while (std::getline(ss, item, ',')) {
      auto k = models::parse_model_kind(item);
      if (!k.ok()) return report_error("bench train", Error{"--models: " + k.error().message});
      kinds.push_back(*k);
    }
  }
  auto requested_sampler = train::parse_sampler(*flags->get("sampler"));
  if (!requested_sampler.ok()) return report_error("bench train", requested_sampler.error());
  torch::set_num_threads(static_cast<int>(*threads));
  if (!train::tune_allocator_for_training()) {
    std::fprintf(stderr, "bench train: warning: glibc refused an allocator setting\n");
  }

  // The step store: a dataset file as `rpn train` opens it, or demonstrations generated here.
  std::shared_ptr<const data::StepStore> store;
  std::string domain, task, source;
  const Stopwatch gen_wall;
  if (flags->has("data")) {
    auto opened = data::StepStore::open(*flags->get("data"), data::StoreOptions{});
    if (!opened.ok()) return report_error("bench train", opened.error());
    store = *opened;
    domain = store->info().domain;
    task = store->info().task;
    source = fmt::format("{} ({} episodes, opened in {:.2f} s)", *flags->get("data"),
                         store->num_episodes(), gen_wall.seconds());
  } else {
    auto env = ctx.tasks.make(*flags->get("task"));
    if (!env.ok()) return report_error("bench train", env.error());
    std::vector<data::Episode> episodes;
    for (int i = 0; i < *demos; ++i) {
      auto ep = data::record_demonstration(
          **env, derive_seed(static_cast<uint64_t>(*seed), "demo", static_cast<uint64_t>(i)), i);
      if (!ep.ok()) return report_error("bench train", ep.error());
      episodes.push_back(std::move(*ep));
    }
    const auto& dom = *(*env)->domain();
    auto made = data::StepStore::from_episodes(episodes, dom.num_entities(), dom.num_predicates());
    if (!made.ok()) return report_error("bench train", made.error());
    store = *made;
    domain = dom.name();
    task = (*env)->task().name;
    source = fmt::format("{} demos (generated in {:.2f} s)", *demos, gen_wall.seconds());
  }
  const auto& info = store->info();
  auto set = models::SampleSet::create(store);
  if (!set.ok()) return report_error("bench train", set.error());
  const train::Sampler sampler = train::resolve_sampler(*requested_sampler, store->images());
  std::printf(
      "bench train: %s, %s, %lld samples, batch %lld, sampler %s, threads %lld, workers %lld\n",
      task.c_str(), source.c_str(), static_cast<long long>(set->size()),
      static_cast<long long>(*batch), std::string(train::sampler_name(sampler)).c_str(),
      static_cast<long long>(*threads), static_cast<long long>(*workers));
  std::printf("%-8s %12s %14s %10s %10s %7s %10s %9s\n", "model", "steps/CPU-s", "samples/CPU-s",
              "steps/s", "ms/step", "sharing", "params", "RSS MiB");

  for (auto kind : kinds) {
    auto config =
        models::default_model_config(kind, domain, task, info.num_objects, info.num_entities,
                                     info.num_predicates, set->observation_shape());
    models::PlannerNet net =
        models::make_planner_net(config, derive_seed(static_cast<uint64_t>(*seed), "init", 0));
    net->train();
    train::FlatAdam opt(*net, train::AdamOptions{});
    int64_t params = 0;
    for (const auto& p : net->parameters()) params += p.numel();

    const int64_t warm = *warmup, timed = *steps;
    const int64_t needed = (warm + timed) * *batch;
    // The trainer's orders of epochs 1, 2, ... until enough samples (batches of one pass).
    std::vector<int64_t> order;
    for (int epoch = 1; static_cast<int64_t>(order.size()) < needed; ++epoch) {
      const auto e = train::epoch_order(*set, sampler, static_cast<uint64_t>(*seed), epoch);
      order.insert(order.end(), e.begin(), e.end());
    }
    order.resize(static_cast<size_t>(needed));
    models::BatchLoader loader(*set, std::move(order), static_cast<int>(*batch),
                               derive_seed(static_cast<uint64_t>(*seed), "train", 1),
                               static_cast<int>(*workers));
    double cpu0 = 0;
    Stopwatch wall;
    train::Metrics metrics;
    int64_t crops = 0, distinct = 0, samples = 0;
    for (int64_t s = 0; s < warm + timed; ++s) {
      if (s == warm) {
        cpu0 = process_cpu_seconds();
        wall.reset();
      }
      auto b = loader.next();
      if (s >= warm) {
        samples += b->size();
        if (b->crop_index.defined()) {
          crops += b->crop_index.numel();
          distinct += b->crops.size(0);
        }
      }
      auto out = net->forward(*b);
      auto losses = train::compute_losses(out, *b);
      opt.zero_grad();
      losses.total.backward();
      opt.step();
      metrics.add(out, *b, losses);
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
  return kExitOk;
}

}  // namespace rpn::cli
