#include "rpn/eval/select/planner_select.h"

#include "rpn/eval/select/model_planner.h"
#include "rpn/planning/ground_truth_oracle.h"
#include "rpn/planning/serialize.h"

namespace rpn::eval {

namespace {

Result<planning::PlanOptions> plan_options(const PlannerChoice& choice,
                                           const symbolic::Domain& domain) {
  planning::PlanOptions options;
  const std::string& ser = choice.serialization;
  if (ser == "paper") {
    options.serialize.mode = planning::SerializationMode::kPaper;
  } else if (ser == "reference") {
    options.serialize.mode = planning::SerializationMode::kReference;
  } else {
    return Error{"--serialization: '" + ser + "' is not one of paper, reference"};
  }
  if (choice.tie_break == "auto") {
    options.serialize.tie_break = planning::default_tie_break(domain.name());
  } else if (auto t = planning::parse_tie_break(choice.tie_break)) {
    options.serialize.tie_break = *t;
  } else {
    return Error{"--tie-break: '" + choice.tie_break +
                 "' is not one of auto, lowest, networkx, highest, progress"};
  }
  if (choice.max_depth < 1 || choice.max_depth > 1000) {
    return Error{"option '--max-depth': " + std::to_string(choice.max_depth) +
                 " is outside [1, 1000]"};
  }
  options.max_depth = choice.max_depth;
  RPN_RETURN_IF_ERROR(options.validate());
  return options;
}

}  // namespace

Result<PlannerSelection> select_planner(const PlannerChoice& choice, const envs::Env& probe) {
  const symbolic::DomainPtr domain = probe.domain();
  auto options = plan_options(choice, *domain);
  if (!options.ok()) return options.error();
  if (choice.planner == "oracle") {
    if (choice.model.has_value()) return Error{"--planner oracle takes no --model"};
    PlannerSelection sel;
    sel.name = "oracle";
    sel.model = nullptr;
    sel.factory = [domain, o = *options]() { return planning::make_oracle_planner(domain, o); };
    return sel;
  }
  if (choice.planner != "model") {
    return Error{"--planner: '" + choice.planner + "' is not one of model, oracle"};
  }
  if (!choice.model.has_value()) return Error{"--model is required (or use --planner oracle)"};
  return detail::select_model_planner(*choice.model, probe, choice.plain_torch,
                                      choice.nonempty_focus, *options);
}

}  // namespace rpn::eval
