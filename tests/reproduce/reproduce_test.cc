// `rpn reproduce grid` end to end at the tiny scale (generate -> train -> evaluate -> tables):
// every column and planner lands in the tables, a rerun reuses every stage (no retraining), a
// changed evaluation config redoes only the evaluations, a deleted checkpoint retrains only its
// model (to the same bytes), a training interrupted mid-run resumes to the uninterrupted weights
// (issue 13), and bad input through the binary is a one-line exit-2 error.

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/reproduce/grid_reproduce.h"
#include "rpn/reproduce/paper.h"
#include "rpn/reproduce/stage_cache.h"
#include "rpn/reproduce/tables.h"
#include "support/cli_util.h"

namespace rpn::reproduce {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// data, train, eval (5 planners x 6 columns), the example episodes of RPN on DoorKey D=6.
constexpr int kStages = 4 + 8 + 30 + 1;

struct PipelineRun {
  ReproduceResult result;
  std::vector<std::string> log;
  int reused() const {
    int n = 0;
    for (const auto& s : result.stages) n += s.reused ? 1 : 0;
    return n;
  }
  std::map<std::string, bool> reused_by_name() const {
    std::map<std::string, bool> m;
    for (const auto& s : result.stages) m[s.name] = s.reused;
    return m;
  }
};

PipelineRun run_pipeline(const envs::TaskRegistry& registry, const fs::path& out,
                         ReproduceScale scale, int stop_after = 0, bool expect_ok = true,
                         int workers = 2) {
  PipelineRun r;
  ReproduceOptions o;
  o.out = out;
  o.scale = scale;
  o.workers = workers;
  o.quiet = true;
  o.paper = rpn::testing::source_dir() / "configs/paper/grid.json";
  o.command_line = "reproduce_test";
  o.train_stop_after = stop_after;
  o.log = [&r](const std::string& line) { r.log.push_back(line); };
  auto res = reproduce_grid(registry, o);
  if (expect_ok) {
    EXPECT_TRUE(res.ok()) << res.error().message;
  }
  if (res.ok()) {
    r.result = std::move(*res);
  } else {
    r.log.push_back("ERROR " + res.error().message);
  }
  return r;
}

bool logged(const PipelineRun& r, const std::string& needle) {
  for (const auto& l : r.log) {
    if (l.find(needle) != std::string::npos) return true;
  }
  return false;
}

TEST(ReproduceGrid, TinyEndToEndThenReuse) {
  envs::TaskRegistry registry;
  envs::grid::register_grid_tasks(registry);
  rpn::testing::TempDir dir;
  const fs::path out = dir / "grid";

  // First run: every stage runs.
  PipelineRun first = run_pipeline(registry, out, tiny_scale());
  ASSERT_EQ(first.result.stages.size(), static_cast<size_t>(kStages));
  EXPECT_EQ(first.reused(), 0);
  for (const char* f :
       {"table.md", "table.json", "report.html", "data/doorkey-train.h5", "data/roomgoal-val.h5",
        "runs/roomgoal-e2e/best.pt", "runs/doorkey-rpn/metrics.jsonl", "evals/doorkey-d6-rpn.json",
        "evals/roomgoal-kdg-oracle.json"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  }
  auto text = read_file(out / "table.json");
  ASSERT_TRUE(text.ok());
  const json table = json::parse(*text);
  EXPECT_EQ(table["scale"]["name"], "tiny");
  ASSERT_EQ(table["columns"].size(), grid_columns().size());
  std::vector<std::string> rows = learned_planners();
  rows.push_back("oracle");
  for (const auto& p : rows) {
    ASSERT_EQ(table["success"][p].size(), grid_columns().size()) << p;
    for (const auto& cell : table["success"][p]) {
      EXPECT_GE(cell["mean"].get<double>(), 0.0);
      EXPECT_LE(cell["mean"].get<double>(), 100.0);
    }
    ASSERT_EQ(table["doorkey_d6_breakdown"]["rows"][p].size(), 7u) << p;
    // Every episode ends in exactly one category.
    double sum = 0;
    for (const auto& cell : table["doorkey_d6_breakdown"]["rows"][p])
      sum += cell["mean"].get<double>();
    EXPECT_NEAR(sum, 100.0, 1e-6) << p;
  }
  // The ground-truth oracle solves the grid tasks (issue: >= 99 % at scale; here 6 trials).
  for (const auto& cell : table["success"]["oracle"]) EXPECT_GE(cell["mean"].get<double>(), 80.0);
  EXPECT_EQ(table["success"]["rpn"][2]["paper"].get<double>(), 64.3);
  EXPECT_EQ(table["provenance"]["data"]["doorkey-train"]["sha256"].get<std::string>().size(), 64u);
  EXPECT_EQ(table["provenance"]["models"]["roomgoal-rpn"]["sha256"].get<std::string>().size(), 64u);
  EXPECT_EQ(table["provenance"]["seeds"]["val_data"].get<uint64_t>(), 1000000u);
  const json mix = table["provenance"]["data"]["roomgoal-train"]["mix"];
  EXPECT_EQ(mix["k-d"].get<int>() + mix["d-g"].get<int>(), 40);
  EXPECT_GT(mix["k-d"].get<int>(), 0);
  EXPECT_GT(mix["d-g"].get<int>(), 0);
  auto md = read_file(out / "table.md");
  ASSERT_TRUE(md.ok());
  for (const auto& c : grid_columns()) EXPECT_NE(md->find(c.title), std::string::npos) << c.title;
  for (const auto& p : rows) EXPECT_NE(md->find("| " + planner_title(p) + " |"), std::string::npos);
  auto html = read_file(out / "report.html");
  ASSERT_TRUE(html.ok());
  EXPECT_NE(html->find("<svg"), std::string::npos);
  EXPECT_NE(html->find("<polyline"), std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(out / "paper.json"));

  // The example episodes: picked from the evaluation, replayed to the outcome it recorded, each
  // a viewer page the report links.
  auto index = read_file(out / "episodes/doorkey-d6-rpn/index.json");
  ASSERT_TRUE(index.ok()) << index.error().message;
  const json episodes = json::parse(*index);
  EXPECT_EQ(episodes["format"], "rpn-reproduce-episodes");
  ASSERT_GE(episodes["episodes"].size(), 1u);
  for (const auto& e : episodes["episodes"]) {
    EXPECT_EQ(e["outcome"], e["expected"]) << e.dump();
    const std::string page = e["page"].get<std::string>();
    EXPECT_TRUE(fs::is_regular_file(out / page)) << page;
    EXPECT_TRUE(fs::is_regular_file((out / page).parent_path() / "step_0000.png")) << page;
    EXPECT_NE(html->find("href=\"" + page + "\""), std::string::npos) << page;
  }

  const fs::path best = out / "runs/doorkey-rpn/best.pt";
  const auto best_time = fs::last_write_time(best);
  const auto data_time = fs::last_write_time(out / "data/doorkey-train.h5");
  const auto e2e_sha = sha256_file(out / "runs/doorkey-e2e/best.pt");
  ASSERT_TRUE(e2e_sha.ok());

  // Rerun: every stage reused, nothing retrained or regenerated, the same table.
  PipelineRun second = run_pipeline(registry, out, tiny_scale());
  ASSERT_EQ(second.result.stages.size(), static_cast<size_t>(kStages));
  EXPECT_EQ(second.reused(), kStages);
  EXPECT_EQ(fs::last_write_time(best), best_time);
  EXPECT_EQ(fs::last_write_time(out / "data/doorkey-train.h5"), data_time);
  EXPECT_EQ(second.result.table["success"], table["success"]);
  EXPECT_EQ(second.result.table["timing"]["reused_stages"].get<int>(), kStages);
  EXPECT_NE(second.log[1].find("reused"), std::string::npos) << second.log[1];

  // Another evaluation size: data and models reused, every evaluation redone.
  ReproduceScale fewer = tiny_scale();
  fewer.trials = 4;
  PipelineRun third = run_pipeline(registry, out, fewer);
  for (const auto& [name, reused] : third.reused_by_name()) {
    // The example episodes are redone only if the new evaluation picks other trials.
    if (name.rfind("episodes ", 0) == 0) continue;
    EXPECT_EQ(reused, name.rfind("eval ", 0) != 0) << name;
  }
  EXPECT_EQ(fs::last_write_time(best), best_time);

  // A deleted checkpoint retrains that model alone; training is deterministic, so the same bytes
  // come back and its evaluations stay reused.
  fs::remove(out / "runs/doorkey-e2e/best.pt");
  PipelineRun fourth = run_pipeline(registry, out, fewer);
  for (const auto& [name, reused] : fourth.reused_by_name()) {
    EXPECT_EQ(reused, name != "train doorkey e2e") << name;
  }
  const auto e2e_sha2 = sha256_file(out / "runs/doorkey-e2e/best.pt");
  ASSERT_TRUE(e2e_sha2.ok());
  EXPECT_EQ(*e2e_sha2, *e2e_sha);
}

// Issue 13: a training stage interrupted after its first epoch resumes on the rerun (it used to
// restart from epoch 1 and delete the finished epochs) and ends with the weights of an
// uninterrupted run.
TEST(ReproduceGrid, InterruptedTrainingResumesToTheSameWeights) {
  envs::TaskRegistry registry;
  envs::grid::register_grid_tasks(registry);
  rpn::testing::TempDir dir;
  ReproduceScale two = tiny_scale();
  two.epochs = 2;

  // Interrupted: the first training stage (doorkey e2e) stops after epoch 1 of 2.
  const fs::path out = dir / "interrupted";
  PipelineRun stopped = run_pipeline(registry, out, two, /*stop_after=*/1, /*expect_ok=*/false);
  ASSERT_TRUE(logged(stopped, "ERROR train doorkey e2e: stopped after epoch 1 of 2"))
      << stopped.log.back();
  const fs::path run = out / "runs/doorkey-e2e";
  ASSERT_TRUE(fs::is_regular_file(run / "epoch_1.pt"));
  ASSERT_TRUE(fs::is_regular_file(StageCache::pending_of(run)));
  const auto epoch1 = fs::last_write_time(run / "epoch_1.pt");

  // Rerun: data reused, the training resumes at epoch 2 (epoch 1 kept, not retrained).
  PipelineRun resumed = run_pipeline(registry, out, two);
  EXPECT_TRUE(logged(resumed, "resumed the interrupted run in runs/doorkey-e2e"));
  EXPECT_FALSE(logged(resumed, "retraining"));
  EXPECT_EQ(fs::last_write_time(run / "epoch_1.pt"), epoch1);
  EXPECT_FALSE(fs::exists(StageCache::pending_of(run)));
  EXPECT_EQ(resumed.reused_by_name()["data doorkey-train"], true);

  // Uninterrupted, elsewhere, one stage at a time (workers 1; the runs above trained two at
  // once): the same checkpoint bytes (weights, optimizer state, metadata) for every model.
  const fs::path ref = dir / "uninterrupted";
  PipelineRun reference = run_pipeline(registry, ref, two, 0, true, /*workers=*/1);
  std::vector<std::string> files = {"runs/doorkey-e2e/epoch_2.pt"};
  for (const char* d : {"doorkey", "roomgoal"}) {
    for (const char* p : {"e2e", "rp-only", "ss-only", "rpn"}) {
      files.push_back(std::string("runs/") + d + "-" + p + "/best.pt");
    }
  }
  for (const auto& f : files) {
    auto a = sha256_file(out / f), b = sha256_file(ref / f);
    ASSERT_TRUE(a.ok() && b.ok()) << f;
    EXPECT_EQ(*a, *b) << f;
  }
  EXPECT_EQ(resumed.result.table["success"], reference.result.table["success"]);

  // More epochs: the finished 2-epoch runs are extended to 3, not retrained (epochs 1-2
  // kept), and end with the checkpoints of a run trained for 3 epochs from the start.
  ReproduceScale three = tiny_scale();
  three.epochs = 3;
  PipelineRun extended = run_pipeline(registry, out, three);
  EXPECT_TRUE(logged(extended, "extended the finished 2-epoch run in runs/doorkey-e2e to 3"));
  EXPECT_FALSE(logged(extended, "retraining"));
  EXPECT_EQ(fs::last_write_time(run / "epoch_1.pt"), epoch1);
  EXPECT_EQ(extended.reused_by_name()["data doorkey-train"], true);
  const fs::path direct = dir / "three";
  PipelineRun straight = run_pipeline(registry, direct, three, 0, true, /*workers=*/2);
  for (const char* f : {"runs/doorkey-e2e/epoch_3.pt", "runs/doorkey-rpn/best.pt",
                        "runs/roomgoal-ss-only/epoch_3.pt"}) {
    auto a = sha256_file(out / f), b = sha256_file(direct / f);
    ASSERT_TRUE(a.ok() && b.ok()) << f;
    EXPECT_EQ(*a, *b) << f;
  }
  EXPECT_EQ(extended.result.table["success"], straight.result.table["success"]);
}

TEST(ReproduceCli, BadInputIsOneLineExitTwo) {
  rpn::testing::TempDir dir;
  ASSERT_TRUE(write_file_atomic(dir / "file", "x").ok());
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"reproduce", "grid", "--scale", "tiny", "--out", (dir / "file" / "o").string()},
           {"reproduce", "blocks", "--out", (dir / "o").string()},
           {"reproduce", "kitchen", "--scale", "huge", "--out", (dir / "o").string()},
           {"reproduce", "kitchen", "--paper", (dir / "missing.json").string(), "--out",
            (dir / "o").string()},
           {"reproduce", "kitchen", "--paper",
            (rpn::testing::source_dir() / "configs/paper/grid.json").string(), "--out",
            (dir / "o").string()},
           {"reproduce", "grid", "--scale", "huge", "--out", (dir / "o").string()},
           {"reproduce", "grid", "--quick", "--scale", "full", "--out", (dir / "o").string()},
           {"reproduce", "grid", "--workers", "0", "--out", (dir / "o").string()},
           {"reproduce", "grid", "--paper", (dir / "missing.json").string(), "--out",
            (dir / "o").string()},
           {"reproduce", "--out", (dir / "o").string()}}) {
    const auto r = rpn::testing::run_rpn(args, dir);
    EXPECT_EQ(r.exit_code, 2) << args[1] << " " << r.err;
    EXPECT_TRUE(rpn::testing::is_one_line(r.err)) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "o"));  // nothing started
}

}  // namespace
}  // namespace rpn::reproduce
