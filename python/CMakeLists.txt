# The Python package `rpn` (docs/python.md): the pybind11 extension rpn._core (bindings of the
# torch-free public APIs: tasks, envs, goals, planners, evaluation, datasets) and the pure-Python
# modules beside it (rpn/__init__.py, rpn/torch.py, ...). Everything lands in build/python/rpn,
# importable with PYTHONPATH=build/python /usr/bin/python3.
set(RPN_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/rpn)

pybind11_add_module(rpn_python_core MODULE core.cc)
set(core_deps rpn_base rpn_symbolic rpn_envs rpn_envs_grid rpn_data rpn_planning rpn_eval rpn_eval_select)
if(RPN_WITH_BULLET)
  list(APPEND core_deps rpn_envs_kitchen)
  target_compile_definitions(rpn_python_core PRIVATE RPN_WITH_BULLET=1)
endif()
if(RPN_WITH_TORCH)
  list(APPEND core_deps rpn_models rpn_planning_learned)
  target_compile_definitions(rpn_python_core PRIVATE RPN_WITH_TORCH=1)
endif()
target_link_libraries(rpn_python_core PRIVATE ${core_deps} rpn_warnings)
# The static libraries linked into the extension (a shared object) are position independent;
# the rest of the build (train, reproduce, apps, tests) is unchanged.
set_target_properties(${core_deps} rpn_graph rpn_viz PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(rpn_python_core PRIVATE RPN_VERSION="${PROJECT_VERSION}")
target_include_directories(rpn_python_core PRIVATE ${PROJECT_SOURCE_DIR}/src)
set_target_properties(rpn_python_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${RPN_PYTHON_DIR})

# The pure-Python modules, copied beside the extension on every build.
set(RPN_PYTHON_SOURCES __init__.py spaces.py data.py torch.py)
set(copied)
foreach(f ${RPN_PYTHON_SOURCES})
  add_custom_command(OUTPUT ${RPN_PYTHON_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/rpn/${f}
            ${RPN_PYTHON_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rpn/${f})
  list(APPEND copied ${RPN_PYTHON_DIR}/${f})
endforeach()
add_custom_target(rpn_python ALL DEPENDS ${copied} rpn_python_core)
