// `rpn reproduce ablations` at the tiny scale: every setting lands in the table with one value
// per training seed, the switches reach the data (generator config), the checkpoints (train
// config) and the evaluations (stage configs), settings that share data or models reuse them, and
// a rerun reuses every stage.

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "rpn/base/files.h"
#include "rpn/data/dataset.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/models/checkpoint.h"
#include "rpn/reproduce/ablations.h"
#include "support/cli_util.h"

namespace rpn::reproduce {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Result<AblationResult> run(const envs::TaskRegistry& registry, const fs::path& out,
                           std::vector<std::string> only = {}) {
  AblationOptions o;
  o.base.out = out;
  o.base.scale = tiny_scale();
  o.base.workers = 2;
  o.base.quiet = true;
  o.base.paper = rpn::testing::source_dir() / "configs/paper/grid.json";
  o.base.command_line = "ablations_test";
  o.base.log = [](const std::string&) {};
  o.train_seeds = 2;
  o.only = std::move(only);
  return reproduce_ablations(registry, o);
}

TEST(Ablations, TinyEverySettingThenReuse) {
  envs::TaskRegistry registry;
  envs::grid::register_grid_tasks(registry);
  rpn::testing::TempDir dir;
  const fs::path out = dir / "abl";

  auto first = run(registry, out);
  ASSERT_TRUE(first.ok()) << first.error().message;
  const json& t = first->table;
  ASSERT_EQ(t["settings"].size(), ablation_settings().size());
  for (const auto& s : t["settings"]) {
    for (const char* kind : {"rpn", "ss-only"}) {
      const json& p = s["planners"][kind];
      ASSERT_EQ(p["tasks"].size(), 5u) << s["name"];
      for (const auto& [task, c] : p["tasks"].items()) {
        ASSERT_EQ(c["per_seed"].size(), 2u);
        EXPECT_LE(c["min"].get<double>(), c["mean"].get<double>() + 1e-9);
        EXPECT_GE(c["max"].get<double>(), c["mean"].get<double>() - 1e-9);
      }
      double sum = 0;
      for (const auto& [k, c] : p["d6_breakdown"].items()) sum += c["mean"].get<double>();
      EXPECT_NEAR(sum, 100.0, 1e-6) << s["name"] << " " << kind;
    }
  }
  // Last epochs: tiny trains 1 epoch, so one row per task for default and reference.
  EXPECT_EQ(t["epochs"].size(), 4u);
  for (const char* f : {"ablations.md", "ablations.json", "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  }
  auto html = read_file(out / "report.html");
  ASSERT_TRUE(html.ok());
  EXPECT_NE(html->find("<svg"), std::string::npos);

  // The switches reach the data ...
  auto plain = data::read_dataset_info(out / "data/doorkey-train.h5");
  auto both = data::read_dataset_info(out / "data/doorkey-train-frozen-tasks.h5");
  ASSERT_TRUE(plain.ok() && both.ok());
  EXPECT_FALSE(json::parse(plain->generator_config).contains("freeze_distractors"));
  const json g = json::parse(both->generator_config);
  EXPECT_EQ(g["freeze_distractors"], true);
  EXPECT_EQ(g["tasks"], 8);  // 40 demos / 5
  // ... the checkpoints ...
  auto ref = models::load_checkpoint(out / "runs/rpn-s1-frozen-tasks-refloss-dummy/best.pt");
  auto def = models::load_checkpoint(out / "runs/rpn-s1/best.pt");
  ASSERT_TRUE(ref.ok() && def.ok());
  EXPECT_EQ(ref->meta.train["preimage_loss"], "reference");
  EXPECT_EQ(ref->meta.train["dummy_dependency_rows"], true);
  EXPECT_EQ(ref->meta.train["seed"], 1);
  EXPECT_FALSE(def->meta.train.contains("preimage_loss"));
  EXPECT_FALSE(def->meta.train.contains("dummy_dependency_rows"));
  // ... and the evaluations.
  auto rec = read_file(out / "evals/reference/rpn-s0-doorkey-d4.json.stage.json");
  ASSERT_TRUE(rec.ok());
  const json cfg = json::parse(*rec)["config"];
  EXPECT_EQ(cfg["tie_break"], "networkx");
  EXPECT_EQ(cfg["serialization"], "reference");
  EXPECT_EQ(cfg["freeze_distractors"], true);

  // tie-break and serialization evaluate the default models: 6 trained variants x 2 kinds x 2
  // seeds, each trained once.
  std::set<std::string> trained;
  for (const auto& s : first->stages) {
    if (s.name.rfind("train ", 0) == 0 && !s.reused) trained.insert(s.name);
  }
  EXPECT_EQ(trained.size(), 24u);

  // A rerun reuses every stage and gives the same table.
  auto second = run(registry, out);
  ASSERT_TRUE(second.ok()) << second.error().message;
  for (const auto& s : second->stages) EXPECT_TRUE(s.reused) << s.name;
  EXPECT_EQ(second->table["settings"], t["settings"]);

  // Bad input: an unknown setting is a one-line error.
  auto bad = run(registry, out, {"nope"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("unknown setting 'nope'"), std::string::npos);
}

}  // namespace
}  // namespace rpn::reproduce
