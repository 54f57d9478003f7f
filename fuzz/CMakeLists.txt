# libFuzzer targets (RPN_FUZZ=ON, clang only). scripts/fuzz builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RPN_FUZZ needs clang (CC=clang CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()

set(RPN_FUZZ_SANITIZERS address,undefined)
# The libraries under test get coverage instrumentation and the sanitizers too.
foreach(lib rpn_base rpn_symbolic)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,${RPN_FUZZ_SANITIZERS}
                                        -fno-omit-frame-pointer)
endforeach()

add_executable(fuzz_goal_parser fuzz_goal_parser.cc)
target_link_libraries(fuzz_goal_parser PRIVATE rpn_symbolic rpn_warnings)
target_compile_options(fuzz_goal_parser PRIVATE -fsanitize=fuzzer,${RPN_FUZZ_SANITIZERS}
                                                -fno-omit-frame-pointer
                                                -fno-sanitize-recover=undefined)
target_link_options(fuzz_goal_parser PRIVATE -fsanitize=fuzzer,${RPN_FUZZ_SANITIZERS})
# The project's warning set has GCC spellings (-Wshadow=local) that clang does not know.
target_compile_options(rpn_warnings INTERFACE -Wno-unknown-warning-option)
