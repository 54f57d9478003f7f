// libFuzzer target for the goal text parser (symbolic/goal_text.h), on a DoorKey-like domain
// (12 objects, unary predicates only) and a kitchen-like one (a binary On over ordered pairs).
// Properties checked on every input:
//   * parse_goal never crashes or throws; an error is one non-empty line;
//   * a successful parse round-trips: parse(format(g)) == g, and format is a fixed point;
//   * a parsed goal is never empty and its atoms are in canonical (strictly ascending) order.
// Any violation aborts, which libFuzzer reports as a crash with the input saved.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "rpn/symbolic/domain.h"
#include "rpn/symbolic/goal.h"
#include "rpn/symbolic/goal_text.h"

namespace {

using rpn::symbolic::Domain;
using rpn::symbolic::DomainPtr;
using rpn::symbolic::DomainSpec;

DomainPtr make_domain(DomainSpec spec) {
  auto d = Domain::create(std::move(spec));
  if (!d.ok()) {
    std::fprintf(stderr, "fuzz: bad domain: %s\n", d.error().message.c_str());
    std::abort();
  }
  return *d;
}

std::vector<DomainPtr> make_domains() {
  // DoorKey-like: the grid's 12 objects and 5 unary predicates.
  DomainSpec doorkey;
  doorkey.name = "doorkey";
  doorkey.types = {"door", "key"};
  for (const char* colour : {"red", "green", "blue", "yellow", "purple", "grey"}) {
    doorkey.objects.push_back({std::string("door_") + colour, "door"});
    doorkey.objects.push_back({std::string("key_") + colour, "key"});
  }
  doorkey.predicates = {{"Locked", "is_locked", 1},
                        {"Open", "is_open", 1},
                        {"On", "on", 1},
                        {"Holding", "holding", 1},
                        {"Missing", "missing", 1}};
  // Kitchen-like: unary predicates and a binary On over ordered object pairs.
  DomainSpec kitchen;
  kitchen.name = "kitchen";
  kitchen.types = {"food", "cookware", "surface"};
  kitchen.objects = {{"tomato", "food"},  {"cabbage", "food"},  {"pot", "cookware"},
                     {"pan", "cookware"}, {"stove", "surface"}, {"plate", "surface"}};
  kitchen.predicates = {{"Grasped", "grasped", 1},
                        {"Cooked", "cooked", 1},
                        {"Cleaned", "cleaned", 1},
                        {"Activated", "activated", 1},
                        {"On", "on", 2}};
  return {make_domain(std::move(doorkey)), make_domain(std::move(kitchen))};
}

[[noreturn]] void fail(const Domain& d, std::string_view input, const char* what,
                       const std::string& detail) {
  std::fprintf(stderr, "fuzz_goal_parser: %s on domain %s\n  input: '%.*s'\n  %s\n", what,
               d.name().c_str(), static_cast<int>(input.size()), input.data(), detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::vector<DomainPtr> domains = make_domains();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const DomainPtr& d : domains) {
    auto goal = rpn::symbolic::parse_goal(*d, text);
    if (!goal.ok()) {
      const std::string& m = goal.error().message;
      if (m.empty() || m.find('\n') != std::string::npos) fail(*d, text, "bad error message", m);
      continue;
    }
    // Canonical, non-empty.
    const auto& atoms = goal->atoms();
    if (atoms.empty()) fail(*d, text, "empty goal parsed", "");
    for (size_t i = 1; i < atoms.size(); ++i) {
      if (!(atoms[i - 1] < atoms[i])) fail(*d, text, "atoms not canonical", "");
    }
    // Round trip.
    const std::string printed = rpn::symbolic::format_goal(*d, *goal);
    auto again = rpn::symbolic::parse_goal(*d, printed);
    if (!again.ok()) fail(*d, text, "printed goal does not parse", again.error().message);
    if (!(*again == *goal)) fail(*d, text, "round trip changed the goal", printed);
    const std::string reprinted = rpn::symbolic::format_goal(*d, *again);
    if (reprinted != printed) fail(*d, text, "printer is not a fixed point", reprinted);
  }
  return 0;
}
