#include "support/image_dataset.h"

#include <utility>

#include "rpn/base/rng.h"
#include "rpn/data/recorder.h"
#include "support/toy_env.h"

namespace rpn::testing {

data::DatasetInfo toy_info_with_shape(const envs::Env& env, std::vector<int64_t> shape) {
  data::DatasetInfo info;
  info.task = env.task().name;
  info.domain = env.task().domain;
  info.num_objects = env.domain()->num_objects();
  info.num_entities = env.domain()->num_entities();
  info.num_predicates = env.domain()->num_predicates();
  info.observation_shape = std::move(shape);
  for (const auto& a : env.action_names()) info.action_names.push_back(a);
  info.done_action = env.done_action();
  info.seed = 11;
  info.generator_config = R"({"demos":20})";
  info.git_revision = "test";
  return info;
}

data::DatasetInfo toy_image_info(const envs::Env& env) {
  return toy_info_with_shape(env, {ToyDoorsEnv::kObjects, 4, 4, 3});
}

data::Dataset toy_image_dataset(int episodes, uint64_t seed) {
  ToyDoorsEnv env(3);
  data::Dataset d;
  d.info = toy_image_info(env);
  const int64_t n = ToyDoorsEnv::kObjects, cs = 4 * 4 * 3;
  for (int i = 0; i < episodes; ++i) {
    auto ep =
        *data::record_demonstration(env, derive_seed(seed, "demo", static_cast<uint64_t>(i)), i);
    ep.observation_shape = d.info.observation_shape;
    for (size_t s = 0; s < ep.steps.size(); ++s) {
      auto& obs = ep.steps[s].observation;
      obs.assign(static_cast<size_t>(n * cs), 0);
      for (int64_t o = 0; o < n; ++o) {
        const uint64_t era = o == 0 ? 0 : static_cast<uint64_t>(s) / static_cast<uint64_t>(o + 1);
        Rng rng(derive_seed(o == 0 ? 0 : seed + static_cast<uint64_t>(i), "crop",
                            static_cast<uint64_t>(o) * 1000 + era));
        for (int64_t k = 0; k < cs; ++k) {
          obs[static_cast<size_t>(o * cs + k)] = static_cast<uint8_t>(rng.below(256));
        }
      }
    }
    d.append(ep);
  }
  return d;
}

}  // namespace rpn::testing
