#pragma once
// A self-contained HTML report: headings, paragraphs, tables and inline SVG charts (grouped bars
// with error bars, line charts), no scripts, no external files. `rpn reproduce` writes one.
//
//   viz::HtmlReport r("Grid reproduction");
//   r.heading("Success rate");
//   r.table({.header = {"planner", "D=2"}, .rows = {{"rpn", "99.1"}}});
//   r.bar_chart(chart);
//   RPN_RETURN_IF_ERROR(write_file_atomic("report.html", r.html()));

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rpn::viz {

// Escapes & < > " ' for HTML text and attribute values.
std::string html_escape(std::string_view text);

struct HtmlTable {
  std::string caption;                         // empty: none
  std::vector<std::string> header;             // column titles
  std::vector<std::vector<std::string>> rows;  // cells (text, escaped); rows may be shorter
};

// One series of a grouped bar chart: a value per group (nullopt = no bar, e.g. not reported),
// with an optional error bar half-width per group (0 = none).
struct BarSeries {
  std::string name;
  std::string color;  // CSS colour, e.g. "#1f77b4"
  std::vector<std::optional<double>> values;
  std::vector<double> errors;  // empty or one per group
};

struct BarChart {
  std::string title;
  std::string y_label;
  double y_max = 100.0;             // top of the axis (> 0); values above are clipped
  std::vector<std::string> groups;  // x categories
  std::vector<BarSeries> series;    // bars within a group, left to right
};

struct LineSeries {
  std::string name;
  std::string color;
  std::vector<std::pair<double, double>> points;  // (x, y), drawn in order
  bool dashed = false;
  bool in_legend = true;  // false: e.g. a dashed twin explained in the text
};

struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<LineSeries> series;  // the axes span all points; an empty chart draws its frame
};

// The charts as standalone <svg> elements.
std::string bar_chart_svg(const BarChart& chart);
std::string line_chart_svg(const LineChart& chart);

class HtmlReport {
 public:
  explicit HtmlReport(std::string title);

  void heading(std::string_view text, int level = 2);  // level 1..4
  void paragraph(std::string_view text);
  void preformatted(std::string_view text);
  void table(const HtmlTable& table);
  void bar_chart(const BarChart& chart);
  void line_chart(const LineChart& chart);
  // Charts side by side until end_row().
  void begin_row();
  void end_row();

  // The whole document.
  std::string html() const;

 private:
  std::string title_;
  std::string body_;
};

}  // namespace rpn::viz
