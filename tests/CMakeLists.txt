include(GoogleTest)
# CTest timeouts (s): every test of an executable gets its default (breaksim_test's TIMEOUT), the
# long ones their own in timeouts.cmake, both from measured times with a margin, scaled by
# BREAKSIM_TIMEOUT_SCALE (the sanitizer build sets it: ASan and UBSan slow the code down).
set(BREAKSIM_TIMEOUT_SCALE 1 CACHE STRING "Factor applied to every CTest timeout")
configure_file(timeouts.cmake ${CMAKE_CURRENT_BINARY_DIR}/timeouts.cmake @ONLY)
# One test executable per module; tests/<module>/ mirrors src/<module>/.
# breaksim_test(name TIMEOUT seconds sources...)
function(breaksim_test name timeout_keyword timeout)
  if(NOT timeout_keyword STREQUAL "TIMEOUT")
    message(FATAL_ERROR "breaksim_test(${name} TIMEOUT seconds sources...)")
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  math(EXPR scaled "${timeout} * ${BREAKSIM_TIMEOUT_SCALE}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "BREAKSIM_ASSETS=${BREAKSIM_ASSETS_DIR}" TIMEOUT ${scaled})
  # After the discovered tests are added: the per-test timeouts of the long tests.
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${PROJECT_BINARY_DIR}/tests/timeouts.cmake)
endfunction()

add_subdirectory(core)
add_subdirectory(model)
add_subdirectory(fragmenter)
add_subdirectory(sim)
add_subdirectory(parallel)
add_subdirectory(scene)
add_subdirectory(study)
add_subdirectory(render)
add_subdirectory(report)
add_subdirectory(cli)

# Module order and internal headers (tests/layering.cmake).
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
