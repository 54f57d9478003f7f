// rpn goal: validate a goal against a domain, print its canonical form and its non-Null cells.

#include <cstdio>

#include "commands.h"
#include "flags.h"
#include "rpn/base/files.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::cli {

int cmd_goal(const Context& ctx) {
  FlagParser parser("goal", "(--domain NAME | --domain-file FILE) \"GOAL\"",
                    "Parse a goal such as \"Open(door_red) & !Locked(door_red)\", print its canonical\n"
                    "form and the (entity, predicate) cells it sets in the 3-class goal tensor.");
  parser.value("domain", "a registered domain: doorkey, roomgoal, kitchen")
      .value("domain-file", "a domain as a JSON file (docs/data-format.md)")
      .positional(1, 1, "the goal text");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  if (flags->has("domain") == flags->has("domain-file")) {
    return report_error("goal", Error{"give exactly one of --domain and --domain-file"});
  }
  symbolic::DomainPtr domain;
  if (flags->has("domain")) {
    auto d = ctx.tasks.domain(*flags->get("domain"));
    if (!d.ok()) return report_error("goal", d.error());
    domain = *d;
  } else {
    auto text = read_file(*flags->get("domain-file"));
    if (!text.ok()) return report_error("goal", text.error());
    auto d = symbolic::Domain::from_json(*text);
    if (!d.ok()) return report_error("goal", d.error());
    domain = *d;
  }
  auto goal = symbolic::parse_goal(*domain, flags->positional()[0]);
  if (!goal.ok()) return report_error("goal", goal.error());
  std::printf("%s\n", symbolic::format_goal(*domain, *goal).c_str());
  std::printf("cells (E=%d x P=%d, class 0 False / 1 True / 2 Null elsewhere):\n",
              domain->num_entities(), domain->num_predicates());
  for (const auto& a : goal->atoms()) {
    std::printf("  entity %3d %-20s predicate %d %-10s class %d\n", a.entity,
                domain->entity_name(a.entity).c_str(), a.predicate,
                domain->predicate(a.predicate).name.c_str(), a.value ? 1 : 0);
  }
  return kExitOk;
}

}  // namespace rpn::cli
