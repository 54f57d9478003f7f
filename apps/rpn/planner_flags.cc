#include "planner_flags.h"

#include <filesystem>

namespace rpn::cli {

void add_planner_flags(FlagParser& p) {
  p.value("planner",
          "model (the checkpoint's planner: rpn, ss-only, rp-only or e2e) or oracle (ground "
          "truth, no --model)",
          "model")
      .value("model", "checkpoint file (rpn train's best.pt)")
      .value("serialization", "paper (docs/decisions.md E-1) or reference (the reference code's variant)",
             "paper")
      .value("tie-break",
             "which independent block goes first: auto (progress for the kitchen, else "
             "lowest; T-15), lowest (atom index, E-1), networkx (the "
             "reference's networkx 2.8 order, docs/decisions.md A-3), highest (atom index, "
             "T-14) or progress (finish what was started first, T-15)",
             "auto")
      .value("max-depth", "regression depth M", "10")
      .toggle("nonempty-focus",
              "RP-only: decode an all-Null focus as the goal atom most likely in focus "
              "(docs/decisions.md A-7; default: the reference's argmax)")
      .toggle("plain-torch",
              "run the networks through libtorch instead of the plain-C++ "
              "evaluator (slower; for checking)");
}

Result<eval::PlannerSelection> select_planner(const Flags& flags, envs::Env& probe) {
  eval::PlannerChoice choice;
  choice.planner = *flags.get("planner");
  if (flags.has("model")) choice.model = std::filesystem::path(*flags.get("model"));
  choice.serialization = *flags.get("serialization");
  choice.tie_break = *flags.get("tie-break");
  choice.plain_torch = flags.has("plain-torch");
  choice.nonempty_focus = flags.has("nonempty-focus");
  FlagReader r(flags);
  if (!r.read("max-depth", choice.max_depth, 1, 1000).ok()) return r.error();
  probe.reset(0);
  return eval::select_planner(choice, probe);
}

}  // namespace rpn::cli
