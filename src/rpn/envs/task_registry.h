#pragma once
// Explicit task registry (no static self-registration): main() calls register_grid_tasks() and
// register_kitchen_tasks(); `rpn list` and the tests walk it.

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"

namespace rpn::envs {

using EnvFactory = std::function<Result<std::unique_ptr<Env>>()>;

class TaskRegistry {
 public:
  // Precondition: the name is new.
  void add(TaskInfo info, EnvFactory factory);

  const std::vector<TaskInfo>& tasks() const { return infos_; }
  const TaskInfo* find(std::string_view name) const;
  // Error: unknown task, listing the valid names.
  Result<std::unique_ptr<Env>> make(std::string_view name) const;
  std::string names() const;

  // Domains by name ("doorkey", "roomgoal", "kitchen"), for `rpn goal --domain`.
  void add_domain(symbolic::DomainPtr domain);
  Result<symbolic::DomainPtr> domain(std::string_view name) const;
  std::string domain_names() const;

 private:
  std::vector<symbolic::DomainPtr> domains_;
  std::vector<TaskInfo> infos_;
  std::vector<EnvFactory> factories_;
};

}  // namespace rpn::envs
