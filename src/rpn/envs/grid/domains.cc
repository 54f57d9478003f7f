#include "rpn/envs/grid/domains.h"

#include "rpn/base/check.h"
#include "rpn/envs/grid/world.h"

namespace rpn::envs::grid {

namespace {

symbolic::DomainPtr build(Layout layout) {
  symbolic::DomainSpec spec;
  spec.name = layout == Layout::kDoorKey ? "doorkey" : "roomgoal";
  spec.types = {"door", "key", "floor"};
  for (int t = 0; t < kNumColours; ++t) {
    const std::string colour(kTaskColourName[static_cast<size_t>(t)]);
    spec.objects.push_back({"door_" + colour, "door"});
    spec.objects.push_back({"key_" + colour, "key"});
    if (layout == Layout::kRoomGoal) spec.objects.push_back({"floor_" + colour, "floor"});
  }
  spec.predicates = {{"Locked", "is_locked", 1},
                     {"Open", "is_open", 1},
                     {"On", "on", 1},
                     {"Holding", "holding", 1},
                     {"Missing", "missing", 1}};
  auto d = symbolic::Domain::create(std::move(spec));
  RPN_CHECK(d.ok(), "grid domain: {}", d.error().message);
  return *d;
}

}  // namespace

const symbolic::DomainPtr& doorkey_domain() {
  static const symbolic::DomainPtr d = build(Layout::kDoorKey);
  return d;
}

const symbolic::DomainPtr& roomgoal_domain() {
  static const symbolic::DomainPtr d = build(Layout::kRoomGoal);
  return d;
}

const symbolic::DomainPtr& domain_for(Layout layout) {
  return layout == Layout::kDoorKey ? doorkey_domain() : roomgoal_domain();
}

}  // namespace rpn::envs::grid
