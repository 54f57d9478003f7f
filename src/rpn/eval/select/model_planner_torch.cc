#include "rpn/eval/select/model_planner.h"
#include "rpn/planning/learned/learned_planners.h"

namespace rpn::eval::detail {

Result<PlannerSelection> select_model_planner(const std::filesystem::path& path,
                                              const envs::Env& probe, bool plain_torch,
                                              bool nonempty_focus,
                                              const planning::PlanOptions& options) {
  // One read of the file: the weights, the metadata and the hash (PY-5).
  auto loaded = planning::learned::load_planner_model(path, probe, plain_torch);
  if (!loaded.ok()) return loaded.error();
  PlannerSelection sel;
  sel.name = loaded->planner_name;
  sel.model = loaded->provenance;
  sel.model["path"] = path.string();
  sel.model["sha256"] = loaded->sha256;
  planning::learned::DecodeOptions decode;
  decode.nonempty_focus = nonempty_focus;
  if (decode.nonempty_focus) sel.model["nonempty_focus"] = true;
  sel.factory = [shared = loaded->model, options, decode]() {
    return planning::learned::make_learned_planner(shared, options, decode);
  };
  return sel;
}

}  // namespace rpn::eval::detail
