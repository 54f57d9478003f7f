// Opens what a user opens in a real browser: the episode viewer of `rpn plan --html` and the
// report.html of `rpn reproduce grid`, rendered by Debian's headless Chromium
// (chromium-headless-shell, or chromium --headless). Checks that the page's script ran (the DOM
// after load names the first frame and its planner call) and that the screenshot is not blank.
// Skipped with a message when no Chromium is installed (scripts/packages.txt lists it).

#include <gtest/gtest.h>

#include <cstdlib>
#include <set>
#include <string>

#include "cli/cli_util.h"
#include "rpn/viz/png.h"

namespace rpn::testing {
namespace {

std::string find_chromium() {
  for (const char* c : {"chromium-headless-shell", "chromium"}) {
    const std::string probe = std::string("command -v ") + c + " >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return c;
  }
  return "";
}

// Runs the browser on `page`; `mode` is "--dump-dom" or "--screenshot=FILE".
int chromium(const std::string& browser, const std::string& mode, const std::filesystem::path& page,
             const std::filesystem::path& out) {
  std::string cmd = browser;
  if (browser == "chromium") cmd += " --headless";
  cmd += " --no-sandbox --disable-gpu --window-size=1280,900 " + mode + " " +
         shell_quote("file://" + page.string()) + " >" + shell_quote(out.string()) +
         " 2>/dev/null";
  return std::system(cmd.c_str());
}

// Distinct colours of a screenshot (a blank page has one).
size_t colours(const Image& img) {
  std::set<uint32_t> seen;
  for (size_t i = 0; i + 2 < img.rgb.size() && seen.size() < 1000; i += 3) {
    seen.insert(uint32_t{img.rgb[i]} << 16 | uint32_t{img.rgb[i + 1]} << 8 | img.rgb[i + 2]);
  }
  return seen.size();
}

TEST(Browser, EpisodeViewerAndReportRender) {
  const std::string browser = find_chromium();
  if (browser.empty()) GTEST_SKIP() << "no chromium-headless-shell or chromium on PATH";
  TempDir dir;
  const auto viewer = dir / "viewer";
  auto r = run_rpn({"plan", "--planner", "oracle", "--task", "doorkey-d2", "--seed", "0", "--html",
                    viewer.string()},
                   dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(chromium(browser, "--dump-dom", viewer / "index.html", dir / "dom.html"), 0);
  const std::string dom = slurp(dir / "dom.html");
  EXPECT_NE(dom.find("src=\"step_0000.png\""), std::string::npos) << dom.substr(0, 2000);
  EXPECT_NE(dom.find("frame 1 / "), std::string::npos);
  EXPECT_NE(dom.find("call 0 ("), std::string::npos);
  EXPECT_NE(dom.find("controller: ok"), std::string::npos);

  const auto shot = dir / "viewer.png";
  ASSERT_EQ(chromium(browser, "--screenshot=" + shot.string(), viewer / "index.html",
                     dir / "log.txt"),
            0);
  auto img = viz::read_png(shot);
  ASSERT_TRUE(img.ok()) << img.error().message;
  EXPECT_EQ(img->width, 1280);
  EXPECT_GT(colours(*img), 20u);  // text, the frame's cells and the trace box

  const auto report_dir = dir / "report";
  r = run_rpn({"reproduce", "grid", "--scale", "tiny", "--quiet", "--out", report_dir.string()},
              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report_shot = dir / "report.png";
  ASSERT_EQ(chromium(browser, "--screenshot=" + report_shot.string(), report_dir / "report.html",
                     dir / "log2.txt"),
            0);
  auto rep = viz::read_png(report_shot);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  EXPECT_GT(colours(*rep), 20u);  // tables and the charts' colours
}

}  // namespace
}  // namespace rpn::testing
