// The self-contained HTML report writer (src/rpn/viz/report.h).

#include "rpn/viz/report.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_util.h"

namespace rpn::viz {
namespace {

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

TEST(HtmlEscape, EscapesMarkup) {
  EXPECT_EQ(html_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(html_escape("plain ± 1.0"), "plain ± 1.0");
}

// The value of attribute `name` in the first element starting with `tag` at or after `from`.
double attr(const std::string& svg, const std::string& tag, const std::string& name,
            size_t from = 0) {
  const size_t p = svg.find(tag, from);
  const size_t a = svg.find(" " + name + "=\"", p) + name.size() + 3;
  return std::stod(svg.substr(a, svg.find('"', a) - a));
}

TEST(StackedBarChart, SegmentsStackToTheirSumWithLabelsInside) {
  StackedBarChart c;
  c.title = "RPN <outcomes>";
  c.segments = {"Success", "No Prec", "Max Step"};
  c.colors = {"#0a0", "#a00", "#777"};
  c.bars = {{"RPN", "ours", {60.0, 39.0, 1.0}, {2.0, 1.0, 0.5}, false},
            {"RPN", "paper", {64.3, std::nullopt, 3.3}, {}, true}};
  const std::string svg = stacked_bar_chart_svg(c);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("RPN &lt;outcomes&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("RPN <outcomes>"), std::string::npos);
  // 5 segments (the missing one has none) + 3 legend swatches.
  EXPECT_EQ(count(svg, "<rect"), 8);
  EXPECT_EQ(count(svg, "fill-opacity"), 2);  // the paper's two segments
  // The first bar's segments touch: success ends where No Prec begins, and a 60 % segment is
  // 60/39 times a 39 % one.
  const size_t first = svg.find("<rect");
  const size_t second = svg.find("<rect", first + 1);
  const double h1 = attr(svg, "<rect", "height", first), y1 = attr(svg, "<rect", "y", first);
  const double h2 = attr(svg, "<rect", "height", second), y2 = attr(svg, "<rect", "y", second);
  EXPECT_NEAR(y2 + h2, y1, 0.11);
  EXPECT_NEAR(h1 / h2, 60.0 / 39.0, 0.01);
  // Labels only where they fit: 60 and 39 and 64, not the 1 % or 3.3 % slivers.
  EXPECT_NE(svg.find(">60<"), std::string::npos);
  EXPECT_NE(svg.find(">39<"), std::string::npos);
  EXPECT_EQ(svg.find(">1.0<"), std::string::npos);
  EXPECT_EQ(svg.find(">3.3<"), std::string::npos);
  // ± se in the tooltip.
  EXPECT_NE(svg.find("RPN ours: Success 60.0 ± 2.0 %"), std::string::npos);
}

TEST(LineChart, PolylinePerSeriesDashedWhenAsked) {
  LineChart c;
  c.title = "loss";
  c.series = {{"train", "#1", {{1, 2.0}, {2, 1.5}, {3, 1.2}}, {}},
              {"val", "#2", {{1, 2.2}, {2, 1.9}, {3, 1.8}}, {}, true},
              {"empty", "#3", {}, {}}};
  const std::string svg = line_chart_svg(c);
  EXPECT_EQ(count(svg, "<polyline"), 2);
  EXPECT_EQ(count(svg,
                  "<polyline fill=\"none\" stroke=\"#2\" stroke-width=\"1.8\" "
                  "stroke-dasharray"),
            1);
  EXPECT_EQ(count(svg, "<circle"), 6 + 3);  // points + legend markers
  // An empty chart still draws.
  EXPECT_NE(line_chart_svg(LineChart{}).find("</svg>"), std::string::npos);
}

TEST(LineChart, ErrorBarsWithCapsAndMarkersOnlySeries) {
  LineChart c;
  c.y_min = 0.0;
  c.y_max = 100.0;
  c.x_categories = {"a", "b"};
  c.dodge = 10;
  LineSeries ours{"ours", "#00f", {{0, 50.0}, {1, 20.0}}, {5.0, 0.0}};
  ours.slot = 0;
  LineSeries paper{"paper", "#f00", {{0, 60.0}}, {}};
  paper.line = false;
  paper.marker = Marker::kDiamond;
  paper.slot = 1;
  c.series = {ours, paper};
  const std::string svg = line_chart_svg(c);
  EXPECT_EQ(count(svg, "<polyline"), 1);  // the paper's series has no line
  EXPECT_EQ(count(svg, "stroke=\"#00f\" stroke-width=\"1.2\""), 3);  // one bar + two caps
  EXPECT_NE(svg.find("<title>ours a: 50 ± 5</title>"), std::string::npos);
  EXPECT_NE(svg.find("<title>paper a: 60</title>"), std::string::npos);
  // The slots sit apart at the same x: the error bar's x differs from the diamond's.
  const size_t bar = svg.rfind("<line", svg.find("stroke=\"#00f\" stroke-width=\"1.2\""));
  const double bar_x = attr(svg, "<line", "x1", bar);
  const size_t d = svg.find("<path d=\"M");
  const double diamond_x = std::stod(svg.substr(d + 10, svg.find(' ', d + 10) - d - 10));
  EXPECT_NEAR(diamond_x - bar_x, 10.0, 0.11);
  // The categories label the axis.
  EXPECT_NE(svg.find(">a</text>"), std::string::npos);
  EXPECT_NE(svg.find(">b</text>"), std::string::npos);
}

TEST(LineChart, LogAxisHasDecadeTicksAndKeepsRatios) {
  LineChart c;
  c.log_y = true;
  c.x_integer = true;
  c.series = {{"loss", "#000", {{1, 1.0}, {2, 0.1}, {3, 0.01}, {4, 0.0}}, {}}};
  const std::string svg = line_chart_svg(c);
  for (const char* tick : {">0.01<", ">0.1<", ">1<"}) {
    EXPECT_NE(svg.find(tick), std::string::npos) << tick;
  }
  EXPECT_EQ(svg.find(">1.5<"), std::string::npos);  // integer x ticks only
  // Equal ratios are equal distances: 1 -> 0.1 -> 0.01 in equal steps; the 0 is left out.
  const size_t p = svg.find("points=\"");
  std::vector<double> ys;
  std::string pts = svg.substr(p + 8, svg.find('"', p + 8) - p - 8);
  for (size_t c0 = pts.find(','); c0 != std::string::npos; c0 = pts.find(',', c0 + 1)) {
    ys.push_back(std::stod(pts.substr(c0 + 1)));
  }
  ASSERT_EQ(ys.size(), 3u);
  EXPECT_NEAR(ys[1] - ys[0], ys[2] - ys[1], 0.11);
}

TEST(LineChart, LegendWrapsInsteadOfRunningOff) {
  LineChart c;
  c.plot_width = 200;
  for (int i = 0; i < 8; ++i) {
    c.series.push_back({"series number " + std::to_string(i), "#000", {{0, 1.0}}, {}});
  }
  const std::string svg = line_chart_svg(c);
  const double width = attr(svg, "<svg", "width");
  size_t p = 0;
  while ((p = svg.find("text-anchor=\"start\"", p + 1)) != std::string::npos) {
    const size_t t = svg.rfind("<text", p);
    EXPECT_LT(attr(svg, "<text", "x", t), width);
  }
}

TEST(HtmlReport, SelfContainedDocument) {
  HtmlReport r("Grid & friends");
  r.heading("Success");
  r.table({"caption", {"planner", "D=2"}, {{"RPN", "99.1 ± 0.2"}, {"<b>", "x"}}});
  r.begin_row();
  LineChart c;
  c.series = {{"s", "#000", {{0, 1.0}}, {}}};
  r.figure(line_chart_svg(c), "What it shows & how", {{"evals/a.json", ""}, {"b.jsonl", "b"}});
  r.end_row();
  r.links({{{"episodes/x/index.html", "seed 0 trial 1"}, "Max Step"}});
  r.paragraph("a < b");
  r.preformatted("{\"k\": 1}");
  const std::string html = r.html();
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  rpn::testing::expect_contains(
      html, {"<title>Grid &amp; friends</title>", "<th>RPN</th><td>99.1 ± 0.2</td>",
             "<th>&lt;b&gt;</th>", "<svg", "<figcaption>What it shows &amp; how",
             "<a href=\"evals/a.json\">evals/a.json</a>", "<a href=\"b.jsonl\">b</a>",
             "<a href=\"episodes/x/index.html\">seed 0 trial 1</a> Max Step", "<p>a &lt; b</p>"});
  // Nothing loaded from elsewhere, no scripts.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

}  // namespace
}  // namespace rpn::viz
