#include "rpn/data/recorder.h"

#include <fmt/format.h>

#include "rpn/data/labels.h"

namespace rpn::data {

namespace {

// The state before an action (or the final state), labelled with `trace`. The observation's
// shape goes to `ep` (observing can be costly: the kitchen renders a frame).
Step record_step(const envs::Env& env, const symbolic::ExtendedTrace& trace, int action,
                 Episode& ep) {
  Step s;
  s.action = action;
  envs::Observation obs = env.observe();
  if (ep.observation_shape.empty()) ep.observation_shape = obs.shape;
  s.observation = std::move(obs.data);
  s.symbolic = env.symbolic_state();
  s.extras = env.extras();
  s.labels = serialize_trace(*env.domain(), trace, env.problem().dependencies, s.symbolic);
  return s;
}

}  // namespace

Recording record_expert(envs::Env& env) {
  Recording rec;
  Episode& ep = rec.episode;
  ep.task = env.task().name;
  ep.goal = env.problem().goal;

  // The same traces run_expert executes (parse_plan is deterministic and cheap); if the plan is
  // invalid run_expert fails before any action.
  auto parsed = symbolic::parse_plan(env.problem().steps);
  rec.expert = envs::run_expert(env, [&](int k, int action) {
    ep.steps.push_back(record_step(env, (*parsed)[static_cast<size_t>(k)], action, ep));
  });
  if (!rec.expert.ok()) return rec;
  // The end-of-sequence step: labels of the last extended trace in the final state.
  ep.steps.push_back(record_step(env, rec.expert.traces.back(), env.done_action(), ep));
  return rec;
}

Result<Episode> record_demonstration(envs::Env& env, uint64_t base_seed, int index,
                                     const DemoOptions& options) {
  if (options.max_tries < 1) return Error{"record_demonstration: max_tries must be >= 1"};
  std::string last;
  for (int t = 0; t < options.max_tries; ++t) {
    const uint64_t seed = envs::attempt_seed(base_seed, t);
    env.reset(seed);
    Recording rec = record_expert(env);
    if (rec.expert.ok()) {
      rec.episode.seed = seed;
      rec.episode.index = index;
      rec.episode.rejected = t;
      return std::move(rec.episode);
    }
    if (rec.expert.status == envs::ExpertStatus::kBadPlan) {
      return Error{
          fmt::format("{}: demonstration {}: {}", env.task().name, index, rec.expert.reason)};
    }
    last = rec.expert.reason;
  }
  return Error{
      fmt::format("{}: demonstration {}: no expert-solvable instance in {} tries (last: {})",
                  env.task().name, index, options.max_tries, last)};
}

}  // namespace rpn::data
