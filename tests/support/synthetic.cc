#include "support/synthetic.h"

#include "rpn/base/rng.h"

namespace rpn::testing {

std::vector<data::Episode> synthetic_episodes(const SyntheticSpec& s) {
  const int n = s.num_objects, e = synthetic_entities(s), p = s.predicates;
  const size_t cells = static_cast<size_t>(e * p);
  std::vector<data::Episode> out;
  Rng rng(s.seed);
  for (int ep = 0; ep < s.episodes; ++ep) {
    data::Episode episode;
    episode.task = "synthetic";
    episode.index = ep;
    episode.seed = static_cast<uint64_t>(ep);
    episode.observation_shape =
        s.images ? std::vector<int64_t>{n, 24, 24, 3} : std::vector<int64_t>{n, s.features};
    const size_t obs =
        s.images ? static_cast<size_t>(n * 24 * 24 * 3) : static_cast<size_t>(n * s.features);
    for (int st = 0; st < s.steps; ++st) {
      data::Step step;
      step.action = st;
      step.observation.assign(obs, 0);
      const int k = static_cast<int>(rng.below(static_cast<uint64_t>(n)));
      const bool bit = rng.bernoulli(0.5);
      const size_t row = obs / static_cast<size_t>(n);
      for (size_t i = 0; i < obs; ++i)
        step.observation[i] = static_cast<uint8_t>(rng.below(2) * (s.images ? 200 : 1));
      step.observation[static_cast<size_t>(k) * row] = s.images ? 255 : 1;
      step.observation[static_cast<size_t>(k) * row + 1] = bit ? (s.images ? 255 : 1) : 0;
      for (int o = 0; o < n; ++o) {
        if (o != k) step.observation[static_cast<size_t>(o) * row] = 0;
      }
      auto& lab = step.labels;
      const int levels = 1 + static_cast<int>(rng.below(3));
      lab.num_levels = levels;
      lab.goal.assign(cells * static_cast<size_t>(levels), 0);
      lab.goal_mask.assign(cells * static_cast<size_t>(levels), 0);
      lab.focus.assign(cells * static_cast<size_t>(levels), 0);
      for (int l = 0; l < levels; ++l) lab.reachable.push_back(l + 1 == levels ? 1 : 0);
      for (int l = 0; l < levels; ++l) {
        const int ent = (k + l) % e, pred = (k + l) % p;
        const size_t c = static_cast<size_t>(l) * cells + static_cast<size_t>(ent * p + pred);
        lab.goal[c] = (l % 2 == 0) ? 1 : 0;
        lab.goal_mask[c] = 1;
        lab.focus[c] = 1;
        // satisfied row: [level, entity, value P, mask P, label]
        std::vector<int32_t> srow(static_cast<size_t>(3 + 2 * p), 0);
        srow[0] = l;
        srow[1] = ent;
        srow[2 + pred] = lab.goal[c];
        srow[2 + p + pred] = 1;
        srow.back() = bit ? 1 : 0;
        lab.satisfied.insert(lab.satisfied.end(), srow.begin(), srow.end());
      }
      if (levels > 1) {
        std::vector<int32_t> drow(static_cast<size_t>(4 + 4 * p), 0);
        drow[0] = 0;
        drow[1] = k % e;
        drow[2] = (k + 1) % e;
        drow[3 + 2 * p + (k + 1) % p] = 1;
        drow.back() = bit ? 1 : 0;
        lab.dependency = drow;
      }
      episode.steps.push_back(std::move(step));
    }
    out.push_back(std::move(episode));
  }
  return out;
}

std::shared_ptr<const std::vector<data::Episode>> shared_episodes(const SyntheticSpec& s) {
  return std::make_shared<const std::vector<data::Episode>>(synthetic_episodes(s));
}

}  // namespace rpn::testing
