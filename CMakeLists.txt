cmake_minimum_required(VERSION 3.25)
# HDF5 from Debian needs the C language enabled.
project(rpn VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RPN_WITH_TORCH "Build the learned parts (models, train, learned oracle) with libtorch" ON)
option(RPN_WITH_BULLET "Build Kitchen 3D (Bullet, OMPL, EGL/OpenGL)" ON)
option(RPN_WITH_PYTHON "Build the Python module (python/, pybind11) into build/python" ON)
option(RPN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RPN_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(RPN_BUILD_TESTS "Build the tests" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(rpn_dependencies)  # every find_package lives there
include(rpn_helpers)       # rpn_add_library / rpn_add_test / warnings target

if(RPN_BUILD_TESTS)
  enable_testing()
endif()

# Modules, in dependency order (docs/ARCHITECTURE.md).
add_subdirectory(src/rpn/base)
add_subdirectory(src/rpn/graph)
add_subdirectory(src/rpn/symbolic)
add_subdirectory(src/rpn/viz)
add_subdirectory(src/rpn/envs)
add_subdirectory(src/rpn/envs/grid)
if(RPN_WITH_BULLET)
  add_subdirectory(src/rpn/envs/kitchen)
endif()
add_subdirectory(src/rpn/data)
add_subdirectory(src/rpn/planning)
if(RPN_WITH_TORCH)
  add_subdirectory(src/rpn/models)
  add_subdirectory(src/rpn/train)
  add_subdirectory(src/rpn/planning/learned)
endif()
add_subdirectory(src/rpn/eval)
add_subdirectory(src/rpn/eval/select)  # after planning/learned, which it uses with torch
if(RPN_WITH_TORCH)
  add_subdirectory(src/rpn/reproduce)  # trains, so torch only
endif()
add_subdirectory(apps/rpn)
if(RPN_WITH_PYTHON)
  add_subdirectory(python)
endif()
if(RPN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(RPN_FUZZ)
  add_subdirectory(fuzz)
endif()
