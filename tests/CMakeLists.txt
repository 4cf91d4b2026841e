include(GoogleTest)
function(breaksim_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "BREAKSIM_ASSETS=${BREAKSIM_ASSETS_DIR}")
endfunction()

breaksim_test(test_core core/test_units.cpp core/test_geometry.cpp core/test_size_distribution.cpp)
target_link_libraries(test_core PRIVATE breaksim_core)

breaksim_test(test_model model/test_tavares.cpp)
target_link_libraries(test_model PRIVATE breaksim_model Boost::headers)

breaksim_test(test_scene scene/test_materials.cpp)
target_link_libraries(test_scene PRIVATE breaksim_scene)

add_subdirectory(cli)
