#include "rpn/viz/episode_viewer.h"

#include <nlohmann/json.hpp>

#include "rpn/viz/report.h"

namespace rpn::viz {

namespace {

// JSON for a <script> block: "</" must not appear inside it.
std::string script_json(const nlohmann::json& j) {
  std::string s = j.dump();
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

constexpr const char* kStyle = R"(body{font-family:sans-serif;margin:16px;color:#222}
h1{font-size:20px;margin:0 0 6px}
.row{display:flex;gap:16px;align-items:flex-start;flex-wrap:wrap}
.frame img{image-rendering:pixelated;border:1px solid #ccc;max-width:640px;width:100%}
.controls{margin:8px 0;display:flex;gap:8px;align-items:center}
.controls input[type=range]{width:360px}
pre{background:#f6f6f6;padding:8px;border:1px solid #ddd;overflow-x:auto;font-size:12px}
.call{min-width:420px;max-width:760px}
.outcome{font-weight:bold;margin:4px 0}
.crops img{image-rendering:pixelated;max-width:600px;border:1px solid #ccc}
)";

constexpr const char* kScript = R"(const frames = VIEW.frames, calls = VIEW.calls;
const slider = document.getElementById('step');
function show(i) {
  i = Math.max(0, Math.min(frames.length - 1, i));
  slider.value = i;
  const f = frames[i];
  document.getElementById('img').src = f.image;
  document.getElementById('pos').textContent = 'frame ' + (i + 1) + ' / ' + frames.length;
  document.getElementById('label').textContent = f.label;
  const c = f.call >= 0 ? calls[f.call] : null;
  document.getElementById('ctitle').textContent = c ? c.title : '';
  document.getElementById('trace').textContent = c ? c.trace : '';
  document.getElementById('outcome').textContent = c ? c.outcome : '';
  const ci = document.getElementById('cimg');
  if (c && c.image) { ci.src = c.image; ci.style.display = ''; } else { ci.style.display = 'none'; }
}
slider.max = Math.max(0, frames.length - 1);
slider.addEventListener('input', () => show(+slider.value));
document.getElementById('prev').onclick = () => show(+slider.value - 1);
document.getElementById('next').onclick = () => show(+slider.value + 1);
document.addEventListener('keydown', e => {
  if (e.key === 'ArrowLeft') show(+slider.value - 1);
  if (e.key === 'ArrowRight') show(+slider.value + 1);
});
show(0);
)";

}  // namespace

std::string episode_view_html(const EpisodeView& v) {
  nlohmann::json j;
  j["frames"] = nlohmann::json::array();
  for (const auto& f : v.frames) {
    j["frames"].push_back({{"image", f.image}, {"call", f.call}, {"label", f.label}});
  }
  j["calls"] = nlohmann::json::array();
  for (const auto& c : v.calls) {
    j["calls"].push_back(
        {{"title", c.title}, {"trace", c.trace}, {"outcome", c.outcome}, {"image", c.image}});
  }
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>";
  h += html_escape(v.title);
  h += "</title>\n<style>";
  h += kStyle;
  h += "</style></head><body>\n<h1>" + html_escape(v.title) + "</h1>\n";
  h += "<p class=\"outcome\">" + html_escape(v.summary) + "</p>\n";
  if (!v.header.empty()) h += "<pre>" + html_escape(v.header) + "</pre>\n";
  h += "<div class=\"controls\"><button id=\"prev\">&larr;</button>"
       "<input type=\"range\" id=\"step\" min=\"0\" value=\"0\">"
       "<button id=\"next\">&rarr;</button><span id=\"pos\"></span></div>\n";
  h += "<div class=\"row\"><div class=\"frame\"><img id=\"img\" alt=\"frame\">"
       "<div id=\"label\"></div></div>\n";
  h += "<div class=\"call\"><h2 id=\"ctitle\"></h2><div class=\"outcome\" id=\"outcome\"></div>"
       "<pre id=\"trace\"></pre><div class=\"crops\"><img id=\"cimg\" alt=\"crops\"></div>"
       "</div></div>\n";
  // Without JavaScript: every frame in order.
  h += "<noscript>";
  for (const auto& f : v.frames) {
    h += "<img src=\"" + html_escape(f.image) + "\" alt=\"" + html_escape(f.label) + "\">";
  }
  h += "</noscript>\n<script>const VIEW = " + script_json(j) + ";\n";
  h += kScript;
  h += "</script>\n</body></html>\n";
  return h;
}

}  // namespace rpn::viz
