breaksim_test(test_study TIMEOUT 120 test_validation.cpp test_experiments.cpp)
target_link_libraries(test_study PRIVATE breaksim_study)
