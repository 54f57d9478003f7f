# The one place where external dependencies are found. The Debian packages that provide them are
# listed in scripts/packages.txt.
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(GIF REQUIRED)
# SHA-256 (src/rpn/base/hash.cc): libcrypto from libssl-dev.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(HDF5 REQUIRED COMPONENTS C)

if(RPN_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

if(RPN_WITH_TORCH)
  # Debian's libtorch-dev ships TorchConfig.cmake.
  find_package(Torch REQUIRED)
endif()

if(RPN_WITH_PYTHON)
  # The Python module (python/): Debian's python3-dev and pybind11-dev. Optional like torch and
  # Bullet: without them the build goes on and the module is skipped.
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    message(STATUS "rpn: Python module skipped (needs python3-dev and pybind11-dev)")
    set(RPN_WITH_PYTHON OFF)
  endif()
endif()

if(RPN_WITH_BULLET)
  # Bullet's own CMake config is broken on Debian; CMake's FindBullet works for the headers. The
  # kitchen links the float64 variant (libbullet-dev 3.24 ships *-float64 libraries, as PyBullet
  # is built with BT_USE_DOUBLE_PRECISION): target rpn::bullet carries the define.
  find_package(Bullet MODULE REQUIRED)
  find_library(RPN_BULLET_COLLISION_F64 NAMES BulletCollision-float64 REQUIRED)
  find_library(RPN_BULLET_LINEARMATH_F64 NAMES LinearMath-float64 REQUIRED)
  add_library(rpn::bullet INTERFACE IMPORTED)
  set_target_properties(rpn::bullet PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${BULLET_INCLUDE_DIRS}"
    INTERFACE_COMPILE_DEFINITIONS "BT_USE_DOUBLE_PRECISION"
    INTERFACE_LINK_LIBRARIES "${RPN_BULLET_COLLISION_F64};${RPN_BULLET_LINEARMATH_F64}")
  # OMPL's config lists boost serialization/filesystem/system (and ode) in OMPL_LIBRARIES.
  find_package(ompl REQUIRED)
  find_package(Boost REQUIRED COMPONENTS serialization filesystem system)
  add_library(rpn::ompl INTERFACE IMPORTED)
  set_target_properties(rpn::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES};Boost::serialization;Boost::filesystem;Boost::system")
  # Surfaceless EGL + desktop GL 3.3 core through glvnd (libEGL, libOpenGL).
  find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)
endif()

# The git revision, stamped into results for provenance: computed at every build (a commit after
# configuring must not leave the old revision in the binary), see cmake/git_revision.cmake.
set(RPN_GIT_REVISION_HEADER ${CMAKE_BINARY_DIR}/generated/rpn_git_revision.h)
add_custom_target(rpn_git_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${RPN_GIT_REVISION_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${RPN_GIT_REVISION_HEADER}
  COMMENT "git revision"
  VERBATIM)
