#pragma once
// An episode viewer: one self-contained HTML page (inline CSS and a few lines of JavaScript, no
// external files besides the frame images it names) that steps through an episode's frames with
// a slider, buttons and the arrow keys, and shows beside each frame the planner call whose
// subgoal is being executed: its regression trace, the subgoal given to the controller and the
// controller's outcome, plus an optional image per call (the kitchen's object crops).
// `rpn plan --html DIR` writes one (docs/cli.md).
//
//   viz::EpisodeView v{.title = "doorkey-d2 seed 0 trial 0", .summary = "outcome Success"};
//   v.calls.push_back({.title = "call 0", .trace = text, .outcome = "ok, 7 actions"});
//   v.frames.push_back({.image = "step_0000.png", .call = 0, .label = "Open(door_red)"});
//   write_file_atomic(dir / "index.html", viz::episode_view_html(v));

#include <string>
#include <vector>

namespace rpn::viz {

struct ViewCall {
  std::string title;    // "call 3 (0.041 ms)"
  std::string trace;    // the regression trace (preformatted text)
  std::string outcome;  // the controller's outcome, or the planner's exit
  std::string image;    // optional image file (relative to the page), e.g. the crops
};

struct ViewFrame {
  std::string image;  // image file relative to the page
  int call = -1;      // index into calls of the decision this frame belongs to (-1: none)
  std::string label;  // a short caption
};

struct EpisodeView {
  std::string title;
  std::string summary;  // the episode's outcome line
  std::string header;   // preformatted text above the viewer (goal, initial state)
  std::vector<ViewCall> calls;
  std::vector<ViewFrame> frames;
};

// The page. Every string is escaped; frames and calls are embedded as JSON.
std::string episode_view_html(const EpisodeView& view);

}  // namespace rpn::viz
