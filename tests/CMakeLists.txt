include(GoogleTest)
# One test executable per module; tests/<module>/ mirrors src/<module>/.
function(breaksim_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "BREAKSIM_ASSETS=${BREAKSIM_ASSETS_DIR}")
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
