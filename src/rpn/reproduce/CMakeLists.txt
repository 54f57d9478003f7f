# `rpn reproduce grid|kitchen`: data -> training -> evaluation -> tables and report, in process,
# through one stage cache. It trains, so it is only built with RPN_WITH_TORCH (nothing here
# includes torch).
rpn_add_library(rpn_reproduce
  SOURCES paper.cc stage_cache.cc pipeline_stages.cc eval_stages.cc report_parts.cc tables.cc grid_reproduce.cc
          kitchen_tables.cc kitchen_reproduce.cc ablations.cc
  DEPS rpn_data rpn_train rpn_eval rpn_planning rpn_planning_learned rpn_viz rpn_envs)
# The default paper-numbers files live in the source tree.
set_source_files_properties(paper.cc PROPERTIES
  COMPILE_DEFINITIONS "RPN_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
