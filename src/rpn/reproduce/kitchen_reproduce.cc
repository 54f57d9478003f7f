#include "rpn/reproduce/kitchen_reproduce.h"

#include <fmt/format.h>

#include <iterator>
#include <map>
#include <utility>

#include "rpn/base/timer.h"
#include "rpn/planning/serialize.h"
#include "rpn/reproduce/kitchen_tables.h"
#include "rpn/reproduce/paper.h"
#include "rpn/reproduce/pipeline_stages.h"

namespace rpn::reproduce {

namespace fs = std::filesystem;
using nlohmann::json;

json KitchenScale::to_json() const {
  json j = scale.to_json();
  j["sweep_trials"] = sweep.trials;
  j["sweep_seeds"] = sweep.seeds;
  if (freeze_encoder_after > 0) j["freeze_encoder_after"] = freeze_encoder_after;
  if (frozen_lr > 0) j["frozen_lr"] = frozen_lr;
  return j;
}

// Sizes and the reasons for them: docs/decisions.md R-10.
Result<KitchenScale> kitchen_scale(const std::string& name) {
  if (name == "full") return KitchenScale{{"full", 10800, 1080, 6, 100, 5}, {100, 2}, 2, 1e-4};
  if (name == "quick") return KitchenScale{{"quick", 300, 60, 4, 10, 2}, {5, 1}, 2, 1e-4};
  if (name == "tiny") return KitchenScale{{"tiny", 4, 2, 2, 1, 1}, {1, 1}, 1, 1e-4};
  return Error{fmt::format("--scale: '{}' is not one of full, quick, tiny", name)};
}

const std::vector<KitchenColumn>& kitchen_columns() {
  static const std::vector<KitchenColumn> columns = {
      {"kitchen-i3-d2", "I=3, D=2 (train)", 3, 2}, {"kitchen-i2-d1", "I=2, D=1", 2, 1},
      {"kitchen-i4-d1", "I=4, D=1", 4, 1},         {"kitchen-i4-d3", "I=4, D=3", 4, 3},
      {"kitchen-i6-d1", "I=6, D=1", 6, 1},         {"kitchen-i6-d3", "I=6, D=3", 6, 3},
  };
  return columns;
}

std::vector<std::string> kitchen_sweep_tasks() {
  std::vector<std::string> tasks;
  for (int i = 1; i <= 6; ++i) {
    for (int d = 1; d <= 3; ++d) {
      bool column = false;
      for (const auto& c : kitchen_columns()) column |= c.ingredients == i && c.dishes == d;
      if (!column) tasks.push_back(fmt::format("kitchen-i{}-d{}", i, d));
    }
  }
  return tasks;
}

namespace {

constexpr const char* kTrainTask = "kitchen-i3-d2";
// The (task, planner) evaluations whose example episodes the report links.
constexpr std::pair<const char*, const char*> kExampleEpisodes[] = {{"kitchen-i6-d3", "rpn"}};

class KitchenPipeline {
 public:
  KitchenPipeline(const envs::TaskRegistry& registry, const ReproduceOptions& options,
                  const KitchenScale& kitchen, PaperKitchen paper)
      : registry_(registry),
        o_(options),
        sweep_(kitchen.sweep),
        freeze_encoder_after_(kitchen.freeze_encoder_after),
        frozen_lr_(kitchen.frozen_lr),
        paper_(std::move(paper)),
        cache_({options.out, options.force, options.command_line, options.log}) {}

  Result<ReproduceResult> run();

 private:
  Status check() const;
  int total_stages() const;
  Status data_stages();
  Status train_stages();
  // Every seed shard of `planner` on `task`, then their combination into evals_.
  Status eval_task(const std::string& task, const std::string& planner, int trials, int seeds);
  Result<Tables> tables() const;

  const envs::TaskRegistry& registry_;
  const ReproduceOptions& o_;
  SweepScale sweep_;
  int freeze_encoder_after_ = 0;
  double frozen_lr_ = 0;
  PaperKitchen paper_;
  StageCache cache_;
  TrainData train_data_;
  std::map<std::string, json> data_info_;            // "kitchen-train" -> stage info
  std::map<std::string, json> model_info_;           // "kitchen-rpn" -> stage info
  std::map<std::string, json> evals_;                // "<task> <planner>" -> combined shards
  std::map<std::string, std::vector<json>> shards_;  // "<task> <planner>" -> its shards
  json episodes_ = json::array();                    // example episode indexes
};

// The paper file must hold our columns and planners, and the kitchen must be registered.
Status KitchenPipeline::check() const {
  const auto& columns = kitchen_columns();
  std::vector<std::string> keys, rows;
  for (const auto& c : columns) keys.push_back(c.task);
  for (const auto& [p, row] : paper_.success) rows.push_back(p);
  RPN_RETURN_IF_ERROR(check_paper_layout(paper_.columns, keys, rows));
  std::vector<std::string> tasks = kitchen_sweep_tasks();
  for (const auto& c : columns) tasks.push_back(c.task);
  for (const auto& t : tasks) {
    if (!registry_.find(t)) {
      return Error{fmt::format("task '{}' is not registered (a build without the kitchen?)", t)};
    }
  }
  if (sweep_.trials < 1 || sweep_.seeds < 1 || sweep_.seeds > o_.scale.seeds) {
    return Error{fmt::format("sweep scale: trials {} and seeds {} must be >= 1, seeds <= {}",
                             sweep_.trials, sweep_.seeds, o_.scale.seeds)};
  }
  return ok_status();
}

int KitchenPipeline::total_stages() const {
  const int planners = static_cast<int>(learned_planners().size());
  return 2 + planners +
         static_cast<int>(kitchen_columns().size()) * (planners + 1) * o_.scale.seeds +
         static_cast<int>(kitchen_sweep_tasks().size()) * sweep_.seeds +
         static_cast<int>(std::size(kExampleEpisodes));
}

Status KitchenPipeline::data_stages() {
  for (bool validation : {false, true}) {
    DataStage s;
    s.key = validation ? "kitchen-val" : "kitchen-train";
    s.task = kTrainTask;  // the validation set shares the training tasks (another seed)
    s.demos = validation ? o_.scale.val_demos : o_.scale.train_demos;
    s.seed = validation ? o_.seed + kValSeedOffset : o_.seed;
    s.teleport = true;
    auto r = run_data_stage(cache_, registry_, o_, s);
    if (!r.ok()) return r.error();
    data_info_[s.key] = *r;
  }
  return ok_status();
}

Status KitchenPipeline::train_stages() {
  // Slowest first (RPN, then RP-only; measured in docs/results.md): with parallel stages the
  // longest ones start together and the quick E2E fills the end.
  std::vector<TrainStage> stages;
  for (const std::string p : {"rpn", "rp-only", "ss-only", "e2e"}) {
    stages.push_back(TrainStage::of("kitchen", p, data_info_));
    stages.back().freeze_encoder_after = freeze_encoder_after_;
    stages.back().frozen_lr = frozen_lr_;
  }
  auto r = run_train_stages(cache_, o_, train_data_, stages);
  if (!r.ok()) return r.error();
  model_info_ = std::move(*r);
  train_data_.clear();  // free the episodes before evaluating
  return ok_status();
}

Status KitchenPipeline::eval_task(const std::string& task, const std::string& planner, int trials,
                                  int seeds) {
  std::vector<json> shards;
  for (int k = 0; k < seeds; ++k) {
    const uint64_t seed = o_.seed + static_cast<uint64_t>(k);
    EvalStage s;
    s.name = fmt::format("eval {} {} s{}", task, planner, seed);
    s.task = task;
    s.planner = planner;
    s.out = o_.out / "evals" / fmt::format("{}-{}-s{}.json", task, planner, seed);
    if (planner != "oracle") s.model = model_info_.at("kitchen-" + planner);
    s.eval.trials = trials;
    s.eval.seeds = 1;
    s.eval.first_seed = seed;
    s.eval.workers = o_.workers;
    s.eval.progress = !o_.quiet;
    s.extra_config = {{"teleport", false}};  // evaluation plans motions (K-20)
    s.tie_break = planning::default_tie_break("kitchen");  // T-15, as `rpn eval` does
    auto r = run_eval_stage(cache_, registry_, o_, s);
    if (!r.ok()) return r.error();
    shards.push_back(*r);
  }
  auto combined = combine_seed_shards(shards);
  if (!combined.ok())
    return Error{fmt::format("{} {}: {}", task, planner, combined.error().message)};
  evals_[task + " " + planner] = *combined;
  shards_[task + " " + planner] = std::move(shards);
  return ok_status();
}

Result<Tables> KitchenPipeline::tables() const {
  KitchenTableInputs in;
  in.scale = {o_.scale, sweep_, freeze_encoder_after_, frozen_lr_};
  in.paper = paper_;
  in.evals = evals_;
  in.data = data_info_;
  in.models = model_info_;
  in.stages = cache_.stages();
  in.provenance = run_provenance(o_);
  in.episodes = episodes_;
  auto metrics = read_metrics(o_.out, model_info_);
  if (!metrics.ok()) return metrics.error();
  in.metrics = std::move(*metrics);
  return build_kitchen_tables(in);
}

Result<ReproduceResult> KitchenPipeline::run() {
  Stopwatch clock;
  RPN_RETURN_IF_ERROR(check());
  cache_.set_total(total_stages());
  std::error_code ec;
  fs::create_directories(o_.out, ec);
  if (ec) return Error{fmt::format("--out {}: {}", o_.out.string(), ec.message())};
  cache_.log(fmt::format("reproduce kitchen ({} scale{}) into {}: {} stages", o_.scale.name,
                         o_.scale.name == "full" ? "" : ", a smoke test, not the paper's scale",
                         o_.out.string(), total_stages()));
  RPN_RETURN_IF_ERROR(data_stages());
  RPN_RETURN_IF_ERROR(train_stages());
  std::vector<std::string> planners = learned_planners();
  planners.push_back("oracle");
  for (const auto& c : kitchen_columns()) {
    for (const auto& p : planners) {
      RPN_RETURN_IF_ERROR(eval_task(c.task, p, o_.scale.trials, o_.scale.seeds));
    }
  }
  for (const auto& t : kitchen_sweep_tasks()) {
    RPN_RETURN_IF_ERROR(eval_task(t, "rpn", sweep_.trials, sweep_.seeds));
  }
  // Example episodes for the report.
  std::vector<EpisodeStage> examples;
  for (const auto& [task, planner] : kExampleEpisodes) {
    EpisodeStage e;
    e.task = task;
    e.planner = planner;
    e.model = model_info_.at(fmt::format("kitchen-{}", planner));
    e.evals = shards_.at(fmt::format("{} {}", task, planner));
    e.tie_break = planning::default_tie_break("kitchen");  // as the evaluations (T-15)
    examples.push_back(std::move(e));
  }
  auto episodes = run_episode_stages(cache_, registry_, o_, examples);
  if (!episodes.ok()) return episodes.error();
  episodes_ = std::move(*episodes);
  auto tables = this->tables();
  if (!tables.ok()) return tables.error();
  ReproduceResult result;
  RPN_RETURN_IF_ERROR(write_tables(o_, cache_, *tables, clock.seconds(), result));
  return result;
}

}  // namespace

Result<ReproduceResult> reproduce_kitchen(const envs::TaskRegistry& registry,
                                          const ReproduceOptions& options,
                                          const KitchenScale& kitchen) {
  ReproduceOptions o = options;
  o.scale = kitchen.scale;
  RPN_RETURN_IF_ERROR(o.validate());
  if (kitchen.freeze_encoder_after < 0) {
    return Error{fmt::format("kitchen scale: the encoder freeze epoch {} is negative",
                             kitchen.freeze_encoder_after)};
  }
  if (kitchen.frozen_lr < 0 || (kitchen.frozen_lr > 0 && kitchen.freeze_encoder_after == 0)) {
    return Error{fmt::format("kitchen scale: frozen learning rate {} needs a freeze epoch and "
                             "must not be negative",
                             kitchen.frozen_lr)};
  }
  auto paper = load_paper_kitchen(o.paper);
  if (!paper.ok()) return paper.error();
  KitchenPipeline p(registry, o, kitchen, std::move(*paper));
  return p.run();
}

}  // namespace rpn::reproduce
