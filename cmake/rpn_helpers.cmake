# Warnings for our own code (not for third-party headers).
add_library(rpn_warnings INTERFACE)
target_compile_options(rpn_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wnon-virtual-dtor -Wshadow=local -Wno-unused-parameter)

add_library(rpn_sanitize INTERFACE)
if(RPN_SANITIZE)
  target_compile_options(rpn_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                -fno-sanitize-recover=undefined)
  target_link_options(rpn_sanitize INTERFACE -fsanitize=address,undefined)
endif()

# rpn_add_library(NAME SOURCES a.cc b.cc DEPS rpn_base ... [PRIVATE_DEPS ...])
# One library per folder; include paths are rooted at src/.
function(rpn_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE rpn_warnings rpn_sanitize ${ARG_PRIVATE_DEPS})
  if(RPN_SANITIZE)
    target_link_libraries(${name} PUBLIC rpn_sanitize)
  endif()
endfunction()

# rpn_add_test(NAME SOURCES t.cc DEPS rpn_x [LABELS unit|slow] [TIMEOUT s])
function(rpn_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} rpn_test_main rpn_warnings rpn_sanitize)
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  set(env "RPN_SOURCE_DIR=${PROJECT_SOURCE_DIR};RPN_BINARY_DIR=${PROJECT_BINARY_DIR};OMP_NUM_THREADS=1")
  if(RPN_SANITIZE)
    # Debian's libhdf5 1.10 leaks inside the library on corrupt files; suppress only that.
    list(APPEND env "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/fuzz/lsan.supp")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "${env}")
endfunction()
