#include "rpn/eval/select/model_planner.h"

namespace rpn::eval::detail {

Result<PlannerSelection> select_model_planner(const std::filesystem::path& /*path*/,
                                              const envs::Env& /*probe*/, bool /*plain_torch*/,
                                              bool /*nonempty_focus*/,
                                              const planning::PlanOptions& /*options*/) {
  return Error{
      "this rpn was built without libtorch (RPN_WITH_TORCH=OFF): --model is "
      "unavailable; use --planner oracle"};
}

}  // namespace rpn::eval::detail
