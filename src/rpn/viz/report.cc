#include "rpn/viz/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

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

// Legend entries in one row starting at (x, y).
std::string legend(double x, double y,
                   const std::vector<std::pair<std::string, std::string>>& items) {
  std::string out;
  for (const auto& [name, color] : items) {
    out += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"10\" height=\"10\" fill=\"{}\"/>\n",
                       x, y - 9, html_escape(color));
    out += text_el(x + 14, y, name, "start", 11);
    x += 24 + 6.5 * static_cast<double>(name.size());
  }
  return out;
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

std::string bar_chart_svg(const BarChart& chart) {
  const double y_max = chart.y_max > 0 ? chart.y_max : 1.0;
  const size_t groups = chart.groups.size();
  const size_t series = std::max<size_t>(chart.series.size(), 1);
  const double left = 52, right = 12, top = 34, bottom = 58;
  const double plot_w = std::max(
      240.0, 34.0 * static_cast<double>(series * groups) + 18.0 * static_cast<double>(groups));
  const double plot_h = 210;
  const double width = left + plot_w + right, height = top + plot_h + bottom;
  auto y_of = [&](double v) { return top + plot_h * (1.0 - std::clamp(v, 0.0, y_max) / y_max); };

  std::string out = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
      "viewBox=\"0 0 {:.0f} {:.0f}\" font-family=\"sans-serif\" role=\"img\">\n",
      width, height, width, height);
  out += "<title>" + html_escape(chart.title) + "</title>\n";
  out += text_el(width / 2, 16, chart.title, "middle", 13, "font-weight=\"bold\"");
  // Axis, grid and ticks.
  const double step = nice_step(y_max, 5);
  for (double t = 0; t <= y_max + 1e-9; t += step) {
    const double y = y_of(t);
    out += line_el(left, y, left + plot_w, y, "#e0e0e0");
    out += text_el(left - 5, y + 4, num(t), "end", 10);
  }
  out += line_el(left, top, left, top + plot_h, "#333");
  out += line_el(left, top + plot_h, left + plot_w, top + plot_h, "#333");
  out += text_el(12, top + plot_h / 2, chart.y_label, "middle", 11,
                 fmt::format("transform=\"rotate(-90 12 {:.1f})\"", top + plot_h / 2));
  // Bars.
  const double group_w = groups > 0 ? plot_w / static_cast<double>(groups) : plot_w;
  const double bar_w = group_w * 0.8 / static_cast<double>(series);
  for (size_t g = 0; g < groups; ++g) {
    const double gx = left + group_w * static_cast<double>(g) + group_w * 0.1;
    for (size_t s = 0; s < chart.series.size(); ++s) {
      const auto& ser = chart.series[s];
      if (g >= ser.values.size() || !ser.values[g].has_value()) continue;
      const double v = *ser.values[g];
      const double x = gx + bar_w * static_cast<double>(s);
      const double y = y_of(v);
      out += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\">"
          "<title>{}: {} = {}</title></rect>\n",
          x, y, std::max(bar_w - 1.0, 1.0), top + plot_h - y, html_escape(ser.color),
          html_escape(ser.name), html_escape(chart.groups[g]), num(v));
      const double err = g < ser.errors.size() ? ser.errors[g] : 0.0;
      if (err > 0) {
        const double cx = x + bar_w / 2, y1 = y_of(v - err), y2 = y_of(v + err);
        out += line_el(cx, y1, cx, y2, "#000");
        out += line_el(cx - 3, y1, cx + 3, y1, "#000");
        out += line_el(cx - 3, y2, cx + 3, y2, "#000");
      }
      out += text_el(x + bar_w / 2, y - 3, fmt::format("{:.1f}", v), "middle", 8);
    }
    out += text_el(left + group_w * (static_cast<double>(g) + 0.5), top + plot_h + 16,
                   chart.groups[g], "middle", 11);
  }
  std::vector<std::pair<std::string, std::string>> items;
  for (const auto& s : chart.series) items.emplace_back(s.name, s.color);
  out += legend(left, height - 14, items);
  out += "</svg>\n";
  return out;
}

std::string line_chart_svg(const LineChart& chart) {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  double y_lo = x_lo, y_hi = -x_lo;
  for (const auto& s : chart.series) {
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    }
  }
  if (!std::isfinite(x_lo)) x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  if (x_hi <= x_lo) x_hi = x_lo + 1;
  if (y_hi <= y_lo) y_hi = y_lo + 1;
  const double y_step = nice_step(y_hi - y_lo, 5);
  y_lo = std::floor(y_lo / y_step) * y_step;
  y_hi = std::ceil(y_hi / y_step) * y_step;
  const double x_step = std::max(nice_step(x_hi - x_lo, 6), 1e-12);

  const double left = 52, right = 12, top = 34, bottom = 58, plot_w = 330, plot_h = 170;
  const double width = left + plot_w + right, height = top + plot_h + bottom;
  auto x_of = [&](double x) { return left + plot_w * (x - x_lo) / (x_hi - x_lo); };
  auto y_of = [&](double y) { return top + plot_h * (1.0 - (y - y_lo) / (y_hi - y_lo)); };

  std::string out = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
      "viewBox=\"0 0 {:.0f} {:.0f}\" font-family=\"sans-serif\" role=\"img\">\n",
      width, height, width, height);
  out += "<title>" + html_escape(chart.title) + "</title>\n";
  out += text_el(width / 2, 16, chart.title, "middle", 13, "font-weight=\"bold\"");
  for (double t = y_lo; t <= y_hi + y_step * 1e-6; t += y_step) {
    out += line_el(left, y_of(t), left + plot_w, y_of(t), "#e0e0e0");
    out += text_el(left - 5, y_of(t) + 4, num(t), "end", 10);
  }
  for (double t = std::ceil(x_lo / x_step) * x_step; t <= x_hi + x_step * 1e-6; t += x_step) {
    out += line_el(x_of(t), top + plot_h, x_of(t), top + plot_h + 4, "#333");
    out += text_el(x_of(t), top + plot_h + 15, num(t), "middle", 10);
  }
  out += line_el(left, top, left, top + plot_h, "#333");
  out += line_el(left, top + plot_h, left + plot_w, top + plot_h, "#333");
  out += text_el(left + plot_w / 2, top + plot_h + 30, chart.x_label, "middle", 11);
  out += text_el(12, top + plot_h / 2, chart.y_label, "middle", 11,
                 fmt::format("transform=\"rotate(-90 12 {:.1f})\"", top + plot_h / 2));
  for (const auto& s : chart.series) {
    std::string pts;
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      pts += fmt::format("{:.1f},{:.1f} ", x_of(x), y_of(y));
    }
    if (pts.empty()) continue;
    out += fmt::format(
        "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.8\" {}points=\"{}\">"
        "<title>{}</title></polyline>\n",
        html_escape(s.color), s.dashed ? "stroke-dasharray=\"5,3\" " : "", pts,
        html_escape(s.name));
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      out += fmt::format(
          "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.2\" fill=\"{}\"><title>{} {}: {}</title>"
          "</circle>\n",
          x_of(x), y_of(y), html_escape(s.color), html_escape(s.name), num(x), num(y));
    }
  }
  std::vector<std::pair<std::string, std::string>> items;
  for (const auto& s : chart.series) {
    if (s.in_legend) items.emplace_back(s.name, s.color);
  }
  out += legend(left, height - 10, items);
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

void HtmlReport::bar_chart(const BarChart& chart) {
  body_ += "<figure>" + bar_chart_svg(chart) + "</figure>\n";
}

void HtmlReport::line_chart(const LineChart& chart) {
  body_ += "<figure>" + line_chart_svg(chart) + "</figure>\n";
}

void HtmlReport::begin_row() { body_ += "<div class=\"row\">\n"; }
void HtmlReport::end_row() { body_ += "</div>\n"; }

std::string HtmlReport::html() const {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         html_escape(title_) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}\n"
         "table{border-collapse:collapse;margin:1em 0;font-size:14px}\n"
         "th,td{border:1px solid #ccc;padding:4px 8px;text-align:right}\n"
         "thead th{background:#f0f0f0;text-align:center}tbody th{text-align:left}\n"
         "caption{caption-side:top;text-align:left;font-weight:bold;padding:4px 0}\n"
         "figure{display:inline-block;margin:0.5em}\n"
         ".row{display:flex;flex-wrap:wrap}\n"
         "pre{background:#f7f7f7;padding:0.5em;overflow-x:auto}\n"
         "</style>\n</head>\n<body>\n<h1>" +
         html_escape(title_) + "</h1>\n" + body_ + "</body>\n</html>\n";
}

}  // namespace rpn::viz
