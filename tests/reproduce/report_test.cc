// The self-contained HTML report writer (src/rpn/viz/report.h).

#include "rpn/viz/report.h"

#include <gtest/gtest.h>

#include <string>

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

TEST(BarChart, OneRectPerPresentValueAndErrorBars) {
  BarChart c;
  c.title = "RPN <success>";
  c.groups = {"D=2", "D=4", "D=6"};
  c.series = {{"ours", "#111", {99.0, 80.0, 50.0}, {0.5, 0.0, 2.0}},
              {"paper", "#222", {99.1, std::nullopt, 64.3}, {}}};
  const std::string svg = bar_chart_svg(c);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  // 5 bars + 2 legend swatches.
  EXPECT_EQ(count(svg, "<rect"), 7);
  // Two error bars of 3 lines each (the zero-width one is skipped).
  EXPECT_EQ(count(svg, "stroke=\"#000\""), 6);
  EXPECT_NE(svg.find("RPN &lt;success&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("RPN <success>"), std::string::npos);
  EXPECT_NE(svg.find(">64.3<"), std::string::npos);
}

TEST(BarChart, TallerValueGivesTallerBar) {
  BarChart c;
  c.groups = {"a"};
  auto height_of = [&](double v) {
    c.series = {{"s", "#000", {v}, {}}};
    const std::string svg = bar_chart_svg(c);
    const size_t p = svg.find("<rect");
    const size_t h = svg.find("height=\"", p) + 8;
    return std::stod(svg.substr(h, svg.find('"', h) - h));
  };
  EXPECT_GT(height_of(80), height_of(40));
  EXPECT_NEAR(height_of(100), 2 * height_of(50), 0.2);
  EXPECT_NEAR(height_of(150), height_of(100), 1e-9);  // clipped at y_max
}

TEST(LineChart, PolylinePerSeriesDashedWhenAsked) {
  LineChart c;
  c.title = "loss";
  c.series = {{"train", "#1", {{1, 2.0}, {2, 1.5}, {3, 1.2}}, false},
              {"val", "#2", {{1, 2.2}, {2, 1.9}, {3, 1.8}}, true},
              {"empty", "#3", {}, false}};
  const std::string svg = line_chart_svg(c);
  EXPECT_EQ(count(svg, "<polyline"), 2);
  EXPECT_EQ(count(svg, "stroke-dasharray"), 1);
  EXPECT_EQ(count(svg, "<circle"), 6);
  // An empty chart still draws.
  EXPECT_NE(line_chart_svg(LineChart{}).find("</svg>"), std::string::npos);
}

TEST(HtmlReport, SelfContainedDocument) {
  HtmlReport r("Grid & friends");
  r.heading("Success");
  r.table({"caption", {"planner", "D=2"}, {{"RPN", "99.1 ± 0.2"}, {"<b>", "x"}}});
  r.begin_row();
  BarChart c;
  c.groups = {"x"};
  c.series = {{"s", "#000", {1.0}, {}}};
  r.bar_chart(c);
  r.end_row();
  r.paragraph("a < b");
  r.preformatted("{\"k\": 1}");
  const std::string html = r.html();
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<title>Grid &amp; friends</title>"), std::string::npos);
  EXPECT_NE(html.find("<th>RPN</th><td>99.1 ± 0.2</td>"), std::string::npos);
  EXPECT_NE(html.find("<th>&lt;b&gt;</th>"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("<p>a &lt; b</p>"), std::string::npos);
  // Nothing loaded from elsewhere, no scripts.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

}  // namespace
}  // namespace rpn::viz
