#pragma once
// A self-contained HTML report: headings, paragraphs, tables, link lists and figures (inline SVG
// line charts with error bars, markers and a log axis; stacked bar charts), each figure with a
// caption and the data files it was drawn from. No scripts, no external resources (links to the
// data files are relative to the page). `rpn reproduce` writes one (docs/decisions.md V-8).
//
//   viz::HtmlReport r("Grid reproduction");
//   r.heading("Success rate");
//   r.table({.header = {"planner", "D=2"}, .rows = {{"rpn", "99.1"}}});
//   r.figure(viz::line_chart_svg(chart), "Success against D ...", {{"evals/a.json", "a"}});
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

// A link to a file beside the page.
struct Link {
  std::string href;  // relative to the page, e.g. "evals/doorkey-d6-rpn.json"
  std::string text;  // empty: the href
};

enum class Marker { kNone, kCircle, kDiamond, kRing };

// One series of a line chart: points joined in order (unless `line` is false), each with an
// optional error bar (half-width, with caps) and a marker.
struct LineSeries {
  std::string name;
  std::string color;                              // CSS colour, e.g. "#1f77b4"
  std::vector<std::pair<double, double>> points;  // (x, y); non-finite ones are skipped
  std::vector<double> errors;                     // empty or one half-width per point (0: none)
  bool dashed = false;
  bool line = true;  // false: markers only (e.g. the paper's values)
  Marker marker = Marker::kCircle;
  double marker_size = 2.5;  // radius in px
  bool in_legend = true;
  int slot = -1;  // series with the same slot >= 0 share a horizontal offset (LineChart::dodge)
};

// A legend entry that is not a series (e.g. "◇ paper" for markers of every colour).
struct LegendEntry {
  std::string name;
  std::string color;
  Marker marker = Marker::kCircle;
  bool line = false;
  bool dashed = false;
};

struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<LineSeries> series;
  // Non-empty: a categorical x axis, x = 0 .. n-1 drawn as these labels.
  std::vector<std::string> x_categories;
  bool x_integer = false;              // numeric x ticks at whole numbers only (epochs, D)
  bool log_y = false;                  // a log10 axis; points with y <= 0 are skipped
  std::optional<double> y_min, y_max;  // fixed axis range; otherwise the data's (with errors)
  double dodge = 0.0;  // px between neighbouring slots, so error bars at one x do not overlap
  std::vector<LegendEntry> extra_legend;       // after the series' entries
  double plot_width = 330, plot_height = 170;  // px
};

// Bars of stacked segments (e.g. the outcome categories of a planner, summing to 100 %).
struct StackedBar {
  std::string group;  // bars of one group sit together under its label ("RPN")
  std::string label;  // the bar's own label under it ("ours", "paper"); may be empty
  std::vector<std::optional<double>> values;  // one per segment (nullopt: not reported, 0 high)
  std::vector<double> errors;                 // empty or one per segment (shown in the tooltip)
  bool faded = false;                         // drawn lighter (e.g. the paper's)
};

struct StackedBarChart {
  std::string title;
  std::string y_label;
  double y_max = 100.0;               // top of the axis (> 0)
  std::vector<std::string> segments;  // segment names, bottom to top
  std::vector<std::string> colors;    // one per segment
  std::vector<StackedBar> bars;       // left to right
  double plot_height = 210;           // px
};

// The charts as standalone <svg> elements, the data drawn inside one <g class="data"> (axes, grid
// and legend outside it, so a test can tell an empty chart from a drawn one). Value labels in
// stacked bars sit inside their segment and are left out when the segment is too thin to hold one.
std::string line_chart_svg(const LineChart& chart);
std::string stacked_bar_chart_svg(const StackedBarChart& chart);

class HtmlReport {
 public:
  explicit HtmlReport(std::string title);

  void heading(std::string_view text, int level = 2);  // level 1..4
  void paragraph(std::string_view text);
  void preformatted(std::string_view text);
  void table(const HtmlTable& table);
  // A bulleted list of links, each followed by an optional note (escaped text).
  void links(const std::vector<std::pair<Link, std::string>>& items);
  // An <svg> (from the functions above) with its caption and, folded under it, links to the
  // data files it was drawn from.
  void figure(const std::string& svg, std::string_view caption, const std::vector<Link>& data);
  // Figures side by side until end_row().
  void begin_row();
  void end_row();

  // The whole document.
  std::string html() const;

 private:
  std::string title_;
  std::string body_;
};

}  // namespace rpn::viz
