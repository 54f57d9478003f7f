# The rpn binary. Each subcommand is one cmd_<name>.cc; add it here and in commands.cc.
set(RPN_APP_SOURCES main.cc commands.cc flags.cc cmd_goal.cc cmd_list.cc cmd_bench.cc)
set(RPN_APP_DEPS rpn_base rpn_symbolic rpn_envs)
add_executable(rpn ${RPN_APP_SOURCES})
target_include_directories(rpn PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rpn PRIVATE ${RPN_APP_DEPS} rpn_warnings rpn_sanitize)
# The binary sits at build/rpn.
set_target_properties(rpn PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
if(RPN_WITH_TORCH)
  target_compile_definitions(rpn PRIVATE RPN_WITH_TORCH=1)
endif()
if(RPN_WITH_BULLET)
  target_compile_definitions(rpn PRIVATE RPN_WITH_BULLET=1)
endif()
