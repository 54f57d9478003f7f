rpn_add_test(planning_tests SOURCES serialize_test.cc planner_test.cc ground_truth_oracle_test.cc
  DEPS rpn_planning rpn_test_support)
if(RPN_WITH_TORCH)
  rpn_add_test(planning_learned_tests SOURCES learned_test.cc focus_decode_test.cc
    DEPS rpn_planning_learned rpn_models rpn_envs_grid rpn_eval rpn_test_support_torch)
endif()
if(RPN_WITH_BULLET)
  # The kitchen's oracle rules: symbolic episodes over the meals of all 18 tasks (fast) ...
  rpn_add_test(kitchen_oracle_tests SOURCES kitchen_oracle_test.cc
    DEPS rpn_planning rpn_envs_kitchen)
  # ... and real episodes (motion planning) of every task through eval::evaluate.
  rpn_add_test(kitchen_oracle_eval_tests SOURCES kitchen_oracle_eval_test.cc
    DEPS rpn_planning rpn_envs_kitchen rpn_eval LABELS slow)
endif()
if(RPN_WITH_TORCH AND RPN_WITH_BULLET)
  rpn_add_test(planning_image_net_tests SOURCES image_net_test.cc
    DEPS rpn_planning_learned rpn_models rpn_train rpn_envs_kitchen rpn_data rpn_eval
         rpn_test_support_torch)
endif()
