# Tests of the env modules, one subdirectory per domain.
add_subdirectory(grid)
if(RPN_WITH_BULLET)
  add_subdirectory(kitchen)
endif()
