#include "rpn/data/generate.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <vector>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/base/progress.h"
#include "rpn/base/provenance.h"
#include "rpn/base/rng.h"
#include "rpn/base/timer.h"
#include "rpn/data/dataset.h"
#include "rpn/data/recorder.h"

namespace rpn::data {

Status GenerateOptions::validate() const {
  if (task.empty()) return Error{"--task is required"};
  if (demos < 1 || demos > 100'000'000) {
    return Error{fmt::format("--demos must be in [1, 100000000], got {}", demos)};
  }
  if (workers < 1 || workers > 256) {
    return Error{fmt::format("--workers must be in [1, 256], got {}", workers)};
  }
  if (shard_size < 1) return Error{fmt::format("--shard-size must be >= 1, got {}", shard_size)};
  if (max_tries < 1) return Error{fmt::format("--max-tries must be >= 1, got {}", max_tries)};
  if (out.empty()) return Error{"--out is required"};
  if (tasks < 0 || tasks > demos) {
    return Error{fmt::format("--tasks must be in [0, --demos = {}], got {}", demos, tasks)};
  }
  if (tasks > 0 && demos % tasks != 0) {
    return Error{fmt::format("--tasks {}: --demos {} is not a multiple of it", tasks, demos)};
  }
  return ok_status();
}

namespace {

namespace fs = std::filesystem;

struct Shard {
  int index = 0;
  int64_t first = 0;  // first demonstration
  int64_t count = 0;
  fs::path path;
  std::string config;  // generator_config of the shard file
};

// The ablation switches, only when set (default configs are unchanged).
void add_switches(const GenerateOptions& o, nlohmann::json& j) {
  if (o.freeze_distractors) j["freeze_distractors"] = true;
  if (o.tasks > 0) {
    j["tasks"] = o.tasks;
    j["task_seed"] = "derive_seed(seed, \"task\", i / (demos / tasks))";
  }
}

// Demonstration i's task seed under --tasks, else none.
std::optional<uint64_t> task_seed_of(const GenerateOptions& o, int64_t i) {
  if (o.tasks <= 0) return std::nullopt;
  return derive_seed(o.seed, "task", static_cast<uint64_t>(i / (o.demos / o.tasks)));
}

// Applies the switches to an env (an error for a domain without them).
Status configure_env(envs::Env& env, const GenerateOptions& o) {
  env.set_teleport(o.teleport);
  RPN_RETURN_IF_ERROR(env.set_freeze_distractors(o.freeze_distractors));
  return env.set_task_seed(task_seed_of(o, 0));
}

std::string shard_config(const GenerateOptions& o, const Shard& s, int generator_version) {
  nlohmann::json j = {{"task", o.task},       {"seed", o.seed},           {"first_demo", s.first},
                      {"num_demos", s.count}, {"max_tries", o.max_tries}, {"shard", s.index}};
  if (o.teleport) j["teleport"] = true;
  add_switches(o, j);
  if (generator_version != 1) j["generator_version"] = generator_version;  // 1: as before D-14
  return j.dump();
}

// The merged file's generator_config also names the domain's entities and predicates; the
// writer stores them as the entity_names / predicate_names attributes (docs/data-format.md).
std::string dataset_config(const GenerateOptions& o, const symbolic::Domain& domain,
                           int generator_version) {
  nlohmann::json j = {{"task", o.task},
                      {"generator_version", generator_version},
                      {"demos", o.demos},
                      {"seed", o.seed},
                      {"shard_size", o.shard_size},
                      {"max_tries", o.max_tries},
                      {"demo_seed", "derive_seed(seed, \"demo\", i)"},
                      {"retry_seed", "derive_seed(demo_seed, \"retry\", t) for attempt t >= 1"}};
  if (o.teleport) j["teleport"] = true;
  add_switches(o, j);
  for (int e = 0; e < domain.num_entities(); ++e)
    j["entity_names"].push_back(domain.entity_name(e));
  for (int p = 0; p < domain.num_predicates(); ++p) {
    j["predicate_names"].push_back(domain.predicate(p).name);
  }
  return j.dump();
}

// The dataset-level attributes for a task, from one of its envs.
DatasetInfo task_info(envs::Env& env, const GenerateOptions& o) {
  DatasetInfo info;
  info.task = env.task().name;
  info.domain = env.task().domain;
  info.num_objects = env.domain()->num_objects();
  info.num_entities = env.domain()->num_entities();
  info.num_predicates = env.domain()->num_predicates();
  env.reset(derive_seed(o.seed, "demo", 0));
  info.observation_shape = env.observe().shape;
  for (const auto& a : env.action_names()) info.action_names.push_back(a);
  info.done_action = env.done_action();
  info.seed = o.seed;
  info.git_revision = git_revision();
  return info;
}

constexpr std::string_view kChecksumSuffix = ".sha256";

// The files generate writes into "<out>.parts": shard-NNNNN.h5 and its shard-NNNNN.h5.sha256.
bool is_part_file(std::string_view name) {
  constexpr std::string_view kPrefix = "shard-", kSuffix = ".h5";
  if (name.ends_with(kChecksumSuffix)) name.remove_suffix(kChecksumSuffix.size());
  if (name.size() < kPrefix.size() + 5 + kSuffix.size() || !name.starts_with(kPrefix) ||
      !name.ends_with(kSuffix)) {
    return false;
  }
  const auto digits = name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
  return std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// The SHA-256 of a finished shard's bytes, recorded beside it once the shard is in place
// (docs/decisions.md RL-5).
fs::path checksum_of(const fs::path& shard) {
  return fs::path(shard.string() + std::string(kChecksumSuffix));
}

// A finished shard of an earlier run is reused when its bytes have the checksum recorded when it
// was finished and its attributes match this run exactly; anything else is regenerated.
bool reusable(const Shard& s, const DatasetInfo& want) {
  std::error_code ec;
  if (!fs::is_regular_file(s.path, ec)) return false;
  auto recorded = read_file(checksum_of(s.path));
  auto actual = sha256_file(s.path);
  if (!recorded.ok() || !actual.ok() || *recorded != *actual + "\n") return false;
  auto info = read_dataset_info(s.path);
  if (!info.ok()) return false;
  DatasetInfo w = want;
  w.generator_config = s.config;
  return *info == w && read_dataset_sizes(s.path).ok();
}

// Removes a shard and its checksum, so that the next run regenerates it.
void discard_shard(const fs::path& shard) {
  std::error_code ec;
  fs::remove(checksum_of(shard), ec);
  fs::remove(shard, ec);
}

// `d` is the worker's buffer, reused across shards (keeps its capacity).
Status generate_shard(envs::Env& env, const GenerateOptions& o, const DatasetInfo& base,
                      const Shard& s, const std::atomic<bool>& stop, Progress& progress,
                      Dataset& d) {
  discard_shard(s.path);  // an earlier, unverifiable version
  d.clear();
  d.info = base;
  d.info.generator_config = s.config;
  for (int64_t i = s.first; i < s.first + s.count; ++i) {
    if (stop.load()) return ok_status();
    DemoOptions demo{.max_tries = o.max_tries};
    RPN_RETURN_IF_ERROR(env.set_task_seed(task_seed_of(o, i)));
    auto ep = record_demonstration(env, derive_seed(o.seed, "demo", static_cast<uint64_t>(i)),
                                   static_cast<int>(i), demo);
    if (!ep.ok()) return ep.error();
    d.append(*ep);
    progress.advance();
  }
  RPN_RETURN_IF_ERROR(write_dataset(s.path, d, WriteOptions{.compress = false}));
  // The shard is finished once its checksum is recorded.
  auto sha = sha256_file(s.path);
  if (!sha.ok()) return sha.error();
  return write_file_atomic(checksum_of(s.path), *sha + "\n");
}

}  // namespace

Result<GenerateStats> generate_dataset(const envs::TaskRegistry& registry,
                                       const GenerateOptions& o) {
  RPN_RETURN_IF_ERROR(o.validate());
  Stopwatch wall;
  const double cpu0 = process_cpu_seconds();
  if (registry.find(o.task) == nullptr) {
    return Error{fmt::format("unknown task '{}' (valid: {})", o.task, registry.names())};
  }
  std::error_code ec;
  RPN_RETURN_IF_ERROR(check_output_file(o.out, o.force));

  // The parts directory next to the output; creating it checks that the location is writable.
  const fs::path parts = fs::path(o.out.string() + ".parts");
  if (o.force) RPN_RETURN_IF_ERROR(clear_owned_directory(parts, is_part_file, "parts directory"));
  fs::create_directories(parts, ec);
  if (ec || !fs::is_directory(parts)) {
    return Error{
        fmt::format("cannot create {}: {}", parts.string(), ec ? ec.message() : "not a directory")};
  }
  {
    const fs::path probe = parts / ".probe";
    std::FILE* f = std::fopen(probe.c_str(), "w");
    if (f == nullptr) return Error{fmt::format("{} is not writable", parts.string())};
    std::fclose(f);
    fs::remove(probe, ec);
  }
  // Temporaries of an interrupted run (shard files are written to a sibling, then renamed).
  for (const auto& entry : fs::directory_iterator(parts, ec)) {
    const auto temp = parse_temp_name(entry.path().filename().string());
    if (temp && is_part_file(temp->target)) remove_stale_temps(parts / temp->target);
  }

  auto first_env = registry.make(o.task);
  if (!first_env.ok()) return first_env.error();
  RPN_RETURN_IF_ERROR(configure_env(**first_env, o));
  const DatasetInfo base = task_info(**first_env, o);
  // Kept apart: the env itself moves into a worker below.
  const symbolic::DomainPtr domain = (*first_env)->domain();
  const int generator_version = (*first_env)->task().generator_version;

  // Fixed shards; finished ones from an earlier run are kept.
  std::vector<Shard> shards;
  for (int64_t first = 0, k = 0; first < o.demos; first += o.shard_size, ++k) {
    Shard s;
    s.index = static_cast<int>(k);
    s.first = first;
    s.count = std::min<int64_t>(o.shard_size, o.demos - first);
    s.path = parts / fmt::format("shard-{:05d}.h5", k);
    s.config = shard_config(o, s, generator_version);
    shards.push_back(std::move(s));
  }
  Progress progress("generate", o.demos, o.quiet);
  std::vector<const Shard*> todo;
  GenerateStats stats;
  stats.shards = static_cast<int>(shards.size());
  for (const Shard& s : shards) {
    if (reusable(s, base)) {
      ++stats.shards_reused;
      progress.advance(s.count);
    } else {
      todo.push_back(&s);
    }
  }

  // Workers pull shards in order; the first error stops them all.
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::optional<Error> failure;
  auto worker = [&](std::unique_ptr<envs::Env> env) {
    if (!env) {
      auto made = registry.make(o.task);
      if (!made.ok()) {
        std::lock_guard lock(mu);
        if (!failure) failure = made.error();
        stop = true;
        return;
      }
      env = std::move(*made);
      if (Status st = configure_env(*env, o); !st.ok()) {
        std::lock_guard lock(mu);
        if (!failure) failure = st.error();
        stop = true;
        return;
      }
    }
    Dataset buffer;
    for (size_t k = next++; k < todo.size() && !stop.load(); k = next++) {
      Status st = generate_shard(*env, o, base, *todo[k], stop, progress, buffer);
      if (!st.ok()) {
        std::lock_guard lock(mu);
        if (!failure) failure = st.error();
        stop = true;
      }
    }
  };
  const int nthreads =
      static_cast<int>(std::min<size_t>(static_cast<size_t>(o.workers), todo.size()));
  if (nthreads == 1) {
    worker(std::move(*first_env));
  } else if (nthreads > 1) {
    std::vector<std::thread> threads;
    threads.emplace_back(worker, std::move(*first_env));
    for (int t = 1; t < nthreads; ++t) threads.emplace_back(worker, nullptr);
    for (auto& t : threads) t.join();
  }
  if (failure) {
    fs::remove(parts, ec);  // only when empty: finished shards stay for a rerun
    return *failure;
  }
  progress.finish();

  // Merge in shard order, one shard in memory at a time, into a file sized up front.
  // A shard that fails to read here is removed, so that a rerun regenerates it.
  auto unreadable = [](const Shard& s, const Error& e) {
    discard_shard(s.path);
    return Error{fmt::format("{} (removed: a rerun regenerates it)", e.message)};
  };
  DatasetSizes total;
  for (const Shard& s : shards) {
    auto z = read_dataset_sizes(s.path);
    if (!z.ok()) return unreadable(s, z.error());
    total += *z;
  }
  DatasetInfo info = base;
  info.generator_config = dataset_config(o, *domain, generator_version);
  std::unique_ptr<DatasetWriter> writer;
  Dataset d;  // one shard at a time, capacity reused
  for (const Shard& s : shards) {
    if (auto st = read_dataset_into(s.path, &d); !st.ok()) return unreadable(s, st.error());
    if (!writer) {
      auto w = DatasetWriter::create(o.out, info, total, d.extra_specs());
      if (!w.ok()) return w.error();
      writer = std::move(*w);
    }
    RPN_RETURN_IF_ERROR(writer->append(d));
    for (int32_t r : d.episode_rejected) stats.rejected += r;
  }
  RPN_RETURN_IF_ERROR(writer->finish());
  // The shards are merged: remove them (a file that is not ours stays, and with it the directory).
  (void)clear_owned_directory(parts, is_part_file, "parts directory");
  fs::remove(parts, ec);

  stats.demos = total.episodes;
  stats.steps = total.steps;
  stats.actions = total.steps - total.episodes;
  stats.wall_seconds = wall.seconds();
  stats.cpu_seconds = process_cpu_seconds() - cpu0;
  return stats;
}

}  // namespace rpn::data
