# Python API tests (pytest), one CTest entry per file. Skipped, with the reason, where the
# interpreter lacks pytest or numpy.
add_executable(model_values model_values.cpp)
target_link_libraries(model_values PRIVATE breaksim_model breaksim_scene)
execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE BREAKSIM_PYTEST_MISSING
                OUTPUT_QUIET ERROR_QUIET)
file(GLOB BREAKSIM_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(t ${BREAKSIM_PY_TESTS})
  get_filename_component(name ${t} NAME_WE)
  if(BREAKSIM_PYTEST_MISSING)
    add_test(NAME python.${name} COMMAND ${CMAKE_COMMAND} -E echo
             "skipped: ${Python_EXECUTABLE} lacks pytest or numpy (apt-get install python3-pytest python3-numpy)")
    set_tests_properties(python.${name} PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
  else()
    add_test(NAME python.${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    # Timeouts from the measured times (10-60 s on a loaded 2-core machine) with a margin.
    math(EXPR py_timeout "300 * ${BREAKSIM_TIMEOUT_SCALE}")
    set_tests_properties(python.${name} PROPERTIES TIMEOUT ${py_timeout} ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;BREAKSIM_ASSETS=${BREAKSIM_ASSETS_DIR};BREAKSIM_CLI=$<TARGET_FILE:breaksim>;BREAKSIM_MODEL_VALUES=$<TARGET_FILE:model_values>;BREAKSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endif()
endforeach()
