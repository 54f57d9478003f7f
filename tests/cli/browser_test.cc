// Opens what a user opens in a real browser: the episode viewer of `rpn plan --html` and the
// report.html of `rpn reproduce grid` (tiny scale) with the example-episode viewers it links,
// rendered by Debian's headless Chromium (chromium-headless-shell, or chromium --headless).
// Checks that the viewer's script ran (the DOM after load names the first frame and its planner
// call), that every report figure drew data (measured in the browser: shapes of non-zero size in
// each chart's data group), that every link and image resolves to a file, that no page writes to
// the console (errors included), and that the screenshots are not blank. The screenshots stay in
// browser_artifacts/ under the test's working directory. Skipped with a message when no Chromium
// is installed (scripts/packages.txt lists it).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "rpn/base/files.h"
#include "rpn/viz/png.h"
#include "support/cli_util.h"

namespace rpn::testing {
namespace {

namespace fs = std::filesystem;

std::string find_chromium() {
  for (const char* c : {"chromium-headless-shell", "chromium"}) {
    const std::string probe = std::string("command -v ") + c + " >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return c;
  }
  return "";
}

struct BrowserRun {
  int exit_code = 0;
  std::string out;                   // stdout (the DOM for --dump-dom)
  std::vector<std::string> console;  // lines the page wrote to the console
};

// Runs the browser on `page`; `mode` is "--dump-dom" or "--screenshot=FILE".
BrowserRun chromium(const std::string& browser, const std::string& mode, const fs::path& page,
                    const fs::path& scratch) {
  const fs::path out = scratch / "browser.out", err = scratch / "browser.err";
  std::string cmd = browser;
  if (browser == "chromium") cmd += " --headless";
  cmd += " --no-sandbox --disable-gpu --enable-logging=stderr --v=0 --window-size=1280,900 " +
         mode + " " + shell_quote("file://" + fs::absolute(page).string()) + " >" +
         shell_quote(out.string()) + " 2>" + shell_quote(err.string());
  BrowserRun r;
  r.exit_code = std::system(cmd.c_str());
  r.out = slurp(out);
  // Chromium logs every console message (log, warning, error, uncaught exception) as CONSOLE.
  std::istringstream lines(slurp(err));
  for (std::string line; std::getline(lines, line);) {
    if (line.find(":CONSOLE") != std::string::npos) r.console.push_back(line);
  }
  return r;
}

// Distinct colours of a screenshot (a blank page has one).
size_t colours(const Image& img) {
  std::set<uint32_t> seen;
  for (size_t i = 0; i + 2 < img.rgb.size() && seen.size() < 1000; i += 3) {
    seen.insert(uint32_t{img.rgb[i]} << 16 | uint32_t{img.rgb[i + 1]} << 8 | img.rgb[i + 2]);
  }
  return seen.size();
}

// Every value of `attr`="..." in `html` that names a file (not a fragment or a URL).
std::vector<std::string> local_refs(const std::string& html, const std::string& attr) {
  std::vector<std::string> refs;
  const std::regex re(attr + "=\"([^\"#:]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator();
       ++it) {
    refs.push_back((*it)[1].str());
  }
  return refs;
}

// Per figure: "<title>|<drawn data shapes>|<svg width>x<height>", one per line, measured after
// layout. Appended to a copy of the report (same directory, so the same links).
constexpr const char* kProbe = R"(<script>
const rows = [];
document.querySelectorAll('figure').forEach(f => {
  const svg = f.querySelector('svg');
  if (!svg) { rows.push('(no svg)|0|0x0'); return; }
  let drawn = 0;
  svg.querySelectorAll('g.data polyline, g.data circle, g.data rect, g.data path, g.data line')
      .forEach(e => { const b = e.getBBox(); if (b.width > 0 || b.height > 0) drawn++; });
  const r = svg.getBoundingClientRect();
  rows.push(svg.querySelector('title').textContent + '|' + drawn + '|' +
            Math.round(r.width) + 'x' + Math.round(r.height));
});
const pre = document.createElement('pre');
pre.id = 'probe';
pre.textContent = 'PROBE\n' + rows.join('\n') + '\nEND';
document.body.appendChild(pre);
</script>
)";

TEST(Browser, EpisodeViewerAndReportRender) {
  const std::string browser = find_chromium();
  if (browser.empty()) GTEST_SKIP() << "no chromium-headless-shell or chromium on PATH";
  TempDir dir;
  const fs::path artifacts = fs::current_path() / "browser_artifacts";
  fs::create_directories(artifacts);

  // The viewer of `rpn plan --html`.
  const auto viewer = dir / "viewer";
  auto r = run_rpn({"plan", "--planner", "oracle", "--task", "doorkey-d2", "--seed", "0", "--html",
                    viewer.string()},
                   dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  BrowserRun b = chromium(browser, "--dump-dom", viewer / "index.html", dir.path());
  ASSERT_EQ(b.exit_code, 0);
  EXPECT_NE(b.out.find("src=\"step_0000.png\""), std::string::npos) << b.out.substr(0, 2000);
  EXPECT_NE(b.out.find("frame 1 / "), std::string::npos);
  EXPECT_NE(b.out.find("call 0 ("), std::string::npos);
  EXPECT_NE(b.out.find("controller: ok"), std::string::npos);
  EXPECT_TRUE(b.console.empty()) << b.console.front();

  const auto shot = artifacts / "viewer.png";
  b = chromium(browser, "--screenshot=" + shot.string(), viewer / "index.html", dir.path());
  ASSERT_EQ(b.exit_code, 0);
  auto img = viz::read_png(shot);
  ASSERT_TRUE(img.ok()) << img.error().message;
  EXPECT_EQ(img->width, 1280);
  EXPECT_GT(colours(*img), 20u);  // text, the frame's cells and the trace box

  // The report of a tiny reproduction.
  const auto report_dir = dir / "report";
  r = run_rpn({"reproduce", "grid", "--scale", "tiny", "--quiet", "--out", report_dir.string()},
              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path report = report_dir / "report.html";
  const std::string html = slurp(report);

  // Every link and image of the report resolves to a file beside it.
  const auto hrefs = local_refs(html, "href");
  EXPECT_GE(hrefs.size(), 30u);  // 30 evaluations alone
  std::vector<std::string> viewers;
  for (const auto& h : hrefs) {
    EXPECT_TRUE(fs::is_regular_file(report_dir / h)) << h;
    if (h.find("episodes/") == 0 && h.size() > 11 && h.substr(h.size() - 11) == "/index.html") {
      viewers.push_back(h);
    }
  }
  EXPECT_TRUE(local_refs(html, "src").empty());  // figures are inline

  // Every figure draws data: measured in the browser on a copy with the probe script.
  const fs::path probe = report_dir / "report_probe.html";
  std::string probed = html;
  probed.insert(probed.rfind("</body>"), kProbe);
  ASSERT_TRUE(write_file_atomic(probe, probed).ok());
  b = chromium(browser, "--dump-dom", probe, dir.path());
  ASSERT_EQ(b.exit_code, 0);
  EXPECT_TRUE(b.console.empty()) << b.console.front();
  const size_t p0 = b.out.find("PROBE\n"), p1 = b.out.find("\nEND");
  ASSERT_NE(p0, std::string::npos) << "the probe did not run";
  std::istringstream rows(b.out.substr(p0 + 6, p1 - p0 - 6));
  int figures = 0;
  for (std::string row; std::getline(rows, row);) {
    ++figures;
    const size_t a = row.rfind('|', row.rfind('|') - 1), c = row.rfind('|');
    const int drawn = std::stoi(row.substr(a + 1, c - a - 1));
    // Two success figures hold 5 planners x 3 points; a training figure at the tiny scale has
    // one epoch, so a point per series.
    EXPECT_GE(drawn, 2) << row;
    EXPECT_EQ(row.find("|0x"), std::string::npos) << row;
  }
  // Success vs D, RoomGoal, the D=6 breakdown, and per domain a loss figure and four accuracy
  // figures.
  EXPECT_EQ(figures, 3 + 2 * 5) << b.out.substr(p0, p1 - p0);
  EXPECT_NE(b.out.find("DoorKey: success against doors to open D|"), std::string::npos);

  const auto report_shot = artifacts / "report.png";
  b = chromium(browser, "--screenshot=" + report_shot.string(), report, dir.path());
  ASSERT_EQ(b.exit_code, 0);
  EXPECT_TRUE(b.console.empty()) << b.console.front();
  auto rep = viz::read_png(report_shot);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  EXPECT_GT(colours(*rep), 20u);  // tables and the charts' colours

  // The linked example episodes: each page's frames exist and its script shows the first one.
  ASSERT_FALSE(viewers.empty()) << "the report links no example episode";
  for (const auto& v : viewers) {
    const fs::path page = report_dir / v;
    const std::string text = slurp(page);
    const std::regex frame("\"image\":\"([^\"]+)\"");
    int frames = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), frame);
         it != std::sregex_iterator(); ++it) {
      const std::string f = (*it)[1].str();
      EXPECT_TRUE(fs::is_regular_file(page.parent_path() / f)) << v << ": " << f;
      ++frames;
    }
    EXPECT_GT(frames, 0) << v;
    b = chromium(browser, "--dump-dom", page, dir.path());
    ASSERT_EQ(b.exit_code, 0);
    EXPECT_NE(b.out.find("frame 1 / "), std::string::npos) << v;
    EXPECT_NE(b.out.find("call 0 ("), std::string::npos) << v;
    EXPECT_TRUE(b.console.empty()) << v << ": " << b.console.front();
  }
  b = chromium(browser, "--screenshot=" + (artifacts / "episode.png").string(),
               report_dir / viewers.front(), dir.path());
  ASSERT_EQ(b.exit_code, 0);
  auto ep = viz::read_png(artifacts / "episode.png");
  ASSERT_TRUE(ep.ok()) << ep.error().message;
  EXPECT_GT(colours(*ep), 20u);
}

}  // namespace
}  // namespace rpn::testing
