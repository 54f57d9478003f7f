rpn_add_library(rpn_base
  SOURCES check.cc files.cc hash.cc progress.cc provenance.cc rng.cc timer.cc
  DEPS fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
# Provenance: the revision is a compile definition of one file only, so a new commit recompiles
# provenance.cc alone.
set_source_files_properties(provenance.cc PROPERTIES
  COMPILE_DEFINITIONS "RPN_GIT_REVISION=\"${RPN_GIT_REVISION}\"")
