// rpn list: the registered tasks and domains.

#include <cstdio>

#include "commands.h"
#include "flags.h"

namespace rpn::cli {

int cmd_list(const Context& ctx) {
  FlagParser parser("list", "", "List the tasks (for --task) and domains (for --domain).");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  std::printf("tasks:\n");
  for (const auto& t : ctx.tasks.tasks()) {
    std::printf("  %-16s %-9s %s\n", t.name.c_str(), t.domain.c_str(), t.description.c_str());
  }
  std::printf("domains: %s\n", ctx.tasks.domain_names().c_str());
  std::printf("models: rpn, ss-only, rp-only, e2e\n");
  return kExitOk;
}

}  // namespace rpn::cli
