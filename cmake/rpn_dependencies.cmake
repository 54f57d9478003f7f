# The one place where external dependencies are found. The Debian packages that provide them are
# listed in scripts/packages.txt.
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)

if(RPN_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(RPN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

if(RPN_WITH_TORCH)
  # Debian's libtorch-dev ships TorchConfig.cmake.
  find_package(Torch REQUIRED)
endif()

if(RPN_WITH_BULLET)
  # Bullet's own CMake config is broken on Debian; CMake's FindBullet works.
  find_package(Bullet MODULE REQUIRED)
  find_package(ompl REQUIRED)
  find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)
endif()

# The git revision, stamped into results for provenance.
execute_process(
  COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT_VARIABLE RPN_GIT_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET)
if(NOT RPN_GIT_REVISION)
  set(RPN_GIT_REVISION "unknown")
endif()
