// rpn bench kitchen: Kitchen 3D throughput on one core.
//   1. expert demonstrations per CPU-second in teleport mode through the whole `rpn generate`
//      path (scene draw, expert, EGL rendering, crops, labels, HDF5 shard, merge);
//   2. the same with motion planning on (RRT-Connect whenever the straight path is blocked);
//   3. render fps: frames (colour + id pass) and frames with boxes and 18 crops per CPU-second;
//   4. where a teleport demonstration's CPU time goes: the env (reset, expert, rendering, crops,
//      extras, symbolic state), the labels (data::serialize_trace), Dataset::append, the shard
//      write and the merge (read + compressed write), the same steps `rpn generate` runs.

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "flags.h"
#include "rpn/base/timer.h"
#include "rpn/data/dataset.h"
#include "rpn/data/generate.h"
#include "rpn/data/labels.h"
#include "rpn/envs/expert.h"
#include "rpn/envs/kitchen/kitchen_env.h"

namespace rpn::cli {

namespace {

struct GenRate {
  double demos_per_cpu_s = 0, steps_per_cpu_s = 0;
  int64_t rejected = 0;
};

Result<GenRate> generate_rate(const Context& ctx, const std::string& task, int demos, uint64_t seed,
                              bool teleport, const std::filesystem::path& dir) {
  data::GenerateOptions o;
  o.task = task;
  o.demos = demos;
  o.seed = seed;
  o.workers = 1;
  o.out = dir / (task + (teleport ? "-teleport.h5" : "-planned.h5"));
  o.force = true;
  o.quiet = true;
  o.teleport = teleport;
  auto stats = data::generate_dataset(ctx.tasks, o);
  if (!stats.ok()) return stats.error();
  GenRate r;
  r.demos_per_cpu_s = static_cast<double>(stats->demos) / stats->cpu_seconds;
  r.steps_per_cpu_s = static_cast<double>(stats->steps) / stats->cpu_seconds;
  r.rejected = stats->rejected;
  return r;
}

// CPU milliseconds per accepted demonstration in each stage of `rpn generate --teleport`.
struct Split {
  double env = 0, labels = 0, append = 0, shard_write = 0, merge = 0;
  int64_t steps = 0;
};

Result<Split> split_costs(const Context& ctx, const std::string& task, int demos, uint64_t seed,
                          const std::filesystem::path& dir) {
  auto made = ctx.tasks.make(task);
  if (!made.ok()) return made.error();
  envs::Env& env = **made;
  env.set_teleport(true);
  data::Dataset d;
  d.info.task = env.task().name;
  d.info.domain = env.task().domain;
  d.info.num_objects = env.domain()->num_objects();
  d.info.num_entities = env.domain()->num_entities();
  d.info.num_predicates = env.domain()->num_predicates();
  env.reset(seed);
  d.info.observation_shape = env.observe().shape;
  for (const auto& a : env.action_names()) d.info.action_names.push_back(a);
  d.info.done_action = env.done_action();
  d.info.seed = seed;
  Split sp;
  double record_s = 0, labels_s = 0, append_s = 0;
  for (int i = 0; i < demos; ++i) {
    const uint64_t base = derive_seed(seed, "demo", static_cast<uint64_t>(i));
    for (int t = 0;; ++t) {
      if (t == 1000) return Error{"no expert-solvable instance in 1000 tries"};
      const double t0 = thread_cpu_seconds();
      double lab = 0;
      env.reset(envs::attempt_seed(base, t));
      data::Episode ep;
      ep.task = env.task().name;
      ep.goal = env.problem().goal;
      auto parsed = symbolic::parse_plan(env.problem().steps);
      auto record = [&](const symbolic::ExtendedTrace& trace, int action) {
        data::Step s;
        s.action = action;
        auto obs = env.observe();
        if (ep.observation_shape.empty()) ep.observation_shape = obs.shape;
        s.observation = std::move(obs.data);
        s.symbolic = env.symbolic_state();
        s.extras = env.extras();
        const double l0 = thread_cpu_seconds();
        s.labels =
            data::serialize_trace(*env.domain(), trace, env.problem().dependencies, s.symbolic);
        lab += thread_cpu_seconds() - l0;
        ep.steps.push_back(std::move(s));
      };
      auto res = envs::run_expert(
          env, [&](int k, int action) { record((*parsed)[static_cast<size_t>(k)], action); });
      if (res.ok()) record(res.traces.back(), env.done_action());
      record_s += thread_cpu_seconds() - t0;
      labels_s += lab;
      if (!res.ok()) continue;
      ep.seed = envs::attempt_seed(base, t);
      ep.index = i;
      ep.rejected = t;
      const double a0 = thread_cpu_seconds();
      d.append(ep);
      append_s += thread_cpu_seconds() - a0;
      sp.steps += static_cast<int64_t>(ep.steps.size());
      break;
    }
  }
  double c0 = thread_cpu_seconds();
  const auto shard = dir / "split-shard.h5";
  RPN_RETURN_IF_ERROR(data::write_dataset(shard, d, data::WriteOptions{.compress = false}));
  sp.shard_write = thread_cpu_seconds() - c0;
  c0 = thread_cpu_seconds();
  auto sizes = data::read_dataset_sizes(shard);
  if (!sizes.ok()) return sizes.error();
  data::Dataset back;
  RPN_RETURN_IF_ERROR(data::read_dataset_into(shard, &back));
  auto w =
      data::DatasetWriter::create(dir / "split-merged.h5", back.info, *sizes, back.extra_specs());
  if (!w.ok()) return w.error();
  RPN_RETURN_IF_ERROR((*w)->append(back));
  RPN_RETURN_IF_ERROR((*w)->finish());
  sp.merge = thread_cpu_seconds() - c0;
  const double ms = 1000.0 / demos;
  sp.env = (record_s - labels_s) * ms;
  sp.labels = labels_s * ms;
  sp.append = append_s * ms;
  sp.shard_write *= ms;
  sp.merge *= ms;
  return sp;
}

}  // namespace

int bench_kitchen(const Context& ctx) {
  FlagParser parser("bench kitchen", "[--demos N] [--planned-demos N] [--frames N] [--seed S]",
                    "Kitchen 3D on one core: labelled expert demos written per CPU-second with\n"
                    "--teleport and with motion planning, and render frames per CPU-second.");
  parser.value("demos", "teleport demonstrations", "100")
      .value("planned-demos", "demonstrations with motion planning", "30")
      .value("frames", "frames rendered for the fps figures", "300")
      .value("task", "kitchen task", "kitchen-i3-d2")
      .value("seed", "base seed", "0");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  int demos = 0, planned = 0;
  int64_t frames = 0;
  uint64_t seed = 0;
  FlagReader reader(*flags);
  reader.read("demos", demos, 1, 1'000'000)
      .read("planned-demos", planned, 0, 1'000'000)
      .read("frames", frames, 1, 1'000'000)
      .read_seed("seed", seed);
  if (!reader.ok()) return report_error("bench kitchen", reader.error());
  const std::string task = *flags->get("task");
  auto spec = envs::kitchen::parse_task_name(task);
  if (!spec.ok() || ctx.tasks.find(task) == nullptr) {
    return report_error("bench kitchen", spec.ok() ? Error{"unknown task '" + task + "'"} : spec.error());
  }

  // The env of the render figures, created first: its first frame initialises the process-wide
  // EGL display and llvmpipe (a one-time ~0.1 CPU-s per process, not a per-demo cost). Every
  // `rpn generate` run below still pays its own env, GL context and shader compilation.
  envs::kitchen::KitchenEnvOptions o;
  o.task = *spec;
  o.controller.teleport = true;
  auto made = envs::kitchen::KitchenEnv::create(o);
  if (!made.ok()) return report_error("bench kitchen", made.error(), kExitFailure);
  auto& env = **made;
  env.reset(seed);
  (void)env.frame();

  const auto dir =
      std::filesystem::temp_directory_path() / ("rpn-bench-kitchen-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  int rc = kExitOk;
  std::printf("%s, 1 worker (EGL initialised before timing)\n%-34s %12s %12s %9s\n", task.c_str(),
              "mode", "demos/CPU-s", "steps/CPU-s", "rejected");
  for (const bool teleport : {true, false}) {
    const int n = teleport ? demos : planned;
    if (n == 0) continue;
    auto r = generate_rate(ctx, task, n, seed, teleport, dir);
    if (!r.ok()) {
      rc = report_error("bench kitchen", r.error(), kExitFailure);
      break;
    }
    std::printf("%-34s %12.2f %12.1f %9lld\n",
                teleport ? "generate --teleport (target >= 20)" : "generate, motion planning",
                r->demos_per_cpu_s, r->steps_per_cpu_s, static_cast<long long>(r->rejected));
  }
  if (rc == kExitOk) {
    auto sp = split_costs(ctx, task, demos, seed, dir);
    if (!sp.ok()) {
      rc = report_error("bench kitchen", sp.error(), kExitFailure);
    } else {
      const double total = sp->env + sp->labels + sp->append + sp->shard_write + sp->merge;
      std::printf(
          "teleport CPU ms per demo (%.1f steps): env %.2f (reset, expert, render, crops, "
          "extras), labels %.2f, Dataset::append %.2f, shard write %.2f, merge %.2f; total "
          "%.2f = %.2f demos/CPU-s\n",
          static_cast<double>(sp->steps) / static_cast<double>(demos), sp->env, sp->labels,
          sp->append, sp->shard_write, sp->merge, total, 1000.0 / total);
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (rc != kExitOk) return rc;

  // Render fps: alternate two states so every frame is drawn.
  const auto pose = env.world().pose(envs::kitchen::kOrange);
  auto moved = pose;
  moved.yaw += 0.5;

  double cpu0 = process_cpu_seconds();
  for (int64_t i = 0; i < frames; ++i) {
    env.set_pose(envs::kitchen::kOrange, i % 2 == 0 ? moved : pose);
    (void)env.frame();
  }
  const double render_s = process_cpu_seconds() - cpu0;
  cpu0 = process_cpu_seconds();
  size_t bytes = 0;
  for (int64_t i = 0; i < frames; ++i) {
    env.set_pose(envs::kitchen::kOrange, i % 2 == 0 ? moved : pose);
    bytes += env.observe().data.size();
  }
  const double crop_s = process_cpu_seconds() - cpu0;
  std::printf("%-34s %12.1f\n", "render fps (320x240 colour + ids)",
              static_cast<double>(frames) / render_s);
  std::printf("%-34s %12.1f   (%zu crop bytes)\n", "observe fps (render + boxes + crops)",
              static_cast<double>(frames) / crop_s, bytes);
  return kExitOk;
}

}  // namespace rpn::cli
