rpn_add_library(rpn_eval
  SOURCES episode.cc evaluate.cc
  DEPS rpn_planning rpn_envs nlohmann_json::nlohmann_json)
