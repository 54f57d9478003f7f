#include "rpn/eval/evaluate.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

#include "rpn/base/hash.h"
#include "rpn/base/progress.h"
#include "rpn/base/rng.h"
#include "rpn/base/timer.h"
#include "rpn/envs/expert.h"

namespace rpn::eval {

// Episodes per evaluation (trials x seeds), docs/decisions.md RL-4: the paper's 1000 x 5 and far
// more, while the per-episode records stay within a few GiB.
constexpr int64_t kMaxEpisodes = 10'000'000;

Status EvalOptions::validate() const {
  if (trials < 1 || trials > 10'000'000)
    return Error{fmt::format("trials {} not in [1, 10^7]", trials)};
  if (seeds < 1 || seeds > 1000) return Error{fmt::format("seeds {} not in [1, 1000]", seeds)};
  // Every episode's result is kept for aggregation: bound the total before allocating it.
  if (int64_t{trials} * seeds > kMaxEpisodes) {
    return Error{fmt::format("trials x seeds = {} episodes exceeds the limit {}",
                             int64_t{trials} * seeds, kMaxEpisodes)};
  }
  if (workers < 1 || workers > 256)
    return Error{fmt::format("workers {} not in [1, 256]", workers)};
  if (max_planner_calls < 0)
    return Error{fmt::format("max planner calls {} < 0", max_planner_calls)};
  if (max_expert_tries < 1) return Error{fmt::format("max expert tries {} < 1", max_expert_tries)};
  return ok_status();
}

namespace {

// What one trial leaves for aggregation.
struct TrialRecord {
  uint64_t instance_seed = 0;
  int rejected = 0;
  EpisodeResult episode;
};

// Runs every trial, in a fixed order (seed-major): workers take the next index from a counter
// and write their record into its slot, so the records do not depend on scheduling. Errors: the
// first failing trial in that order.
Result<std::vector<TrialRecord>> run_trials(
    const EvalOptions& options, std::vector<std::unique_ptr<envs::Env>>& envs,
    std::vector<std::unique_ptr<planning::Planner>>& planners, const std::string& task,
    int max_planner_calls) {
  const int64_t total = static_cast<int64_t>(options.seeds) * options.trials;
  std::vector<TrialRecord> records(static_cast<size_t>(total));
  std::atomic<int64_t> next{0};
  std::mutex error_mu;
  std::optional<Error> first_error;
  int64_t first_error_index = total;
  Progress progress("eval " + task, total, !options.progress);

  auto work = [&](int w) {
    envs::Env& env = *envs[static_cast<size_t>(w)];
    planning::Planner& planner = *planners[static_cast<size_t>(w)];
    EpisodeOptions eo;
    eo.max_planner_calls = max_planner_calls;
    for (int64_t i = next.fetch_add(1); i < total; i = next.fetch_add(1)) {
      const uint64_t seed = options.first_seed + static_cast<uint64_t>(i / options.trials);
      const auto trial = static_cast<uint64_t>(i % options.trials);
      auto inst = draw_trial(env, seed, trial, options.max_expert_tries);
      if (!inst.ok()) {
        std::lock_guard<std::mutex> lock(error_mu);
        if (i < first_error_index) {
          first_error_index = i;
          first_error =
              Error{fmt::format("eval seed {} trial {}: {}", seed, trial, inst.error().message)};
        }
        progress.advance();
        continue;
      }
      TrialRecord& rec = records[static_cast<size_t>(i)];
      rec.instance_seed = inst->seed;
      rec.rejected = inst->rejected;
      rec.episode = run_episode(env, planner, eo);
      progress.advance();
    }
  };
  if (options.workers == 1) {
    work(0);
  } else {
    std::vector<std::thread> threads;
    for (int w = 0; w < options.workers; ++w) threads.emplace_back(work, w);
    for (auto& t : threads) t.join();
  }
  progress.finish();
  if (first_error) return *first_error;
  return records;
}

// Aggregates per seed, then mean and standard error over the seeds, into `report`.
void aggregate(const EvalOptions& options, const std::vector<TrialRecord>& records,
               EvalReport& report) {
  std::vector<double> latencies;
  Hasher hasher;
  int64_t success_actions = 0, successes = 0;
  for (int s = 0; s < options.seeds; ++s) {
    SeedStats st;
    st.seed = options.first_seed + static_cast<uint64_t>(s);
    st.trials = options.trials;
    double completion = 0, actions = 0, calls = 0;
    for (int t = 0; t < options.trials; ++t) {
      const auto& rec = records[static_cast<size_t>(s) * options.trials + t];
      const auto& ep = rec.episode;
      st.outcomes[static_cast<size_t>(ep.outcome)]++;
      completion += ep.subgoal_completion;
      actions += ep.primitive_actions;
      calls += ep.planner_calls;
      st.expert_rejections += rec.rejected;
      latencies.insert(latencies.end(), ep.latency_ms.begin(), ep.latency_ms.end());
      if (ep.outcome == Outcome::kSuccess) {
        success_actions += ep.primitive_actions;
        ++successes;
      } else if (report.failures.size() < EvalReport::kMaxListedFailures) {
        report.failures.push_back({st.seed, t, ep.outcome, ep.detail});
      }
      hasher.add<uint64_t>(st.seed);
      hasher.add<int32_t>(t);
      hasher.add<uint64_t>(rec.instance_seed);
      hasher.add<uint8_t>(static_cast<uint8_t>(ep.outcome));
      hasher.add<int32_t>(ep.planner_calls);
      hasher.add<int32_t>(ep.primitive_actions);
    }
    const double n = options.trials;
    st.success_rate = st.outcomes[static_cast<size_t>(Outcome::kSuccess)] / n;
    st.subgoal_completion = completion / n;
    st.mean_primitive_actions = actions / n;
    st.mean_planner_calls = calls / n;
    report.expert_rejections += st.expert_rejections;
    report.per_seed.push_back(st);
  }
  auto over_seeds = [&](auto get) {
    std::vector<double> v;
    for (const auto& st : report.per_seed) v.push_back(get(st));
    return mean_se(v);
  };
  report.success_rate = over_seeds([](const SeedStats& s) { return s.success_rate; });
  report.subgoal_completion = over_seeds([](const SeedStats& s) { return s.subgoal_completion; });
  for (int o = 0; o < kNumOutcomes; ++o) {
    report.outcome_rate[static_cast<size_t>(o)] = over_seeds([&](const SeedStats& s) {
      return s.outcomes[static_cast<size_t>(o)] / static_cast<double>(s.trials);
    });
  }
  report.primitive_actions =
      over_seeds([](const SeedStats& s) { return s.mean_primitive_actions; });
  report.planner_calls = over_seeds([](const SeedStats& s) { return s.mean_planner_calls; });
  report.primitive_actions_success.mean =
      successes > 0 ? static_cast<double>(success_actions) / static_cast<double>(successes) : 0.0;
  report.decisions = static_cast<int64_t>(latencies.size());
  report.latency_p50_ms = percentile(latencies, 0.50);
  report.latency_p99_ms = percentile(latencies, 0.99);
  report.outcomes_hash = hasher.hex();
}

}  // namespace

Result<envs::SolvableInstance> draw_trial(envs::Env& env, uint64_t seed, uint64_t trial,
                                          int max_tries) {
  return envs::draw_solvable(env, derive_seed(seed, "eval", trial), max_tries);
}

Result<EvalReport> evaluate(const EvalOptions& options, const EnvFactory& make_env,
                            const PlannerFactory& make_planner) {
  RPN_RETURN_IF_ERROR(options.validate());
  const Stopwatch wall;
  const double cpu0 = process_cpu_seconds();

  // One env and one planner per worker; build them all up front so factory errors surface here.
  std::vector<std::unique_ptr<envs::Env>> envs;
  std::vector<std::unique_ptr<planning::Planner>> planners;
  for (int w = 0; w < options.workers; ++w) {
    auto e = make_env();
    if (!e.ok()) return e.error();
    RPN_RETURN_IF_ERROR((*e)->set_freeze_distractors(options.freeze_distractors));
    auto p = make_planner();
    if (!p.ok()) return p.error();
    envs.push_back(std::move(*e));
    planners.push_back(std::move(*p));
  }
  EvalReport report;
  report.task = envs[0]->task().name;
  report.planner = std::string(planners[0]->name());
  report.options = options;
  report.max_planner_calls =
      options.max_planner_calls > 0 ? options.max_planner_calls : envs[0]->task().max_planner_calls;

  auto records = run_trials(options, envs, planners, report.task, report.max_planner_calls);
  if (!records.ok()) return records.error();
  aggregate(options, *records, report);
  report.wall_seconds = wall.seconds();
  report.cpu_seconds = process_cpu_seconds() - cpu0;
  return report;
}

nlohmann::json report_to_json(const EvalReport& r, const nlohmann::json& provenance,
                              const nlohmann::json& model) {
  using nlohmann::json;
  auto ms = [](const MeanSe& m) { return json{{"mean", m.mean}, {"se", m.se}}; };
  json errors = json::object();
  for (Outcome o : kAllOutcomes) {
    if (o == Outcome::kSuccess) continue;
    errors[std::string(outcome_key(o))] = ms(r.outcome_rate[static_cast<size_t>(o)]);
  }
  json seeds = json::array();
  for (const auto& s : r.per_seed) {
    json counts = json::object();
    for (Outcome o : kAllOutcomes) {
      counts[std::string(outcome_key(o))] = s.outcomes[static_cast<size_t>(o)];
    }
    seeds.push_back({{"seed", s.seed},
                     {"trials", s.trials},
                     {"success_rate", s.success_rate},
                     {"subgoal_completion", s.subgoal_completion},
                     {"outcomes", counts},
                     {"mean_primitive_actions", s.mean_primitive_actions},
                     {"mean_planner_calls", s.mean_planner_calls},
                     {"expert_rejections", s.expert_rejections}});
  }
  std::vector<uint64_t> seed_list;
  for (const auto& s : r.per_seed) seed_list.push_back(s.seed);
  json failures = json::array();
  for (const auto& f : r.failures) {
    failures.push_back({{"seed", f.seed},
                        {"trial", f.trial},
                        {"outcome", std::string(outcome_key(f.outcome))},
                        {"detail", f.detail}});
  }
  json out = json{
      {"format", "rpn-eval-results"},
      {"version", 1},
      {"task", r.task},
      {"planner", r.planner},
      {"config",
       {{"trials", r.options.trials},
        {"seeds", seed_list},
        {"workers", r.options.workers},
        {"max_planner_calls", r.max_planner_calls},
        {"max_expert_tries", r.options.max_expert_tries},
        {"seed_scheme",
         "trial t of eval seed s: base = derive_seed(s, \"eval\", t); instances "
         "attempt_seed(base, a), a = 0, 1, ... until the expert solves one"}}},
      {"model", model},
      {"success_rate", ms(r.success_rate)},
      {"subgoal_completion", ms(r.subgoal_completion)},
      {"errors", errors},
      {"primitive_actions", ms(r.primitive_actions)},
      {"primitive_actions_success", r.primitive_actions_success.mean},
      {"planner_calls", ms(r.planner_calls)},
      {"latency_ms",
       {{"p50", r.latency_p50_ms}, {"p99", r.latency_p99_ms}, {"decisions", r.decisions}}},
      {"expert_rejections", r.expert_rejections},
      {"outcomes_hash", r.outcomes_hash},
      {"per_seed", seeds},
      {"failures", failures},
      {"timing", {{"wall_seconds", r.wall_seconds}, {"cpu_seconds", r.cpu_seconds}}},
      {"provenance", provenance},
  };
  if (r.options.freeze_distractors) out["config"]["freeze_distractors"] = true;
  return out;
}

std::string format_report(const EvalReport& r) {
  auto pct = [](const MeanSe& m) {
    return fmt::format("{:6.2f} +- {:4.2f}", 100 * m.mean, 100 * m.se);
  };
  std::string out;
  out += fmt::format("task {}  planner {}  {} seeds x {} trials  (limit {} planner calls)\n",
                     r.task, r.planner, r.per_seed.size(), r.options.trials, r.max_planner_calls);
  out += fmt::format("  {:<22} {}  %\n", "success rate", pct(r.success_rate));
  out += fmt::format("  {:<22} {}  %\n", "subgoal completion", pct(r.subgoal_completion));
  out += "  errors (% of episodes):\n";
  for (Outcome o : kAllOutcomes) {
    if (o == Outcome::kSuccess) continue;
    out += fmt::format("    {:<20} {}\n", outcome_name(o),
                       pct(r.outcome_rate[static_cast<size_t>(o)]));
  }
  out += fmt::format("  {:<22} {:.2f} per episode, {:.2f} per success\n", "primitive actions",
                     r.primitive_actions.mean, r.primitive_actions_success.mean);
  out += fmt::format("  {:<22} {:.2f} per episode\n", "planner calls", r.planner_calls.mean);
  out += fmt::format("  {:<22} p50 {:.4f} ms  p99 {:.4f} ms  ({} decisions)\n", "planning latency",
                     r.latency_p50_ms, r.latency_p99_ms, r.decisions);
  out += fmt::format("  {:<22} {}\n", "expert rejections", r.expert_rejections);
  out += fmt::format("  {:<22} {:.1f} s wall, {:.1f} s cpu, outcomes hash {}\n", "time",
                     r.wall_seconds, r.cpu_seconds, r.outcomes_hash);
  // A few unsuccessful trials to replay with `rpn plan --seed S --trial T` (all in --out).
  constexpr size_t kShown = 10;
  if (!r.failures.empty()) out += "  failures (replay with rpn plan --seed S --trial T):\n";
  for (size_t i = 0; i < r.failures.size() && i < kShown; ++i) {
    const FailedTrial& f = r.failures[i];
    out += fmt::format("    seed {} trial {}: {}{}{}\n", f.seed, f.trial, outcome_name(f.outcome),
                       f.detail.empty() ? "" : ": ", f.detail);
  }
  int64_t failed = 0;
  for (const auto& st : r.per_seed) {
    failed += st.trials - st.outcomes[static_cast<size_t>(Outcome::kSuccess)];
  }
  if (failed > static_cast<int64_t>(kShown)) {
    out += fmt::format("    ({} in all; --out lists the first {})\n", failed, r.failures.size());
  }
  return out;
}

}  // namespace rpn::eval
