#include "rpn/reproduce/grid_reproduce.h"

#include <fmt/format.h>

#include <iterator>
#include <map>
#include <utility>

#include "rpn/base/timer.h"
#include "rpn/data/dataset.h"
#include "rpn/reproduce/paper.h"
#include "rpn/reproduce/pipeline_stages.h"
#include "rpn/reproduce/tables.h"

namespace rpn::reproduce {

namespace fs = std::filesystem;
using nlohmann::json;

ReproduceScale full_scale() { return {"full", 5000, 500, train::kDefaultEpochs, 1000, 5}; }
ReproduceScale quick_scale() { return {"quick", 1000, 200, 16, 100, 2}; }
ReproduceScale tiny_scale() { return {"tiny", 40, 20, 1, 6, 1}; }

json ReproduceScale::to_json() const {
  return {{"name", name},     {"train_demos", train_demos}, {"val_demos", val_demos},
          {"epochs", epochs}, {"trials", trials},           {"seeds", seeds}};
}

Status ReproduceOptions::validate() const {
  if (out.empty()) return Error{"--out: the results directory is required"};
  if (scale.train_demos < 1 || scale.val_demos < 1 || scale.epochs < 1 || scale.trials < 1 ||
      scale.seeds < 1) {
    return Error{fmt::format("scale '{}': every size must be >= 1", scale.name)};
  }
  if (workers < 1 || workers > 64)
    return Error{fmt::format("--workers {}: must be in 1..64", workers)};
  if (paper.empty()) return Error{"the paper numbers file is required"};
  if (train_stop_after < 0) return Error{"train_stop_after: must be >= 0"};
  if (train_jobs < 0 || train_jobs > 64)
    return Error{fmt::format("--train-jobs {}: must be in 0..64", train_jobs)};
  return ok_status();
}

namespace {

struct DomainPlan {
  const char* name;
  const char* train_task;
};
constexpr DomainPlan kDomains[] = {{"doorkey", "doorkey-d2"}, {"roomgoal", "roomgoal-train"}};

// The (task, planner) evaluations whose example episodes the report links (DoorKey models).
constexpr std::pair<const char*, const char*> kExampleEpisodes[] = {{"doorkey-d6", "rpn"}};

// The k-d / d-g mix of roomgoal-train (docs/decisions.md G-2: a fair coin per seed): a d-g goal
// has an On(floor) atom, a k-d goal has none.
Status count_roomgoal_mix(const envs::TaskRegistry& registry, const fs::path& path, json& info) {
  auto ds = data::read_dataset(path);
  if (!ds.ok()) return ds.error();
  auto domain = registry.domain("roomgoal");
  if (!domain.ok()) return domain.error();
  const auto on = (*domain)->find_predicate("On");
  if (!on) return Error{"roomgoal has no On predicate"};
  int64_t dg = 0;
  for (int64_t e = 0; e < ds->num_episodes(); ++e) {
    bool has_on = false;
    for (int64_t r = ds->goal_offset[e]; r < ds->goal_offset[e + 1]; ++r) {
      has_on |= ds->goal_atoms[3 * r + 1] == *on && ds->goal_atoms[3 * r + 2] != 0;
    }
    dg += has_on ? 1 : 0;
  }
  info["mix"] = {{"k-d", ds->num_episodes() - dg}, {"d-g", dg}};
  return ok_status();
}

class Pipeline {
 public:
  Pipeline(const envs::TaskRegistry& registry, const ReproduceOptions& options, PaperGrid paper)
      : registry_(registry),
        o_(options),
        paper_(std::move(paper)),
        cache_({options.out, options.force, options.command_line, options.log}) {}

  Result<ReproduceResult> run();

 private:
  Status check_paper() const;
  Status data_stages();
  Status train_stages();
  Status eval_stages();
  Status episode_stages();
  Result<Tables> tables() const;

  const envs::TaskRegistry& registry_;
  const ReproduceOptions& o_;
  PaperGrid paper_;
  StageCache cache_;
  TrainData train_data_;
  std::map<std::string, json> data_info_;   // "doorkey-train" -> record info + sha
  std::map<std::string, json> model_info_;  // "doorkey-rpn" -> record info + sha
  std::map<std::string, json> eval_files_;  // "doorkey-d6 rpn" -> results JSON
  json episodes_ = json::array();           // example episode indexes
};

// Every paper column and planner must be ours, and every task registered.
Status Pipeline::check_paper() const {
  const auto& columns = grid_columns();
  std::vector<std::string> keys, rows;
  for (const auto& c : columns) keys.push_back(c.key);
  for (const auto& [p, row] : paper_.success) rows.push_back(p);
  RPN_RETURN_IF_ERROR(check_paper_layout(paper_.columns, keys, rows));
  for (const auto& c : columns) {
    if (!registry_.find(c.task)) return Error{fmt::format("task '{}' is not registered", c.task)};
  }
  return ok_status();
}

Status Pipeline::data_stages() {
  for (const auto& d : kDomains) {
    for (bool validation : {false, true}) {
      DataStage s;
      s.key = fmt::format("{}-{}", d.name, validation ? "val" : "train");
      s.task = d.train_task;
      s.demos = validation ? o_.scale.val_demos : o_.scale.train_demos;
      s.seed = validation ? o_.seed + kValSeedOffset : o_.seed;
      if (std::string(d.name) == "roomgoal") {
        s.annotate = [this](const fs::path& path, json& info) {
          return count_roomgoal_mix(registry_, path, info);
        };
      }
      auto r = run_data_stage(cache_, registry_, o_, s);
      if (!r.ok()) return r.error();
      data_info_[s.key] = *r;
    }
  }
  return ok_status();
}

Status Pipeline::train_stages() {
  std::vector<TrainStage> stages;
  for (const auto& d : kDomains) {
    for (const auto& p : learned_planners())
      stages.push_back(TrainStage::of(d.name, p, data_info_));
  }
  auto r = run_train_stages(cache_, o_, train_data_, stages);
  if (!r.ok()) return r.error();
  model_info_ = std::move(*r);
  train_data_.clear();  // free the episodes before evaluating
  return ok_status();
}

Status Pipeline::eval_stages() {
  std::vector<std::string> planners = learned_planners();
  planners.push_back("oracle");
  for (const auto& col : grid_columns()) {
    for (const auto& p : planners) {
      EvalStage s;
      s.name = fmt::format("eval {} {}", col.task, p);
      s.task = col.task;
      s.planner = p;
      s.out = o_.out / "evals" / fmt::format("{}-{}.json", col.task, p);
      if (p != "oracle") s.model = model_info_.at(fmt::format("{}-{}", col.domain, p));
      s.eval.trials = o_.scale.trials;
      s.eval.seeds = o_.scale.seeds;
      s.eval.first_seed = o_.seed;
      s.eval.workers = o_.workers;
      s.eval.progress = !o_.quiet;
      auto r = run_eval_stage(cache_, registry_, o_, s);
      if (!r.ok()) return r.error();
      eval_files_[fmt::format("{} {}", col.key, p)] = *r;
    }
  }
  return ok_status();
}

// Example episodes for the report (kExampleEpisodes).
Status Pipeline::episode_stages() {
  std::vector<EpisodeStage> stages;
  for (const auto& [task, planner] : kExampleEpisodes) {
    stages.push_back({task,
                      planner,
                      model_info_.at(fmt::format("doorkey-{}", planner)),
                      {eval_files_.at(fmt::format("{} {}", task, planner))}});
  }
  auto r = run_episode_stages(cache_, registry_, o_, stages);
  if (!r.ok()) return r.error();
  episodes_ = std::move(*r);
  return ok_status();
}

// The tables and the report, rebuilt from the stage outputs every time.
Result<Tables> Pipeline::tables() const {
  TableInputs in;
  in.scale = o_.scale;
  in.paper = paper_;
  in.evals = eval_files_;
  in.data = data_info_;
  in.models = model_info_;
  in.stages = cache_.stages();
  in.provenance = run_provenance(o_);
  in.episodes = episodes_;
  auto metrics = read_metrics(o_.out, model_info_);
  if (!metrics.ok()) return metrics.error();
  in.metrics = std::move(*metrics);
  return build_tables(in);
}

Result<ReproduceResult> Pipeline::run() {
  Stopwatch clock;
  RPN_RETURN_IF_ERROR(check_paper());
  const int planners = static_cast<int>(learned_planners().size());
  const int total = 2 * 2 + 2 * planners +
                    static_cast<int>(grid_columns().size()) * (planners + 1) +
                    static_cast<int>(std::size(kExampleEpisodes));
  cache_.set_total(total);
  std::error_code ec;
  fs::create_directories(o_.out, ec);
  if (ec) return Error{fmt::format("--out {}: {}", o_.out.string(), ec.message())};
  cache_.log(fmt::format("reproduce grid ({} scale) into {}: {} stages", o_.scale.name,
                         o_.out.string(), total));
  RPN_RETURN_IF_ERROR(data_stages());
  RPN_RETURN_IF_ERROR(train_stages());
  RPN_RETURN_IF_ERROR(eval_stages());
  RPN_RETURN_IF_ERROR(episode_stages());
  auto tables = this->tables();
  if (!tables.ok()) return tables.error();
  ReproduceResult result;
  RPN_RETURN_IF_ERROR(write_tables(o_, cache_, *tables, clock.seconds(), result));
  return result;
}

}  // namespace

Result<ReproduceResult> reproduce_grid(const envs::TaskRegistry& registry,
                                       const ReproduceOptions& options) {
  RPN_RETURN_IF_ERROR(options.validate());
  auto paper = load_paper_grid(options.paper);
  if (!paper.ok()) return paper.error();
  Pipeline p(registry, options, std::move(*paper));
  return p.run();
}

}  // namespace rpn::reproduce
