// `rpn reproduce kitchen` end to end at the tiny scale (teleport data -> four CNN models ->
// motion-planned evaluation shards -> tables): every task, planner and sweep cell lands in the
// tables beside the paper's numbers, a rerun reuses every stage, a foreign dataset file in place
// of the validation set is regenerated (and the models, fed by identical bytes, stay reused), and
// a grid checkpoint on a kitchen task (and the reverse) is a one-line exit-2 error.

#include "rpn/reproduce/kitchen_reproduce.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/envs/kitchen/task_registration.h"
#include "rpn/reproduce/kitchen_tables.h"
#include "rpn/reproduce/tables.h"
#include "support/cli_util.h"

namespace rpn::reproduce {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// data 2, train 4, eval 6 tasks x 5 planners x 1 seed, sweep 12 tasks x 1 seed, the example
// episodes of RPN on I=6, D=3.
constexpr int kStages = 2 + 4 + 30 + 12 + 1;

struct KitchenRun {
  ReproduceResult result;
  std::vector<std::string> log;
  std::map<std::string, bool> reused;
};

KitchenRun run_kitchen(const envs::TaskRegistry& registry, const fs::path& out,
                       double frozen_lr = 0) {
  KitchenRun r;
  auto scale = kitchen_scale("tiny");
  EXPECT_TRUE(scale.ok());
  if (frozen_lr > 0) scale->frozen_lr = frozen_lr;
  ReproduceOptions o;
  o.out = out;
  o.scale = scale->scale;
  o.workers = 2;
  o.quiet = true;
  o.paper = rpn::testing::source_dir() / "configs/paper/kitchen.json";
  o.command_line = "kitchen_reproduce_test";
  o.log = [&r](const std::string& line) { r.log.push_back(line); };
  auto res = reproduce_kitchen(registry, o, *scale);
  EXPECT_TRUE(res.ok()) << res.error().message;
  if (res.ok()) r.result = std::move(*res);
  for (const auto& s : r.result.stages) r.reused[s.name] = s.reused;
  return r;
}

TEST(ReproduceKitchen, TinyEndToEndThenReuse) {
  envs::TaskRegistry registry;
  envs::grid::register_grid_tasks(registry);
  envs::kitchen::register_kitchen_tasks(registry);
  rpn::testing::TempDir dir;
  const fs::path out = dir / "kitchen";

  // First run: every stage runs.
  KitchenRun first = run_kitchen(registry, out);
  ASSERT_EQ(first.result.stages.size(), static_cast<size_t>(kStages));
  for (const auto& [name, reused] : first.reused) EXPECT_FALSE(reused) << name;
  for (const char* f : {"table.md", "table.json", "report.html", "data/kitchen-train.h5",
                        "data/kitchen-val.h5", "runs/kitchen-rpn/best.pt",
                        "runs/kitchen-e2e/metrics.jsonl", "evals/kitchen-i6-d3-rpn-s0.json",
                        "evals/kitchen-i3-d2-oracle-s0.json", "evals/kitchen-i5-d2-rpn-s0.json"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  }
  const json& t = first.result.table;
  EXPECT_EQ(t["format"], "rpn-reproduce-kitchen");
  EXPECT_EQ(t["scale"]["name"], "tiny");
  ASSERT_EQ(t["columns"].size(), 6u);
  EXPECT_EQ(t["columns"][0]["task"], "kitchen-i3-d2");
  std::vector<std::string> rows = learned_planners();
  rows.push_back("oracle");
  for (const auto& p : rows) {
    ASSERT_EQ(t["results"][p].size(), 6u) << p;
    for (const auto& cell : t["results"][p]) {
      for (const char* m : {"success", "completion"}) {
        EXPECT_GE(cell[m]["mean"].get<double>(), 0.0);
        EXPECT_LE(cell[m]["mean"].get<double>(), 100.0);
      }
      EXPECT_EQ(cell["evals"].size(), 1u);
    }
    // Every episode ends in exactly one of success and the six error categories.
    ASSERT_EQ(t["breakdown"]["rows"][p].size(), 7u) << p;
    double sum = 0;
    for (const auto& cell : t["breakdown"]["rows"][p]) sum += cell["mean"].get<double>();
    EXPECT_NEAR(sum, 100.0, 1e-6) << p;
  }
  // The paper's numbers, bounds kept as bounds.
  EXPECT_EQ(t["results"]["rpn"][0]["paper"]["success"].get<double>(), 98.5);
  EXPECT_EQ(t["results"]["rpn"][0]["paper"]["se"], "<0.1");
  EXPECT_EQ(t["results"]["rp-only"][4]["paper"]["success"], "<0.1");
  EXPECT_EQ(t["results"]["e2e"][5]["paper"]["completion"], "<0.1");
  EXPECT_TRUE(t["results"]["oracle"][0]["paper"].is_null());
  // The sweep: 6 x 3 cells, the paper tasks' from the main evaluation.
  ASSERT_EQ(t["sweep"]["success"].size(), 6u);
  for (const auto& row : t["sweep"]["success"]) ASSERT_EQ(row.size(), 3u);
  EXPECT_EQ(t["sweep"]["success"][2][1]["task"], "kitchen-i3-d2");
  EXPECT_EQ(t["sweep"]["success"][2][1]["mean"], t["results"]["rpn"][0]["success"]["mean"]);
  EXPECT_EQ(t["provenance"]["data"]["kitchen-val"]["task"], "kitchen-i3-d2");
  EXPECT_EQ(t["provenance"]["seeds"]["val_data"].get<uint64_t>(), 1000000u);
  auto md = read_file(out / "table.md");
  ASSERT_TRUE(md.ok());
  EXPECT_NE(md->find("smoke test"), std::string::npos);
  EXPECT_NE(md->find("| RPN (paper) | 98.5 ± <0.1 / 98.8 |"), std::string::npos) << *md;
  EXPECT_NE(md->find("## RPN sweep"), std::string::npos);
  auto html = read_file(out / "report.html");
  ASSERT_TRUE(html.ok());
  EXPECT_NE(html->find("<svg"), std::string::npos);
  // The example episode (1 trial: the one evaluated), replayed to the recorded outcome, linked.
  auto index = read_file(out / "episodes/kitchen-i6-d3-rpn/index.json");
  ASSERT_TRUE(index.ok()) << index.error().message;
  const json episodes = json::parse(*index);
  ASSERT_EQ(episodes["episodes"].size(), 1u);
  const json& ep = episodes["episodes"][0];
  EXPECT_EQ(ep["outcome"], ep["expected"]) << ep.dump();
  EXPECT_TRUE(fs::is_regular_file(out / ep["page"].get<std::string>()));
  EXPECT_TRUE(fs::is_regular_file(out / "episodes/kitchen-i6-d3-rpn/s0-t0/crops_000.png"));
  EXPECT_NE(html->find("href=\"" + ep["page"].get<std::string>() + "\""), std::string::npos);
  // The replay plans as the evaluations did (T-15's kitchen tie-break).
  auto erec = read_file(out / "episodes/kitchen-i6-d3-rpn/index.json.stage.json");
  ASSERT_TRUE(erec.ok());
  EXPECT_EQ(json::parse(*erec)["config"]["tie_break"], "progress");
  // The data was generated in teleport mode, the evaluation planned motions.
  auto rec = read_file(out / "data/kitchen-train.h5.stage.json");
  ASSERT_TRUE(rec.ok());
  EXPECT_TRUE(json::parse(*rec)["config"]["teleport"].get<bool>());
  rec = read_file(out / "evals/kitchen-i4-d1-rpn-s0.json.stage.json");
  ASSERT_TRUE(rec.ok());
  EXPECT_FALSE(json::parse(*rec)["config"]["teleport"].get<bool>());

  // Rerun: every stage reused, the same numbers.
  KitchenRun second = run_kitchen(registry, out);
  ASSERT_EQ(second.result.stages.size(), static_cast<size_t>(kStages));
  for (const auto& [name, reused] : second.reused) EXPECT_TRUE(reused) << name;
  EXPECT_EQ(second.result.table["results"], t["results"]);
  EXPECT_EQ(second.result.table["sweep"], t["sweep"]);

  // A dataset of another task in place of the validation set: regenerated (its record no longer
  // matches); the regenerated bytes are the same, so the models and evaluations stay reused.
  const auto val_sha = sha256_file(out / "data/kitchen-val.h5");
  ASSERT_TRUE(val_sha.ok());
  fs::copy_file(out / "data/kitchen-train.h5", out / "data/kitchen-val.h5",
                fs::copy_options::overwrite_existing);
  KitchenRun third = run_kitchen(registry, out);
  for (const auto& [name, reused] : third.reused)
    EXPECT_EQ(reused, name != "data kitchen-val") << name;
  EXPECT_EQ(*sha256_file(out / "data/kitchen-val.h5"), *val_sha);

  // Another learning rate for the frozen epochs (R-15, T-16): epoch 1, trained before the
  // freeze, is kept; epoch 2 is retrained from it.
  const fs::path rpn_run = out / "runs/kitchen-rpn";
  const auto epoch1 = fs::last_write_time(rpn_run / "epoch_1.pt");
  const auto epoch2 = sha256_file(rpn_run / "epoch_2.pt");
  KitchenRun rewound = run_kitchen(registry, out, 5e-4);
  bool logged = false;
  for (const auto& line : rewound.log) {
    logged |= line.find("extended epochs 1-1 of the finished 2-epoch run in runs/kitchen-rpn to 2 "
                        "epochs") != std::string::npos;
    EXPECT_EQ(line.find("retraining"), std::string::npos) << line;
  }
  EXPECT_TRUE(logged);
  EXPECT_TRUE(rewound.reused["data kitchen-train"]);
  EXPECT_FALSE(rewound.reused["train kitchen rpn"]);
  EXPECT_EQ(fs::last_write_time(rpn_run / "epoch_1.pt"), epoch1);
  auto now2 = sha256_file(rpn_run / "epoch_2.pt");
  ASSERT_TRUE(epoch2.ok() && now2.ok());
  EXPECT_NE(*epoch2, *now2);
  EXPECT_EQ(rewound.result.table["scale"]["frozen_lr"].get<double>(), 5e-4);

  // A grid checkpoint on a kitchen task, and a kitchen checkpoint on a grid task: one line, exit 2.
  const auto g = rpn::testing::run_rpn(
      {"generate", "--task", "doorkey-d2", "--demos", "4", "--out", (dir / "g.h5").string()}, dir);
  ASSERT_EQ(g.exit_code, 0) << g.err;
  const auto gv = rpn::testing::run_rpn({"generate", "--task", "doorkey-d2", "--demos", "2",
                                         "--seed", "9", "--out", (dir / "gv.h5").string()},
                                        dir);
  ASSERT_EQ(gv.exit_code, 0) << gv.err;
  const auto tr = rpn::testing::run_rpn(
      {"train", "--data", (dir / "g.h5").string(), "--val", (dir / "gv.h5").string(), "--out",
       (dir / "grun").string(), "--epochs", "1", "--quiet"},
      dir);
  ASSERT_EQ(tr.exit_code, 0) << tr.err;
  for (const auto& [task, model] : std::vector<std::pair<std::string, fs::path>>{
           {"kitchen-i3-d2", dir / "grun/best.pt"},
           {"doorkey-d2", out / "runs/kitchen-rpn/best.pt"}}) {
    const auto r = rpn::testing::run_rpn(
        {"eval", "--task", task, "--model", model.string(), "--trials", "1", "--seeds", "1"}, dir);
    EXPECT_EQ(r.exit_code, 2) << task << " " << r.err;
    EXPECT_TRUE(rpn::testing::is_one_line(r.err)) << r.err;
  }
}

TEST(KitchenTables, SeedShardsCombineAsTheEvaluation) {
  // Two one-seed shards: 3 of 4 and 1 of 4 successes -> mean 50 %, se = std / sqrt(2) = 25 %.
  auto shard = [](double success, int max_step) {
    return json{{"path", "evals/x.json"},
                {"per_seed",
                 {{{"trials", 4},
                   {"success_rate", success},
                   {"subgoal_completion", success},
                   {"outcomes", {{"success", 4 - max_step}, {"max_step", max_step}}}}}}};
  };
  auto c = combine_seed_shards({shard(0.75, 1), shard(0.25, 3)});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_DOUBLE_EQ((*c)["success_rate"]["mean"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ((*c)["success_rate"]["se"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ((*c)["errors"]["max_step"]["mean"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ((*c)["errors"]["no_prec"]["mean"].get<double>(), 0.0);
  EXPECT_EQ((*c)["seeds"].get<int>(), 2);
  EXPECT_FALSE(combine_seed_shards({}).ok());
  EXPECT_FALSE(combine_seed_shards({json{{"path", "p"}}}).ok());
}

}  // namespace
}  // namespace rpn::reproduce
