# libFuzzer targets (RPN_FUZZ=ON, clang only). scripts/fuzz builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RPN_FUZZ needs clang (CC=clang CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()

set(RPN_FUZZ_SANITIZERS address,undefined)
# The libraries under test get coverage instrumentation and the sanitizers too.
foreach(lib rpn_base rpn_symbolic rpn_data)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,${RPN_FUZZ_SANITIZERS}
                                        -fno-omit-frame-pointer)
endforeach()

# rpn_fuzz_target(NAME DEPS ...): NAME.cc linked with libFuzzer and the sanitizers.
function(rpn_fuzz_target name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} rpn_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,${RPN_FUZZ_SANITIZERS}
                                         -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${RPN_FUZZ_SANITIZERS})
endfunction()

rpn_fuzz_target(fuzz_goal_parser rpn_symbolic)
# Writes its seed files with generate_dataset on the grid tasks (RPN_FUZZ_SEEDS).
rpn_fuzz_target(fuzz_dataset_reader rpn_data rpn_envs_grid)
# The project's warning set has GCC spellings (-Wshadow=local) that clang does not know.
target_compile_options(rpn_warnings INTERFACE -Wno-unknown-warning-option)
