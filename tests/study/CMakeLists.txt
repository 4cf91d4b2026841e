breaksim_test(test_study test_validation.cpp test_experiments.cpp)
target_link_libraries(test_study PRIVATE breaksim_study Boost::headers)
