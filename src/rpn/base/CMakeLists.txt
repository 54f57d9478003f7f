rpn_add_library(rpn_base
  SOURCES check.cc files.cc hash.cc progress.cc provenance.cc rng.cc stats.cc timer.cc
  DEPS fmt::fmt nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS OpenSSL::Crypto)
# Provenance: the revision header (generated at every build) is included by one file only, so a
# new commit recompiles provenance.cc alone.
add_dependencies(rpn_base rpn_git_revision)
set_source_files_properties(provenance.cc PROPERTIES
  OBJECT_DEPENDS ${RPN_GIT_REVISION_HEADER}
  INCLUDE_DIRECTORIES ${CMAKE_BINARY_DIR}/generated)
