// `rpn eval`, `rpn plan` and `rpn bench eval` as a user runs them: results JSON, determinism
// across --workers, frames, and one-line errors with exit code 2.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "rpn/viz/gif.h"
#include "rpn/viz/png.h"
#include "support/cli_util.h"

namespace rpn::testing {
namespace {

nlohmann::json read_json(const std::filesystem::path& p) { return nlohmann::json::parse(slurp(p)); }

// The JSON without the parts that may differ between equal runs.
nlohmann::json stable(nlohmann::json j) {
  j.erase("latency_ms");
  j.erase("timing");
  j.erase("provenance");
  j["config"].erase("workers");
  return j;
}

TEST(EvalCli, OracleResultsAreIdenticalForAnyWorkers) {
  TempDir dir;
  auto a = run_rpn({"eval", "--planner", "oracle", "--task", "doorkey-d3", "--trials", "40",
                    "--seeds", "3", "--out", (dir / "a.json").string()},
                   dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find("success rate"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("Max Step"), std::string::npos);
  auto b = run_rpn({"eval", "--planner", "oracle", "--task", "doorkey-d3", "--trials", "40",
                    "--seeds", "3", "--workers", "2", "--out", (dir / "b.json").string()},
                   dir);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto ja = read_json(dir / "a.json");
  const auto jb = read_json(dir / "b.json");
  EXPECT_EQ(stable(ja), stable(jb));
  EXPECT_EQ(ja["format"], "rpn-eval-results");
  EXPECT_EQ(ja["planner"], "oracle");
  EXPECT_TRUE(ja["model"].is_null());
  EXPECT_EQ(ja["config"]["seeds"], (nlohmann::json{0, 1, 2}));
  EXPECT_EQ(ja["per_seed"].size(), 3u);
  EXPECT_GE(ja["success_rate"]["mean"].get<double>(), 0.95);
  EXPECT_TRUE(ja["provenance"].contains("git_revision"));
  int total = 0;
  for (const auto& [k, v] : ja["per_seed"][0]["outcomes"].items()) total += v.get<int>();
  EXPECT_EQ(total, 40);
  // An existing output is not overwritten without --force.
  auto c = run_rpn({"eval", "--planner", "oracle", "--task", "doorkey-d3", "--trials", "2",
                    "--seeds", "1", "--out", (dir / "a.json").string()},
                   dir);
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_TRUE(is_one_line(c.err)) << c.err;
}

TEST(PlanCli, OracleEpisodeWithFrames) {
  TempDir dir;
  auto r = run_rpn({"plan", "--planner", "oracle", "--task", "doorkey-d4", "--seed", "3",
                    "--frames", (dir / "frames").string()},
                   dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("outcome Success"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("depth 2: goal Holding("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("controller: ok"), std::string::npos) << r.out;
  // One frame per primitive action plus the final one, and the GIF of them all.
  const auto pos = r.out.find("primitive actions ");
  ASSERT_NE(pos, std::string::npos);
  const int actions = std::stoi(r.out.substr(pos + 18));
  auto first = viz::read_png(dir / "frames" / "step_0000.png");
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_TRUE(std::filesystem::exists(dir / "frames" / fmt::format("step_{:04d}.png", actions)));
  EXPECT_FALSE(
      std::filesystem::exists(dir / "frames" / fmt::format("step_{:04d}.png", actions + 1)));
  auto gif = viz::read_gif(dir / "frames" / "episode.gif");
  ASSERT_TRUE(gif.ok()) << gif.error().message;
  EXPECT_EQ(static_cast<int>(gif->frames.size()), actions + 1);
  EXPECT_EQ(gif->width, first->width);
}

TEST(PlanCli, ReplaysTheEvalTrial) {
  // The same (seed, trial) is the same instance in plan and eval: a one-trial eval and the plan
  // agree on the number of primitive actions.
  TempDir dir;
  auto p = run_rpn(
      {"plan", "--planner", "oracle", "--task", "roomgoal-kdg", "--seed", "4", "--trial", "0"},
      dir);
  ASSERT_EQ(p.exit_code, 0) << p.err;
  auto e = run_rpn({"eval", "--planner", "oracle", "--task", "roomgoal-kdg", "--seed", "4",
                    "--seeds", "1", "--trials", "1", "--out", (dir / "e.json").string()},
                   dir);
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto j = read_json(dir / "e.json");
  const int actions = static_cast<int>(j["primitive_actions"]["mean"].get<double>());
  EXPECT_NE(p.out.find(fmt::format("primitive actions {}", actions)), std::string::npos) << p.out;
}

TEST(BenchCli, EvalPrintsRates) {
  TempDir dir;
  auto r = run_rpn({"bench", "eval", "--episodes", "30"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("episodes/cpu-s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("oracle"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace rpn::testing
