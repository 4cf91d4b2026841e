breaksim_test(test_core TIMEOUT 30 test_units.cpp test_geometry.cpp test_size_distribution.cpp test_output_dir.cpp test_helpers.cpp)
target_link_libraries(test_core PRIVATE breaksim_core)
