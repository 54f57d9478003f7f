// The paper numbers loaders and the grid and kitchen table builders (src/rpn/reproduce/paper.h,
// tables.h, kitchen_tables.h).

#include "rpn/reproduce/tables.h"

#include <gtest/gtest.h>

#include "rpn/base/files.h"
#include "rpn/reproduce/kitchen_tables.h"
#include "rpn/reproduce/paper.h"
#include "rpn/reproduce/pipeline_stages.h"
#include "test_util.h"

namespace rpn::reproduce {
namespace {

using nlohmann::json;

TEST(PaperGrid, LoadsTheRepositoryFile) {
  auto g = load_paper_grid(rpn::testing::source_dir() / "configs/paper/grid.json");
  ASSERT_TRUE(g.ok()) << g.error().message;
  ASSERT_EQ(g->columns.size(), grid_columns().size());
  for (size_t c = 0; c < g->columns.size(); ++c) EXPECT_EQ(g->columns[c], grid_columns()[c].key);
  for (const auto& p : learned_planners()) ASSERT_TRUE(g->success.count(p)) << p;
  // R-17: RPN 99.1 / 91.9 / 64.3 / 98.7 / 99.9 / 98.8.
  EXPECT_DOUBLE_EQ(g->success["rpn"][2], 64.3);
  EXPECT_DOUBLE_EQ(g->success["e2e"][5], 3.2);
  ASSERT_EQ(g->breakdown_columns.size(), 7u);
  EXPECT_EQ(g->breakdown_columns[3], "max_iter");
  EXPECT_FALSE(g->doorkey_d6_breakdown["e2e"][1].has_value());  // "/"
  EXPECT_DOUBLE_EQ(*g->doorkey_d6_breakdown["rpn"][2], 21.3);
  EXPECT_TRUE(default_paper_grid_path().string().ends_with("configs/paper/grid.json"));
}

// Writes `text` to `path` and expects `load(path)` to refuse it with a one-line error naming
// `needle`.
template <typename Load>
void expect_load_error(const std::filesystem::path& path, const std::string& text,
                       const std::string& needle, Load load) {
  ASSERT_TRUE(write_file_atomic(path, text).ok());
  auto r = load(path);
  ASSERT_FALSE(r.ok()) << text;
  EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
  EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << r.error().message;
}

TEST(PaperGrid, BadFilesAreOneLineErrors) {
  rpn::testing::TempDir dir;
  auto check = [&](const std::string& text, const std::string& needle) {
    expect_load_error(dir / "p.json", text, needle,
                      [](const auto& p) { return load_paper_grid(p); });
  };
  check("{", "not JSON");
  check("[]", "not a JSON object");
  check(R"({"columns": ["a"], "breakdown_columns": ["s"]})", "'success'");
  check(R"({"columns": ["a", "b"], "breakdown_columns": ["s"], "success": {"rpn": [1]},
            "doorkey_d6_breakdown": {"rpn": [1]}})",
        "2 values");
  check(R"({"columns": ["a"], "breakdown_columns": ["s"], "success": {"rpn": [101]},
            "doorkey_d6_breakdown": {"rpn": [1]}})",
        "outside [0, 100]");
  check(R"({"columns": ["a"], "breakdown_columns": ["s"], "success": {"rpn": [null]},
            "doorkey_d6_breakdown": {"rpn": [null]}})",
        "expected a number");
  EXPECT_FALSE(load_paper_grid(dir / "missing.json").ok());
}

TEST(Departs, ErrorBarPlusPaperRounding) {
  EXPECT_FALSE(departs(64.0, 0.5, 64.3));
  EXPECT_TRUE(departs(60.0, 0.5, 64.3));
  EXPECT_FALSE(departs(99.13, 0.0, 99.1));
  EXPECT_TRUE(departs(99.3, 0.1, 99.1));
}

// An eval results JSON (eval::report_to_json's fields that the table reads).
json fake_eval(double success, double se, double max_step) {
  json errors = json::object();
  for (const char* k : {"all_sat", "no_prec", "max_iter", "controller", "bad_goal"}) {
    errors[k] = {{"mean", 0.0}, {"se", 0.0}};
  }
  errors["max_step"] = {{"mean", max_step}, {"se", 0.01}};
  return {{"success_rate", {{"mean", success}, {"se", se}}},
          {"errors", errors},
          {"path", "evals/x.json"},
          {"sha256", "00"}};
}

// The table rows: every learned planner, then the oracle.
std::vector<std::string> planner_rows() {
  std::vector<std::string> rows = learned_planners();
  rows.push_back("oracle");
  return rows;
}

TEST(BuildTables, EveryColumnAndPlannerOursBesideThePaper) {
  TableInputs in;
  in.scale = tiny_scale();
  auto paper = load_paper_grid(rpn::testing::source_dir() / "configs/paper/grid.json");
  ASSERT_TRUE(paper.ok());
  in.paper = *paper;
  const std::vector<std::string> rows = planner_rows();
  for (const auto& c : grid_columns()) {
    for (size_t p = 0; p < rows.size(); ++p) {
      const double s = rows[p] == "oracle" ? 1.0 : 0.1 * static_cast<double>(p + 1);
      in.evals[c.key + " " + rows[p]] = fake_eval(s, 0.02, 1.0 - s);
    }
  }
  in.data["roomgoal-train"] = {
      {"path", "data/roomgoal-train.h5"}, {"sha256", "ab"}, {"mix", {{"k-d", 21}, {"d-g", 19}}}};
  in.models["doorkey-rpn"] = {{"path", "runs/doorkey-rpn/best.pt"},
                              {"sha256", "cd"},
                              {"epochs_done", 2},
                              {"best_epoch", 1}};
  in.metrics["doorkey-rpn"] = {
      json{{"epoch", 1}, {"train", {{"loss", 2.0}}}, {"val", {{"loss", 2.5}}}},
      json{{"epoch", 2}, {"train", {{"loss", 1.0}}}, {"val", {{"loss", 1.5}}}}};
  in.models["doorkey-rpn"]["metrics"] = "runs/doorkey-rpn/metrics.jsonl";
  in.stages = {{"data doorkey-train", true, 0.1, "data/doorkey-train.h5"}};
  in.provenance = {{"git_revision", "abc1234"}, {"command", "rpn reproduce grid"}};
  in.episodes = json::array({{{"task", "doorkey-d6"},
                              {"planner", "rpn"},
                              {"path", "episodes/doorkey-d6-rpn/index.json"},
                              {"evals", {"evals/doorkey-d6-rpn.json"}},
                              {"episodes",
                               {{{"seed", 0},
                                 {"trial", 4},
                                 {"expected", "no_prec"},
                                 {"outcome", "no_prec"},
                                 {"detail", ""},
                                 {"planner_calls", 3},
                                 {"primitive_actions", 17},
                                 {"page", "episodes/doorkey-d6-rpn/s0-t4/index.html"}}}}}});

  auto t = build_tables(in);
  ASSERT_TRUE(t.ok()) << t.error().message;
  const json& j = t->table;
  ASSERT_EQ(j["columns"].size(), 6u);
  for (const auto& p : rows) {
    ASSERT_EQ(j["success"][p].size(), 6u) << p;
  }
  // RPN is row 4 -> 40 % ours vs 64.3 at D=6: a departure; the oracle has no paper number.
  EXPECT_DOUBLE_EQ(j["success"]["rpn"][2]["mean"].get<double>(), 40.0);
  EXPECT_DOUBLE_EQ(j["success"]["rpn"][2]["se"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["success"]["rpn"][2]["paper"].get<double>(), 64.3);
  EXPECT_TRUE(j["success"]["rpn"][2]["departs"].get<bool>());
  EXPECT_TRUE(j["success"]["oracle"][0]["paper"].is_null());
  EXPECT_DOUBLE_EQ(j["doorkey_d6_breakdown"]["rows"]["rpn"][6]["mean"].get<double>(), 60.0);
  EXPECT_DOUBLE_EQ(j["doorkey_d6_breakdown"]["rows"]["rpn"][6]["paper"].get<double>(), 3.3);
  EXPECT_TRUE(j["doorkey_d6_breakdown"]["rows"]["e2e"][1]["paper"].is_null());
  EXPECT_EQ(j["provenance"]["git_revision"], "abc1234");
  EXPECT_EQ(j["provenance"]["models"]["doorkey-rpn"]["sha256"], "cd");

  const std::string& md = t->markdown;
  for (const auto& c : grid_columns()) EXPECT_NE(md.find(c.title), std::string::npos) << c.title;
  EXPECT_NE(md.find("| RPN | 40.0 ± 2.0 † |"), std::string::npos) << md;
  rpn::testing::expect_contains(
      md, {"| RPN (paper) | 99.1 | 91.9 | 64.3 | 98.7 | 99.9 | 98.8 |", "| Oracle | 100.0 ± 2.0 |",
           "21 k-d + 19 d-g of 40", "| E2E (paper) | 0.0 | / | / | / | 0.3 | 92.6 | 7.1 |"});

  const std::string& html = t->html;
  // One success-against-D figure with every planner and the paper's diamonds, the RoomGoal one,
  // the stacked D=6 breakdown, the log-scale training loss with its chosen epoch.
  rpn::testing::expect_contains(
      html, {"DoorKey: success against doors to open D", "RoomGoal: success per task",
             "<title>RPN 6: 40 ± 2</title>", "<title>RPN (paper) 6: 64.3</title>",
             "<title>Oracle 4: 100 ± 2</title>", "DoorKey D=6: outcome of every episode",
             "RPN paper: Max Step 3.3 %", "doorkey models: loss per epoch (log scale)",
             "<title>RPN chosen epoch 1: 2.5</title>", "Made by `rpn reproduce grid`"});
  // The old per-planner bar charts are gone.
  EXPECT_EQ(html.find("RPN: success (%)"), std::string::npos);
  // Links to the data: evaluations, the paper's numbers, metrics, the episode viewer.
  for (const char* href :
       {"evals/x.json", "paper.json", "table.json", "runs/doorkey-rpn/metrics.jsonl",
        "episodes/doorkey-d6-rpn/index.json", "episodes/doorkey-d6-rpn/s0-t4/index.html"}) {
    EXPECT_NE(html.find(std::string("<a href=\"") + href + "\""), std::string::npos) << href;
  }
  EXPECT_NE(html.find("No Prec: 3 planner calls, 17 primitive actions"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);

  // A missing evaluation is an error naming it.
  in.evals.erase("roomgoal-kdg oracle");
  auto bad = build_tables(in);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("oracle on roomgoal-kdg"), std::string::npos);
}

TEST(PaperKitchen, LoadsTheRepositoryFileWithBounds) {
  auto k = load_paper_kitchen(rpn::testing::source_dir() / "configs/paper/kitchen.json");
  ASSERT_TRUE(k.ok()) << k.error().message;
  ASSERT_EQ(k->columns.size(), kitchen_columns().size());
  for (size_t c = 0; c < k->columns.size(); ++c)
    EXPECT_EQ(k->columns[c], kitchen_columns()[c].task);
  EXPECT_EQ(k->trials, 1000);
  EXPECT_EQ(k->seeds, 5);
  for (const auto& p : learned_planners()) ASSERT_TRUE(k->success.count(p)) << p;
  // RPN I6D1 95.3 ± <0.1 / 98.9; RP-only I6D1 <0.1 ± <0.1 / 23.9; E2E I6D3 completion <0.1.
  EXPECT_DOUBLE_EQ(k->success["rpn"][4].value, 95.3);
  EXPECT_FALSE(k->success["rpn"][4].below);
  EXPECT_TRUE(k->success_se["rpn"][4].below);
  EXPECT_EQ(k->success_se["rpn"][4].text(), "<0.1");
  EXPECT_TRUE(k->success["rp-only"][4].below);
  EXPECT_EQ(k->success["rp-only"][4].to_json(), "<0.1");
  EXPECT_DOUBLE_EQ(k->completion["rp-only"][4].value, 23.9);
  EXPECT_TRUE(k->completion["e2e"][5].below);
  EXPECT_DOUBLE_EQ(k->success_se["ss-only"][1].value, 0.7);
}

TEST(PaperKitchen, BadFilesAreOneLineErrors) {
  rpn::testing::TempDir dir;
  const std::string head = R"({"trials_per_task": 1000, "seeds": 5, "columns": ["a"], )";
  auto check = [&](const std::string& text, const std::string& needle) {
    expect_load_error(dir / "p.json", text, needle,
                      [](const auto& p) { return load_paper_kitchen(p); });
  };
  // A file whose only fault is RPN's success row `row`.
  auto check_success = [&](const std::string& row, const std::string& needle) {
    check(head + R"("success": {"rpn": )" + row +
              R"(}, "success_se": {"rpn": [1]}, "completion": {"rpn": [1]}})",
          needle);
  };
  check("{", "not JSON");
  check(R"({"columns": ["a"]})", "'trials_per_task'");
  check(head + R"("success": {"rpn": [1]}, "success_se": {"rpn": [1]}})", "'completion'");
  check_success(R"(["~1"])", "neither a number nor a bound");
  check_success(R"(["<0.1x"])", "neither a number nor a bound");
  check_success(R"([1, 2])", "1 values");
  check_success(R"(["<101"])", "outside [0, 100]");
  check(head + R"("success": {"rpn": [1]}, "success_se": {"e2e": [1]},
                  "completion": {"rpn": [1]}})",
        "planner 'rpn'");
  // The grid's file is not a kitchen file.
  EXPECT_FALSE(load_paper_kitchen(rpn::testing::source_dir() / "configs/paper/grid.json").ok());
}

TEST(Departs, PaperErrorBarsAndBounds) {
  // Exact paper numbers: our se + the paper's se + 0.05.
  EXPECT_FALSE(departs(98.0, 0.2, PaperNumber{98.5, false}, 0.3));
  EXPECT_TRUE(departs(98.0, 0.2, PaperNumber{98.5, false}, 0.1));
  // "<0.1": only above the bound by more than the bars departs.
  EXPECT_FALSE(departs(0.0, 0.0, PaperNumber{0.1, true}, 0.1));
  EXPECT_FALSE(departs(0.2, 0.1, PaperNumber{0.1, true}, 0.0));
  EXPECT_TRUE(departs(5.0, 1.0, PaperNumber{0.1, true}, 0.1));
}

// A kitchen evaluation combined from its shards (combine_seed_shards' output shape).
json fake_kitchen_eval(double success, double completion) {
  json errors = json::object();
  for (const char* k : {"all_sat", "no_prec", "max_iter", "controller", "bad_goal"}) {
    errors[k] = {{"mean", 0.0}, {"se", 0.0}};
  }
  errors["max_step"] = {{"mean", 1.0 - success}, {"se", 0.0}};
  return {{"success_rate", {{"mean", success}, {"se", 0.001}}},
          {"subgoal_completion", {{"mean", completion}, {"se", 0.001}}},
          {"errors", errors},
          {"trials", 10},
          {"seeds", 2},
          {"evals", {"evals/a-s0.json", "evals/a-s1.json"}}};
}

TEST(BuildKitchenTables, PaperColumnsBreakdownAndSweep) {
  KitchenTableInputs in;
  in.scale = *kitchen_scale("tiny");
  auto paper = load_paper_kitchen(rpn::testing::source_dir() / "configs/paper/kitchen.json");
  ASSERT_TRUE(paper.ok());
  in.paper = *paper;
  const std::vector<std::string> rows = planner_rows();
  for (const auto& c : kitchen_columns()) {
    for (const auto& p : rows) in.evals[c.task + " " + p] = fake_kitchen_eval(0.985, 0.988);
  }
  for (const auto& t : kitchen_sweep_tasks()) in.evals[t + " rpn"] = fake_kitchen_eval(0.5, 0.6);
  in.provenance = {{"git_revision", "abc1234"}, {"command", "rpn reproduce kitchen"}};

  auto t = build_kitchen_tables(in);
  ASSERT_TRUE(t.ok()) << t.error().message;
  const json& j = t->table;
  // RPN I3D2: 98.5 ± 0.1 vs the paper's 98.5 ± <0.1: no departure; E2E at 98.5 vs 5.0 departs.
  EXPECT_FALSE(j["results"]["rpn"][0]["departs"]["success"].get<bool>());
  EXPECT_TRUE(j["results"]["e2e"][0]["departs"]["success"].get<bool>());
  EXPECT_TRUE(j["results"]["oracle"][0]["paper"].is_null());
  EXPECT_FALSE(j["results"]["oracle"][0].contains("departs"));
  bool listed = false;
  for (const auto& d : j["departures"]) {
    listed |= d["planner"] == "e2e" && d["column"] == "kitchen-i3-d2" && d["metric"] == "success";
  }
  EXPECT_TRUE(listed);
  EXPECT_DOUBLE_EQ(j["sweep"]["success"][4][1]["mean"].get<double>(), 50.0);  // I=5, D=2
  EXPECT_DOUBLE_EQ(j["sweep"]["success"][5][2]["mean"].get<double>(), 98.5);  // I=6, D=3: main
  EXPECT_NEAR(j["breakdown"]["rows"]["rpn"][6]["mean"].get<double>(), 1.5, 1e-9);
  const std::string& md = t->markdown;
  EXPECT_NE(md.find("| RPN | 98.5 ± 0.1 / 98.8 ± 0.1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| E2E | 98.5 ± 0.1 † / 98.8 ± 0.1 † |"), std::string::npos) << md;
  EXPECT_NE(md.find("| RP-only (paper) | 70.3 ± 0.2 / 83.4 | 67.1 ± 0.3 / 77.4 |"),
            std::string::npos);
  EXPECT_NE(md.find("<0.1 ± <0.1 / 23.9"), std::string::npos);
  EXPECT_NE(md.find("| 5 | 50.0 ± 0.1 | 50.0 ± 0.1 | 50.0 ± 0.1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("smoke test"), std::string::npos);
  EXPECT_EQ(t->html.find("<script"), std::string::npos);
  EXPECT_NE(t->html.find("Kitchen: success per task"), std::string::npos);
  EXPECT_NE(t->html.find("<title>RPN (paper) I6D3: 97.2 ± 0.1</title>"), std::string::npos);
  EXPECT_NE(t->html.find("<title>I=5 2: 50 ± 0.1</title>"), std::string::npos);  // the sweep
  EXPECT_NE(t->html.find("<title>I=6 (paper) 3: 97.2 ± 0.1</title>"), std::string::npos);
  EXPECT_NE(t->html.find("Kitchen I=6, D=3: outcome of every episode"), std::string::npos);
  EXPECT_NE(t->html.find("<a href=\"evals/a-s1.json\""), std::string::npos);

  in.evals.erase("kitchen-i5-d2 rpn");
  auto bad = build_kitchen_tables(in);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("kitchen-i5-d2 rpn"), std::string::npos);
}

// An eval results JSON of one seed with `trials` trials and the listed failures.
json eval_with_failures(uint64_t seed, int trials,
                        const std::vector<std::pair<int, std::string>>& failed, int unlisted = 0) {
  json j = {{"config", {{"seeds", {seed}}, {"trials", trials}}}, {"failures", json::array()}};
  for (const auto& [t, kind] : failed) {
    j["failures"].push_back({{"seed", seed}, {"trial", t}, {"outcome", kind}, {"detail", ""}});
  }
  const int failures = static_cast<int>(failed.size()) + unlisted;
  j["per_seed"] = {
      {{"seed", seed}, {"trials", trials}, {"outcomes", {{"success", trials - failures}}}}};
  return j;
}

TEST(PickEpisodes, FirstSuccessThenFirstOfEachFailureKindInOutcomeOrder) {
  const auto picks =
      pick_episodes({eval_with_failures(0, 3, {{0, "max_step"}, {1, "max_step"}, {2, "no_prec"}}),
                     eval_with_failures(1, 4, {{0, "no_prec"}, {2, "controller"}})});
  ASSERT_EQ(picks.size(), 4u);
  EXPECT_EQ(picks[0].expected, "success");  // seed 0 failed everywhere: seed 1 trial 1
  EXPECT_EQ(picks[0].seed, 1u);
  EXPECT_EQ(picks[0].trial, 1);
  EXPECT_EQ(picks[1].expected, "no_prec");  // eval::kAllOutcomes order, the first listed
  EXPECT_EQ(picks[1].seed, 0u);
  EXPECT_EQ(picks[1].trial, 2);
  EXPECT_EQ(picks[2].expected, "controller");
  EXPECT_EQ(picks[3].expected, "max_step");
  EXPECT_EQ(picks[3].trial, 0);
}

TEST(PickEpisodes, ACutShortFailureListOnlyVouchesForTrialsBeforeItsEnd) {
  // Trials 0 and 2 listed, more failures unlisted: trial 1 is a success, trial 3 unknown.
  auto picks = pick_episodes({eval_with_failures(0, 10, {{0, "max_step"}, {2, "max_step"}}, 5)});
  ASSERT_EQ(picks.size(), 2u);
  EXPECT_EQ(picks[0].trial, 1);
  // Trials 0 and 1 listed and the list cut short: no trial is known to have succeeded.
  picks = pick_episodes({eval_with_failures(0, 10, {{0, "max_step"}, {1, "max_step"}}, 5)});
  ASSERT_EQ(picks.size(), 1u);
  EXPECT_EQ(picks[0].expected, "max_step");
  EXPECT_TRUE(pick_episodes({}).empty());
}

}  // namespace
}  // namespace rpn::reproduce
