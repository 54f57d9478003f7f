// The in-memory dataset container (dataset.h); the file codec is dataset_writer.cc and
// dataset_reader.cc, driven by the schema in dataset_schema.h.

#include "rpn/data/dataset.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <unordered_map>
#include <utility>

#include "rpn/base/check.h"
#include "rpn/base/hash.h"

namespace rpn::data {

int64_t DatasetInfo::observation_size() const {
  int64_t n = 1;
  for (int64_t d : observation_shape) n *= d;
  return n;
}

int64_t DatasetInfo::crop_size() const {
  return has_images() ? observation_shape[1] * observation_shape[2] * observation_shape[3] : 0;
}

void build_crop_table(std::span<const uint8_t> observations, int64_t steps, int64_t objects,
                      int64_t crop_size, int64_t base, CropTable* out) {
  RPN_CHECK(static_cast<int64_t>(observations.size()) == steps * objects * crop_size,
            "crop table of {} bytes for {} x {} x {}", observations.size(), steps, objects,
            crop_size);
  const size_t cs = static_cast<size_t>(crop_size);
  out->crops.clear();
  out->count = 0;
  out->index.resize(static_cast<size_t>(steps * objects));
  // Byte hash -> first local row with that hash; collisions chain through `next`.
  std::unordered_map<uint64_t, int64_t> first;
  std::vector<int64_t> next;
  first.reserve(static_cast<size_t>(objects) * 4);
  for (int64_t k = 0; k < steps * objects; ++k) {
    const uint8_t* c = observations.data() + static_cast<size_t>(k) * cs;
    Hasher h;
    h.add_bytes(c, cs);
    const uint64_t key = h.digest();
    int64_t row = -1;
    auto it = first.find(key);
    if (it != first.end()) {
      for (int64_t r = it->second; r >= 0; r = next[static_cast<size_t>(r)]) {
        if (std::memcmp(out->crops.data() + static_cast<size_t>(r) * cs, c, cs) == 0) {
          row = r;
          break;
        }
      }
    }
    if (row < 0) {
      row = out->count++;
      out->crops.insert(out->crops.end(), c, c + cs);
      if (it == first.end()) {
        first.emplace(key, row);
        next.push_back(-1);
      } else {
        next.push_back(it->second);  // chain: the new row first
        it->second = row;
      }
    }
    RPN_CHECK(base + row < INT32_MAX, "more than 2^31 crops");
    out->index[static_cast<size_t>(k)] = static_cast<int32_t>(base + row);
  }
}

namespace {

size_t u(int64_t v) { return static_cast<size_t>(v); }

}  // namespace

std::span<const uint8_t> Dataset::observation_of(int64_t i) const {
  const size_t n = u(info.observation_size());
  return {observation.data() + u(i) * n, n};
}

std::span<const uint8_t> Dataset::symbolic_of(int64_t i) const {
  const size_t n = u(info.num_cells());
  return {symbolic.data() + u(i) * n, n};
}

std::span<const uint8_t> Dataset::goal_of(int64_t i, int level) const {
  const size_t n = u(info.num_cells());
  return {goal.data() + u(level_offset[u(i)] + level) * n, n};
}

std::span<const uint8_t> Dataset::goal_mask_of(int64_t i, int level) const {
  const size_t n = u(info.num_cells());
  return {goal_mask.data() + u(level_offset[u(i)] + level) * n, n};
}

std::span<const uint8_t> Dataset::focus_of(int64_t i, int level) const {
  const size_t n = u(info.num_cells());
  return {focus.data() + u(level_offset[u(i)] + level) * n, n};
}

bool Dataset::reachable_of(int64_t i, int level) const {
  return reachable[u(level_offset[u(i)] + level)] != 0;
}

int64_t Dataset::num_satisfied_rows(int64_t i) const {
  return satisfied_offset[u(i) + 1] - satisfied_offset[u(i)];
}

int64_t Dataset::num_dependency_rows(int64_t i) const {
  return dependency_offset[u(i) + 1] - dependency_offset[u(i)];
}

std::span<const int32_t> Dataset::satisfied_row(int64_t i, int64_t r) const {
  const size_t w = u(info.satisfied_width());
  return {satisfied.data() + u(satisfied_offset[u(i)] + r) * w, w};
}

std::span<const int32_t> Dataset::dependency_row(int64_t i, int64_t r) const {
  const size_t w = u(info.dependency_width());
  return {dependency.data() + u(dependency_offset[u(i)] + r) * w, w};
}

int64_t Dataset::episode_of(int64_t i) const {
  auto it = std::upper_bound(episode_offset.begin(), episode_offset.end(), i);
  return static_cast<int64_t>(it - episode_offset.begin()) - 1;
}

bool Dataset::is_last_step(int64_t i) const {
  return episode_offset[u(episode_of(i)) + 1] == i + 1;
}

std::vector<int64_t> Dataset::trainable_steps() const {
  std::vector<int64_t> out;
  out.reserve(u(num_steps() - num_episodes()));
  for (int64_t e = 0; e < num_episodes(); ++e) {
    for (int64_t i = episode_offset[u(e)]; i + 1 < episode_offset[u(e) + 1]; ++i) out.push_back(i);
  }
  return out;
}

void Dataset::clear() {
  episode_offset.assign(1, 0);
  goal_offset.assign(1, 0);
  level_offset.assign(1, 0);
  satisfied_offset.assign(1, 0);
  dependency_offset.assign(1, 0);
  for (auto* v :
       {&episode_index, &episode_rejected, &goal_atoms, &action, &satisfied, &dependency}) {
    v->clear();
  }
  episode_seed.clear();
  for (auto* v : {&observation, &symbolic, &goal, &goal_mask, &focus, &reachable}) v->clear();
  for (auto& x : extras) x.data.clear();
}

void Dataset::append(const Episode& ep) {
  const size_t cells = u(info.num_cells());
  RPN_CHECK(ep.observation_shape == info.observation_shape,
            "episode observation shape differs from the dataset's");
  RPN_CHECK(!ep.steps.empty(), "an episode has at least its done step");
  // Extras: fixed by the first step ever appended.
  if (num_steps() == 0) {
    const auto& first = ep.steps.front().extras;
    extras.resize(first.size());
    for (size_t k = 0; k < first.size(); ++k) {
      extras[k].name = first[k].name;
      extras[k].shape = first[k].shape;
      extras[k].data.clear();
    }
  }
  episode_seed.push_back(ep.seed);
  episode_index.push_back(ep.index);
  episode_rejected.push_back(ep.rejected);
  for (const auto& a : ep.goal) {
    goal_atoms.insert(goal_atoms.end(), {a.entity, a.predicate, a.value ? 1 : 0});
  }
  goal_offset.push_back(static_cast<int64_t>(goal_atoms.size() / 3));
  for (const Step& s : ep.steps) {
    RPN_CHECK(s.observation.size() == u(info.observation_size()), "observation size {}",
              s.observation.size());
    RPN_CHECK(s.symbolic.size() == cells, "symbolic size {}", s.symbolic.size());
    RPN_CHECK(s.extras.size() == extras.size(), "extras count differs between steps");
    const StepLabels& l = s.labels;
    RPN_CHECK(l.goal.size() == u(l.num_levels) * cells && l.goal_mask.size() == l.goal.size() &&
                  l.focus.size() == l.goal.size() && l.reachable.size() == u(l.num_levels),
              "label level arrays do not match num_levels {}", l.num_levels);
    RPN_CHECK(l.satisfied.size() % u(info.satisfied_width()) == 0, "satisfied row width");
    RPN_CHECK(l.dependency.size() % u(info.dependency_width()) == 0, "dependency row width");
    action.push_back(s.action);
    observation.insert(observation.end(), s.observation.begin(), s.observation.end());
    symbolic.insert(symbolic.end(), s.symbolic.begin(), s.symbolic.end());
    goal.insert(goal.end(), l.goal.begin(), l.goal.end());
    goal_mask.insert(goal_mask.end(), l.goal_mask.begin(), l.goal_mask.end());
    focus.insert(focus.end(), l.focus.begin(), l.focus.end());
    reachable.insert(reachable.end(), l.reachable.begin(), l.reachable.end());
    level_offset.push_back(static_cast<int64_t>(reachable.size()));
    satisfied.insert(satisfied.end(), l.satisfied.begin(), l.satisfied.end());
    satisfied_offset.push_back(static_cast<int64_t>(satisfied.size() / u(info.satisfied_width())));
    dependency.insert(dependency.end(), l.dependency.begin(), l.dependency.end());
    dependency_offset.push_back(
        static_cast<int64_t>(dependency.size() / u(info.dependency_width())));
    for (size_t k = 0; k < extras.size(); ++k) {
      RPN_CHECK(s.extras[k].name == extras[k].name && s.extras[k].shape == extras[k].shape,
                "extra '{}' differs between steps", s.extras[k].name);
      extras[k].data.insert(extras[k].data.end(), s.extras[k].data.begin(), s.extras[k].data.end());
    }
  }
  episode_offset.push_back(num_steps());
}

namespace {

template <typename T>
void append_vec(std::vector<T>& dst, const std::vector<T>& src) {
  dst.insert(dst.end(), src.begin(), src.end());
}

// dst (n + 1 offsets, last = total) += src offsets shifted by dst's total.
void append_offsets(std::vector<int64_t>& dst, const std::vector<int64_t>& src) {
  const int64_t base = dst.back();
  for (size_t k = 1; k < src.size(); ++k) dst.push_back(base + src[k]);
}

}  // namespace

Status Dataset::append(const Dataset& other) {
  DatasetInfo a = info, b = other.info;
  a.generator_config = b.generator_config = "";
  if (!(a == b)) {
    return Error{fmt::format("datasets differ in task, domain, shapes or provenance ('{}' vs '{}')",
                             info.task, other.info.task)};
  }
  if (num_steps() > 0 && other.num_steps() > 0) {
    bool same = extras.size() == other.extras.size();
    for (size_t k = 0; same && k < extras.size(); ++k) {
      same = extras[k].name == other.extras[k].name && extras[k].shape == other.extras[k].shape;
    }
    if (!same) return Error{"datasets differ in their extra arrays"};
  } else if (num_steps() == 0) {
    extras.clear();
    for (const auto& x : other.extras) extras.push_back({x.name, x.shape, {}});
  }
  append_offsets(episode_offset, other.episode_offset);
  append_vec(episode_seed, other.episode_seed);
  append_vec(episode_index, other.episode_index);
  append_vec(episode_rejected, other.episode_rejected);
  append_offsets(goal_offset, other.goal_offset);
  append_vec(goal_atoms, other.goal_atoms);
  append_vec(action, other.action);
  append_vec(observation, other.observation);
  append_vec(symbolic, other.symbolic);
  append_offsets(level_offset, other.level_offset);
  append_vec(goal, other.goal);
  append_vec(goal_mask, other.goal_mask);
  append_vec(focus, other.focus);
  append_vec(reachable, other.reachable);
  append_offsets(satisfied_offset, other.satisfied_offset);
  append_vec(satisfied, other.satisfied);
  append_offsets(dependency_offset, other.dependency_offset);
  append_vec(dependency, other.dependency);
  for (size_t k = 0; k < other.extras.size(); ++k) append_vec(extras[k].data, other.extras[k].data);
  return ok_status();
}

Episode Dataset::episode(int64_t e) const {
  Episode ep;
  ep.task = info.task;
  ep.seed = episode_seed[u(e)];
  ep.index = episode_index[u(e)];
  ep.rejected = episode_rejected[u(e)];
  ep.observation_shape = info.observation_shape;
  for (int64_t g = goal_offset[u(e)]; g < goal_offset[u(e) + 1]; ++g) {
    ep.goal.push_back(
        {goal_atoms[u(3 * g)], goal_atoms[u(3 * g + 1)], goal_atoms[u(3 * g + 2)] != 0});
  }
  const size_t cells = u(info.num_cells());
  for (int64_t i = episode_offset[u(e)]; i < episode_offset[u(e) + 1]; ++i) {
    Step s;
    s.action = action[u(i)];
    auto obs = observation_of(i);
    s.observation.assign(obs.begin(), obs.end());
    auto sym = symbolic_of(i);
    s.symbolic.assign(sym.begin(), sym.end());
    for (const auto& x : extras) {
      int64_t n = 1;
      for (int64_t d : x.shape) n *= d;
      envs::NamedArray a;
      a.name = x.name;
      a.shape = x.shape;
      a.data.assign(x.data.begin() + static_cast<std::ptrdiff_t>(u(i) * u(n)),
                    x.data.begin() + static_cast<std::ptrdiff_t>(u(i + 1) * u(n)));
      s.extras.push_back(std::move(a));
    }
    StepLabels& l = s.labels;
    l.num_levels = num_levels(i);
    const size_t l0 = u(level_offset[u(i)]), l1 = u(level_offset[u(i) + 1]);
    l.goal.assign(goal.begin() + static_cast<std::ptrdiff_t>(l0 * cells),
                  goal.begin() + static_cast<std::ptrdiff_t>(l1 * cells));
    l.goal_mask.assign(goal_mask.begin() + static_cast<std::ptrdiff_t>(l0 * cells),
                       goal_mask.begin() + static_cast<std::ptrdiff_t>(l1 * cells));
    l.focus.assign(focus.begin() + static_cast<std::ptrdiff_t>(l0 * cells),
                   focus.begin() + static_cast<std::ptrdiff_t>(l1 * cells));
    l.reachable.assign(reachable.begin() + static_cast<std::ptrdiff_t>(l0),
                       reachable.begin() + static_cast<std::ptrdiff_t>(l1));
    const size_t sw = u(info.satisfied_width()), dw = u(info.dependency_width());
    l.satisfied.assign(
        satisfied.begin() + static_cast<std::ptrdiff_t>(u(satisfied_offset[u(i)]) * sw),
        satisfied.begin() + static_cast<std::ptrdiff_t>(u(satisfied_offset[u(i) + 1]) * sw));
    l.dependency.assign(
        dependency.begin() + static_cast<std::ptrdiff_t>(u(dependency_offset[u(i)]) * dw),
        dependency.begin() + static_cast<std::ptrdiff_t>(u(dependency_offset[u(i) + 1]) * dw));
    ep.steps.push_back(std::move(s));
  }
  return ep;
}
DatasetSizes& DatasetSizes::operator+=(const DatasetSizes& o) {
  episodes += o.episodes;
  steps += o.steps;
  levels += o.levels;
  satisfied_rows += o.satisfied_rows;
  dependency_rows += o.dependency_rows;
  goal_atoms += o.goal_atoms;
  crops += o.crops;
  return *this;
}

DatasetSizes Dataset::sizes() const {
  DatasetSizes s;
  s.episodes = num_episodes();
  s.steps = num_steps();
  s.levels = num_levels_total();
  s.satisfied_rows = satisfied_offset.back();
  s.dependency_rows = dependency_offset.back();
  s.goal_atoms = goal_offset.back();
  if (info.has_images()) {
    CropTable t;
    const int64_t n = info.observation_shape[0], obs = info.observation_size();
    for (int64_t e = 0; e < num_episodes(); ++e) {
      const int64_t b = episode_offset[u(e)], steps = episode_offset[u(e) + 1] - b;
      build_crop_table({observation.data() + u(b * obs), u(steps * obs)}, steps, n,
                       info.crop_size(), 0, &t);
      s.crops += t.count;
    }
  }
  return s;
}

std::vector<ExtraSpec> Dataset::extra_specs() const {
  std::vector<ExtraSpec> out;
  for (const auto& x : extras) out.push_back({x.name, x.shape});
  return out;
}
std::string content_hash(const Dataset& d) {
  Hasher h;
  h.add_span<int64_t>(d.episode_offset);
  h.add_span<uint64_t>(d.episode_seed);
  h.add_span<int32_t>(d.action);
  h.add_span<uint8_t>(d.observation);
  h.add_span<uint8_t>(d.symbolic);
  h.add_span<int64_t>(d.level_offset);
  h.add_span<uint8_t>(d.goal);
  h.add_span<uint8_t>(d.goal_mask);
  h.add_span<uint8_t>(d.focus);
  h.add_span<uint8_t>(d.reachable);
  h.add_span<int32_t>(d.satisfied);
  h.add_span<int32_t>(d.dependency);
  return h.hex();
}

}  // namespace rpn::data
