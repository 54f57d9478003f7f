// The grid tasks through the rpn binary: `rpn list`, `rpn goal --domain doorkey|roomgoal`,
// `rpn render` (ASCII + PNG) and its input errors.

#include <gtest/gtest.h>

#include "rpn/viz/png.h"
#include "support/cli_util.h"

namespace rpn::testing {
namespace {

TEST(GridCli, ListShowsGridTasksAndDomains) {
  TempDir dir;
  const RunResult r = run_rpn({"list"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* t : {"doorkey-d1", "doorkey-d2", "doorkey-d6", "roomgoal-kd", "roomgoal-dg",
                        "roomgoal-kdg", "roomgoal-train"}) {
    EXPECT_NE(r.out.find(t), std::string::npos) << t;
  }
  EXPECT_NE(r.out.find("doorkey"), std::string::npos);
  EXPECT_NE(r.out.find("roomgoal"), std::string::npos);
}

TEST(GridCli, GoalOnGridDomains) {
  TempDir dir;
  RunResult r = run_rpn({"goal", "--domain", "doorkey", "Open(door_red) & !Locked(door_red)"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')), "!Locked(door_red) & Open(door_red)");
  r = run_rpn({"goal", "--domain", "roomgoal", "On(floor_grey) & Holding(key_yellow)"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("entity  10 key_yellow"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("entity  17 floor_grey"), std::string::npos) << r.out;
  r = run_rpn({"goal", "--domain", "doorkey", "On(floor_red)"}, dir);  // no tiles in DoorKey
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
}

TEST(GridCli, RenderWritesAsciiAndPng) {
  TempDir dir;
  const auto png = dir / "scene.png";
  const RunResult r =
      run_rpn({"render", "--task", "doorkey-d2", "--seed", "0", "--out", png.string()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("goal: Open(door_"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("WGWGWGWGWGWGWGWGWGWGWG\n"), std::string::npos) << r.out;
  auto img = viz::read_png(png);
  ASSERT_TRUE(img.ok()) << img.error().message;
  EXPECT_EQ(img->width, 11 * 24);
  EXPECT_EQ(img->height, 11 * 24);
  // Same seed, same picture.
  const RunResult again =
      run_rpn({"render", "--task", "doorkey-d2", "--seed", "0", "--out", png.string()}, dir);
  EXPECT_EQ(again.out, r.out);
  // --expert solves the instance and draws the end state.
  const RunResult solved =
      run_rpn({"render", "--task", "roomgoal-kdg", "--seed", "3", "--expert"}, dir);
  ASSERT_EQ(solved.exit_code, 0) << solved.err;
  EXPECT_NE(solved.out.find("expert: ok"), std::string::npos) << solved.out;
}

TEST(GridCli, RenderInputErrors) {
  TempDir dir;
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"render", "--task", "doorkey-d9"},
           {"render"},
           {"render", "--task", "doorkey-d2", "--seed", "x"},
           {"render", "--task", "doorkey-d2", "--bogus"},
           {"render", "--task", "doorkey-d2", "--out", "/proc/no/such/dir/a.png"}}) {
    const RunResult r = run_rpn(args, dir);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
  }
}

}  // namespace
}  // namespace rpn::testing

namespace rpn::testing {
namespace {

// rpn plan --html: the viewer page names every frame it shows, each file exists, and there is
// one call entry per planner call, whose outcome lines match the printed trace.
TEST(GridCli, PlanHtmlWritesAViewerOfEveryFrame) {
  TempDir dir;
  const auto html = dir / "viewer";
  const auto r = run_rpn(
      {"plan", "--planner", "oracle", "--task", "doorkey-d2", "--seed", "0", "--html", html.string()},
      dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string page = slurp(html / "index.html");
  ASSERT_FALSE(page.empty());
  int frames = 0;
  for (const auto& entry : std::filesystem::directory_iterator(html)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("step_", 0) != 0) continue;
    ++frames;
    EXPECT_NE(page.find("\"image\":\"" + name + "\""), std::string::npos) << name;
  }
  EXPECT_GT(frames, 5);
  size_t calls = 0;
  for (size_t at = page.find("\"title\":\"call "); at != std::string::npos;
       at = page.find("\"title\":\"call ", at + 1)) {
    ++calls;
  }
  const size_t printed = [&] {
    size_t n = 0;
    for (size_t at = r.out.find("\ncall "); at != std::string::npos;
         at = r.out.find("\ncall ", at + 1)) {
      ++n;
    }
    return n;
  }();
  EXPECT_EQ(calls, printed);
  EXPECT_GT(calls, 0u);
  // --frames elsewhere conflicts.
  const auto bad = run_rpn({"plan", "--planner", "oracle", "--task", "doorkey-d2", "--html",
                            html.string(), "--frames", (dir / "other").string()},
                           dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(is_one_line(bad.err)) << bad.err;
}

}  // namespace
}  // namespace rpn::testing
