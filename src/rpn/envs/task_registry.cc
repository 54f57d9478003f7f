#include "rpn/envs/task_registry.h"

#include <fmt/format.h>

#include "rpn/base/check.h"

namespace rpn::envs {

void TaskRegistry::add(TaskInfo info, EnvFactory factory) {
  RPN_CHECK(find(info.name) == nullptr, "task '{}' registered twice", info.name);
  infos_.push_back(std::move(info));
  factories_.push_back(std::move(factory));
}

const TaskInfo* TaskRegistry::find(std::string_view name) const {
  for (const auto& t : infos_) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::string TaskRegistry::names() const {
  std::string out;
  for (const auto& t : infos_) {
    if (!out.empty()) out += ", ";
    out += t.name;
  }
  return out;
}

Result<std::unique_ptr<Env>> TaskRegistry::make(std::string_view name) const {
  for (size_t i = 0; i < infos_.size(); ++i) {
    if (infos_[i].name == name) return factories_[i]();
  }
  return Error{fmt::format("unknown task '{}' (valid: {})", name, names())};
}

void TaskRegistry::add_domain(symbolic::DomainPtr domain) {
  RPN_CHECK(!this->domain(domain->name()).ok(), "domain '{}' registered twice", domain->name());
  domains_.push_back(std::move(domain));
}

Result<symbolic::DomainPtr> TaskRegistry::domain(std::string_view name) const {
  for (const auto& d : domains_) {
    if (d->name() == name) return d;
  }
  return Error{fmt::format("unknown domain '{}' (valid: {})", name, domain_names())};
}

std::string TaskRegistry::domain_names() const {
  std::string out;
  for (const auto& d : domains_) {
    if (!out.empty()) out += ", ";
    out += d->name();
  }
  return out.empty() ? "none registered" : out;
}

}  // namespace rpn::envs
