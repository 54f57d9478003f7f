# Helpers shared by the test folders: the inline symbolic domains, the toy corridor env and its
# image dataset, the scripted oracle, the synthetic training records and the build/rpn runner.
add_library(rpn_test_support STATIC
  domains.cc image_dataset.cc synthetic.cc cli_util.cc)
target_include_directories(rpn_test_support PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(rpn_test_support PUBLIC rpn_data rpn_planning GTest::gtest fmt::fmt
  PRIVATE rpn_warnings rpn_sanitize)

# The libtorch helpers of the learned-planner tests: seeded checkpoints, head and episode
# comparisons between the plain-C++ and libtorch evaluators.
if(RPN_WITH_TORCH)
  add_library(rpn_test_support_torch STATIC learned_fixtures.cc)
  target_link_libraries(rpn_test_support_torch PUBLIC rpn_test_support rpn_planning_learned
    rpn_models rpn_eval PRIVATE rpn_warnings rpn_sanitize)
endif()
