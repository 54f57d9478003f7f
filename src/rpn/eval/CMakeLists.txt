rpn_add_library(rpn_eval
  SOURCES episode.cc evaluate.cc episode_record.cc
  DEPS rpn_planning rpn_envs rpn_viz nlohmann_json::nlohmann_json)
