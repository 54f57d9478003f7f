#include "rpn/viz/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace rpn::viz {

namespace {

// Round numbers for axis ticks: 1, 2 or 5 times a power of ten, about `count` of them.
double nice_step(double span, int count) {
  if (!(span > 0)) return 1.0;
  const double raw = span / count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double nice = norm <= 1 ? 1 : norm <= 2 ? 2 : norm <= 5 ? 5 : 10;
  return nice * mag;
}

std::string num(double v) {
  if (std::abs(v) < 1e-12) return "0";
  return fmt::format("{:.4g}", v);
}

std::string text_el(double x, double y, std::string_view text, std::string_view anchor,
                    int size = 11, std::string_view extra = "") {
  return fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"{}\" {}>{}</text>\n", x, y,
      size, anchor, extra, html_escape(text));
}

std::string line_el(double x1, double y1, double x2, double y2, std::string_view stroke,
                    double width = 1.0, std::string_view extra = "") {
  return fmt::format(
      "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
      "stroke-width=\"{:.1f}\" {}/>\n",
      x1, y1, x2, y2, stroke, width, extra);
}

std::string svg_open(double width, double height, std::string_view title) {
  return fmt::format(
             "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
             "viewBox=\"0 0 {:.0f} {:.0f}\" font-family=\"sans-serif\" role=\"img\">\n",
             width, height, width, height) +
         "<title>" + html_escape(title) + "</title>\n" +
         text_el(width / 2, 16, title, "middle", 13, "font-weight=\"bold\"");
}

// A marker centred at (x, y) with a tooltip.
std::string marker_el(Marker m, double x, double y, double r, std::string_view color,
                      std::string_view tip) {
  const std::string c = html_escape(color);
  const std::string t = "<title>" + html_escape(tip) + "</title>";
  switch (m) {
    case Marker::kNone:
      return "";
    case Marker::kCircle:
      return fmt::format(
          "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.1f}\" fill=\"{}\">{}</circle>\n", x, y, r, c,
          t);
    case Marker::kRing:
      return fmt::format(
          "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.1f}\" fill=\"none\" stroke=\"{}\" "
          "stroke-width=\"1.6\">{}</circle>\n",
          x, y, r, c, t);
    case Marker::kDiamond:
      return fmt::format(
          "<path d=\"M{0:.1f} {1:.1f}L{2:.1f} {3:.1f}L{0:.1f} {4:.1f}L{5:.1f} {3:.1f}Z\" "
          "fill=\"#fff\" stroke=\"{6}\" stroke-width=\"1.6\">{7}</path>\n",
          x, y - r, x + r, y, y + r, x - r, c, t);
  }
  return "";
}

// Legend entries wrapped into rows of at most `width` px, the first row's baseline at y. Returns
// the SVG and the number of rows.
struct LegendItem {
  std::string name, color;
  Marker marker = Marker::kNone;
  bool line = false, dashed = false, swatch = false;
};

double legend_item_width(const LegendItem& it) {
  return 34.0 + 6.2 * static_cast<double>(it.name.size());
}

int legend_rows(const std::vector<LegendItem>& items, double width) {
  int rows = items.empty() ? 0 : 1;
  double x = 0;
  for (const auto& it : items) {
    const double w = legend_item_width(it);
    if (x > 0 && x + w > width) ++rows, x = 0;
    x += w;
  }
  return rows;
}

std::string legend(double left, double y, double width, const std::vector<LegendItem>& items) {
  std::string out;
  double x = 0;
  for (const auto& it : items) {
    const double w = legend_item_width(it);
    if (x > 0 && x + w > width) y += 16, x = 0;
    const double sx = left + x;
    if (it.swatch) {
      out +=
          fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"12\" height=\"10\" fill=\"{}\"/>\n",
                      sx + 4, y - 9, html_escape(it.color));
    }
    if (it.line) {
      out += line_el(sx, y - 4, sx + 20, y - 4, it.color, 1.8,
                     it.dashed ? "stroke-dasharray=\"5,3\"" : "");
    }
    out += marker_el(it.marker, sx + 10, y - 4, it.marker == Marker::kRing ? 4.5 : 3.5, it.color,
                     it.name);
    out += text_el(sx + 24, y, it.name, "start", 11);
    x += w;
  }
  return out;
}

// The width attribute of an <svg> element's opening tag (0 when absent).
double svg_width(const std::string& svg) {
  const size_t p = svg.find("width=\"");
  if (p == std::string::npos) return 0;
  return std::atof(svg.c_str() + p + 7);
}

}  // namespace

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

// Where a line chart draws: the data ranges (error bars included, padded), the y ticks and the
// data -> pixel mapping.
struct LineFrame {
  bool cat = false;    // categorical x axis
  bool log_y = false;  // log10 y axis
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  double ly_lo = 0, ly_hi = 1;  // log10 of the y range (log_y)
  std::vector<double> y_ticks;
  double left = 58, top = 34;  // px
  double plot_w = 0, plot_h = 0;

  bool usable(double x, double y) const {
    return std::isfinite(x) && std::isfinite(y) && (!log_y || y > 0);
  }
  double x_of(double x) const { return left + plot_w * (x - x_lo) / (x_hi - x_lo); }
  double y_of(double y) const {
    const double f = log_y ? (std::log10(std::max(y, 1e-300)) - ly_lo) / (ly_hi - ly_lo)
                           : (y - y_lo) / (y_hi - y_lo);
    return top + plot_h * (1.0 - std::clamp(f, 0.0, 1.0));
  }
};

// The data ranges, then the y axis: linear with round ticks, or log10 with decade (and 2, 5)
// ticks.
LineFrame line_frame(const LineChart& chart) {
  LineFrame f;
  f.cat = !chart.x_categories.empty();
  f.log_y = chart.log_y;
  f.plot_w = chart.plot_width;
  f.plot_h = chart.plot_height;
  const bool log_y = f.log_y;
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  double y_lo = x_lo, y_hi = -x_lo;
  for (const auto& s : chart.series) {
    for (size_t i = 0; i < s.points.size(); ++i) {
      const auto [x, y] = s.points[i];
      if (!f.usable(x, y)) continue;
      const double e = i < s.errors.size() ? std::abs(s.errors[i]) : 0.0;
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, log_y || y - e <= 0 ? y : y - e);
      y_hi = std::max(y_hi, y + e);
    }
  }
  if (!std::isfinite(x_lo)) x_lo = 0, x_hi = 1, y_lo = log_y ? 0.1 : 0, y_hi = 1;
  if (f.cat) {
    x_lo = -0.5;
    x_hi = static_cast<double>(chart.x_categories.size()) - 0.5;
  } else {
    if (x_hi <= x_lo) x_lo -= 0.5, x_hi += 0.5;
    const double pad = 0.06 * (x_hi - x_lo);
    x_lo -= pad;
    x_hi += pad;
  }
  if (chart.y_min) y_lo = *chart.y_min;
  if (chart.y_max) y_hi = *chart.y_max;

  if (log_y) {
    f.ly_lo = std::floor(std::log10(y_lo) + 1e-9);
    f.ly_hi = std::ceil(std::log10(y_hi) - 1e-9);
    if (f.ly_hi <= f.ly_lo) f.ly_hi = f.ly_lo + 1;
    const bool minor = f.ly_hi - f.ly_lo <= 2;
    for (double d = f.ly_lo; d <= f.ly_hi + 1e-9; ++d) {
      for (double m : {1.0, 2.0, 5.0}) {
        if (m != 1.0 && (!minor || d >= f.ly_hi)) continue;
        f.y_ticks.push_back(m * std::pow(10.0, d));
      }
    }
  } else {
    if (y_hi <= y_lo) y_hi = y_lo + 1;
    const double step = nice_step(y_hi - y_lo, 5);
    if (!chart.y_min) y_lo = std::floor(y_lo / step) * step;
    if (!chart.y_max) y_hi = std::ceil(y_hi / step) * step;
    for (double t = y_lo; t <= y_hi + step * 1e-6; t += step) f.y_ticks.push_back(t);
  }
  f.x_lo = x_lo;
  f.x_hi = x_hi;
  f.y_lo = y_lo;
  f.y_hi = y_hi;
  return f;
}

// Grid, ticks, axes and axis labels.
std::string line_axes(const LineChart& chart, const LineFrame& f) {
  const double left = f.left, top = f.top, plot_w = f.plot_w, plot_h = f.plot_h;
  std::string out;
  for (double t : f.y_ticks) {
    out += line_el(left, f.y_of(t), left + plot_w, f.y_of(t), "#e0e0e0");
    out += text_el(left - 5, f.y_of(t) + 4, num(t), "end", 10);
  }
  if (f.cat) {
    for (size_t i = 0; i < chart.x_categories.size(); ++i) {
      const double x = f.x_of(static_cast<double>(i));
      out += line_el(x, top + plot_h, x, top + plot_h + 4, "#333");
      out += text_el(x, top + plot_h + 15, chart.x_categories[i], "middle", 10);
    }
  } else {
    const double x_step = std::max(nice_step(f.x_hi - f.x_lo, 6), chart.x_integer ? 1.0 : 1e-12);
    for (double t = std::ceil(f.x_lo / x_step) * x_step; t <= f.x_hi + x_step * 1e-6; t += x_step) {
      out += line_el(f.x_of(t), top + plot_h, f.x_of(t), top + plot_h + 4, "#333");
      out += text_el(f.x_of(t), top + plot_h + 15, num(t), "middle", 10);
    }
  }
  out += line_el(left, top, left, top + plot_h, "#333");
  out += line_el(left, top + plot_h, left + plot_w, top + plot_h, "#333");
  out += text_el(left + plot_w / 2, top + plot_h + 30, chart.x_label, "middle", 11);
  out += text_el(14, top + plot_h / 2, chart.y_label, "middle", 11,
                 fmt::format("transform=\"rotate(-90 14 {:.1f})\"", top + plot_h / 2));
  return out;
}

// Lines first, then error bars, then markers on top, in one group (class "data"). Series with a
// slot are dodged sideways, the slots centred on each x.
std::string line_data(const LineChart& chart, const LineFrame& f) {
  std::map<int, double> offset;
  for (const auto& s : chart.series) {
    if (s.slot >= 0) offset[s.slot] = 0;
  }
  {
    int k = 0;
    const double n = static_cast<double>(offset.size());
    for (auto& [slot, dx] : offset) dx = (k++ - (n - 1) / 2) * chart.dodge;
  }
  auto px = [&](const LineSeries& s, double x) {
    auto it = offset.find(s.slot);
    return f.x_of(x) + (it == offset.end() ? 0.0 : it->second);
  };
  auto x_text = [&](double x) {
    if (f.cat) {
      const long i = std::lround(x);
      if (i >= 0 && static_cast<size_t>(i) < chart.x_categories.size())
        return chart.x_categories[static_cast<size_t>(i)];
    }
    return num(x);
  };
  std::string out = "<g class=\"data\">\n";
  for (const auto& s : chart.series) {
    if (!s.line) continue;
    std::string pts;
    for (const auto& [x, y] : s.points) {
      if (f.usable(x, y)) pts += fmt::format("{:.1f},{:.1f} ", px(s, x), f.y_of(y));
    }
    if (pts.empty()) continue;
    out += fmt::format(
        "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.8\" {}points=\"{}\">"
        "<title>{}</title></polyline>\n",
        html_escape(s.color), s.dashed ? "stroke-dasharray=\"5,3\" " : "", pts,
        html_escape(s.name));
  }
  for (const auto& s : chart.series) {
    for (size_t i = 0; i < s.points.size() && i < s.errors.size(); ++i) {
      const auto [x, y] = s.points[i];
      const double e = std::abs(s.errors[i]);
      if (!f.usable(x, y) || !(e > 0)) continue;
      const double cx = px(s, x), y1 = f.y_of(y - e), y2 = f.y_of(y + e);
      out += line_el(cx, y1, cx, y2, s.color, 1.2);
      out += line_el(cx - 3, y1, cx + 3, y1, s.color, 1.2);
      out += line_el(cx - 3, y2, cx + 3, y2, s.color, 1.2);
    }
  }
  for (const auto& s : chart.series) {
    for (size_t i = 0; i < s.points.size(); ++i) {
      const auto [x, y] = s.points[i];
      if (!f.usable(x, y)) continue;
      const double e = i < s.errors.size() ? std::abs(s.errors[i]) : 0.0;
      const std::string tip = fmt::format("{} {}: {}{}", s.name, x_text(x), num(y),
                                          e > 0 ? " ± " + num(e) : std::string());
      out += marker_el(s.marker == Marker::kNone ? Marker::kCircle : s.marker, px(s, x), f.y_of(y),
                       s.marker == Marker::kNone ? 0.0 : s.marker_size, s.color, tip);
    }
  }
  out += "</g>\n";
  return out;
}

}  // namespace

std::string line_chart_svg(const LineChart& chart) {
  const LineFrame f = line_frame(chart);
  // Legend: the series' entries, then the extra ones.
  std::vector<LegendItem> items;
  for (const auto& s : chart.series) {
    if (s.in_legend) items.push_back({s.name, s.color, s.marker, s.line, s.dashed, false});
  }
  for (const auto& e : chart.extra_legend) {
    items.push_back({e.name, e.color, e.marker, e.line, e.dashed, false});
  }
  const double right = 14;
  const double width = f.left + f.plot_w + right;
  const int rows = legend_rows(items, f.plot_w);
  const double bottom = 44 + 16.0 * rows;
  const double height = f.top + f.plot_h + bottom;
  std::string out = svg_open(width, height, chart.title);
  out += line_axes(chart, f);
  out += line_data(chart, f);
  out += legend(f.left, f.top + f.plot_h + 48, f.plot_w, items);
  out += "</svg>\n";
  return out;
}

std::string stacked_bar_chart_svg(const StackedBarChart& chart) {
  const double y_max = chart.y_max > 0 ? chart.y_max : 1.0;
  constexpr double kBar = 30, kInGroup = 3, kBetween = 18, kLabelMin = 11;  // px
  // Bar positions: bars of one group adjacent, a gap between groups.
  std::vector<double> bar_x;
  struct Group {
    std::string name;
    double x0, x1;
  };
  std::vector<Group> groups;
  double x = kBetween / 2;
  for (size_t b = 0; b < chart.bars.size(); ++b) {
    const bool same = !groups.empty() && groups.back().name == chart.bars[b].group;
    if (!same) {
      if (!groups.empty()) x += kBetween - kInGroup;
      groups.push_back({chart.bars[b].group, x, x});
    }
    bar_x.push_back(x);
    groups.back().x1 = x + kBar;
    x += kBar + kInGroup;
  }
  std::vector<LegendItem> items;
  for (size_t s = 0; s < chart.segments.size(); ++s) {
    items.push_back({chart.segments[s], s < chart.colors.size() ? chart.colors[s] : "#888",
                     Marker::kNone, false, false, true});
  }
  const double left = 52, right = 12, top = 34, plot_h = chart.plot_height;
  const double plot_w = std::max(420.0, x + kBetween / 2 - kInGroup);
  const double width = left + plot_w + right;
  const int rows = legend_rows(items, plot_w);
  const double height = top + plot_h + 44 + 16.0 * rows;
  auto y_of = [&](double v) { return top + plot_h * (1.0 - std::clamp(v, 0.0, y_max) / y_max); };

  std::string out = svg_open(width, height, chart.title);
  const double step = nice_step(y_max, 5);
  for (double t = 0; t <= y_max + 1e-9; t += step) {
    out += line_el(left, y_of(t), left + plot_w, y_of(t), "#e0e0e0");
    out += text_el(left - 5, y_of(t) + 4, num(t), "end", 10);
  }
  out += line_el(left, top, left, top + plot_h, "#333");
  out += line_el(left, top + plot_h, left + plot_w, top + plot_h, "#333");
  out += text_el(12, top + plot_h / 2, chart.y_label, "middle", 11,
                 fmt::format("transform=\"rotate(-90 12 {:.1f})\"", top + plot_h / 2));
  out += "<g class=\"data\">\n";
  for (size_t b = 0; b < chart.bars.size(); ++b) {
    const StackedBar& bar = chart.bars[b];
    const double bx = left + bar_x[b];
    double base = 0;
    for (size_t s = 0; s < chart.segments.size() && s < bar.values.size(); ++s) {
      if (!bar.values[s] || !(*bar.values[s] > 0)) continue;
      const double v = *bar.values[s];
      const double y0 = y_of(base), y1 = y_of(base + v);
      const double err = s < bar.errors.size() ? bar.errors[s] : 0.0;
      const std::string tip =
          fmt::format("{}{}{}: {} {:.1f}{} %", bar.group, bar.label.empty() ? "" : " ", bar.label,
                      chart.segments[s], v, err > 0 ? fmt::format(" ± {:.1f}", err) : "");
      out += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\"{}>"
          "<title>{}</title></rect>\n",
          bx, y1, kBar, std::max(y0 - y1, 0.5),
          html_escape(s < chart.colors.size() ? chart.colors[s] : "#888"),
          bar.faded ? " fill-opacity=\"0.45\"" : "", html_escape(tip));
      // The value inside its own segment, only where it fits: nothing else is drawn there.
      if (y0 - y1 >= kLabelMin) {
        out += text_el(bx + kBar / 2, (y0 + y1) / 2 + 3.5,
                       v >= 9.95 ? fmt::format("{:.0f}", v) : fmt::format("{:.1f}", v), "middle", 9,
                       bar.faded ? "fill=\"#222\"" : "fill=\"#fff\"");
      }
      base += v;
    }
    if (!bar.label.empty()) {
      out += text_el(bx + kBar / 2, top + plot_h + 12, bar.label, "middle", 9);
    }
  }
  out += "</g>\n";
  for (const auto& g : groups) {
    out += text_el(left + (g.x0 + g.x1) / 2, top + plot_h + 26, g.name, "middle", 11);
  }
  out += legend(left, top + plot_h + 44, plot_w, items);
  out += "</svg>\n";
  return out;
}

HtmlReport::HtmlReport(std::string title) : title_(std::move(title)) {}

void HtmlReport::heading(std::string_view text, int level) {
  level = std::clamp(level, 1, 4);
  body_ += fmt::format("<h{0}>{1}</h{0}>\n", level, html_escape(text));
}

void HtmlReport::paragraph(std::string_view text) { body_ += "<p>" + html_escape(text) + "</p>\n"; }

void HtmlReport::preformatted(std::string_view text) {
  body_ += "<pre>" + html_escape(text) + "</pre>\n";
}

void HtmlReport::table(const HtmlTable& table) {
  body_ += "<table>\n";
  if (!table.caption.empty()) body_ += "<caption>" + html_escape(table.caption) + "</caption>\n";
  body_ += "<thead><tr>";
  for (const auto& h : table.header) body_ += "<th>" + html_escape(h) + "</th>";
  body_ += "</tr></thead>\n<tbody>\n";
  for (const auto& row : table.rows) {
    body_ += "<tr>";
    for (size_t c = 0; c < row.size(); ++c) {
      body_ += (c == 0 ? "<th>" : "<td>") + html_escape(row[c]) + (c == 0 ? "</th>" : "</td>");
    }
    body_ += "</tr>\n";
  }
  body_ += "</tbody></table>\n";
}

namespace {
std::string link_el(const Link& l) {
  return "<a href=\"" + html_escape(l.href) + "\">" +
         html_escape(l.text.empty() ? l.href : l.text) + "</a>";
}
}  // namespace

void HtmlReport::links(const std::vector<std::pair<Link, std::string>>& items) {
  body_ += "<ul>\n";
  for (const auto& [l, note] : items) {
    body_ += "<li>" + link_el(l);
    if (!note.empty()) body_.append(" ").append(html_escape(note));
    body_ += "</li>\n";
  }
  body_ += "</ul>\n";
}

void HtmlReport::figure(const std::string& svg, std::string_view caption,
                        const std::vector<Link>& data) {
  const double w = svg_width(svg);
  body_ += w > 0 ? fmt::format("<figure style=\"width:{:.0f}px\">", w) : "<figure>";
  body_ += svg + "<figcaption>" + html_escape(caption);
  if (!data.empty()) {
    body_ += fmt::format("<details><summary>data: {} file{}</summary>", data.size(),
                         data.size() == 1 ? "" : "s");
    for (size_t i = 0; i < data.size(); ++i) body_ += (i ? ", " : "") + link_el(data[i]);
    body_ += "</details>";
  }
  body_ += "</figcaption></figure>\n";
}

void HtmlReport::begin_row() { body_ += "<div class=\"row\">\n"; }
void HtmlReport::end_row() { body_ += "</div>\n"; }

std::string HtmlReport::html() const {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         html_escape(title_) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;max-width:1280px;margin:2em auto;padding:0 1em;color:#222}\n"
         "table{border-collapse:collapse;margin:1em 0;font-size:14px}\n"
         "th,td{border:1px solid #ccc;padding:4px 8px;text-align:right}\n"
         "thead th{background:#f0f0f0;text-align:center}tbody th{text-align:left}\n"
         "caption{caption-side:top;text-align:left;font-weight:bold;padding:4px 0}\n"
         "figure{display:inline-block;vertical-align:top;margin:0.5em 1em 1em 0}\n"
         "figcaption{font-size:13px;color:#333;line-height:1.35}\n"
         "details{font-size:12px;margin-top:3px}summary{cursor:pointer;color:#555}\n"
         ".row{display:flex;flex-wrap:wrap;align-items:flex-start}\n"
         "pre{background:#f7f7f7;padding:0.5em;overflow-x:auto}\n"
         "</style>\n</head>\n<body>\n<h1>" +
         html_escape(title_) + "</h1>\n" + body_ + "</body>\n</html>\n";
}

}  // namespace rpn::viz
